"""The boundary-integral core: elliptic integrals, the Stokes ring kernel, panel
quadrature, the single layer on a meridian, the rigid-body resistance problem and the
exact Stokes solutions the core is verified against."""
