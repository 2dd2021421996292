"""Meridian curves of axisymmetric surfaces on high-order Gauss-Legendre panels.

A surface of revolution about the z axis is represented by its meridian (r(u), z(u)),
traversed from the bottom pole (r = 0, lowest z) to the top pole, split into panels.  On
each panel a local parameter u in [-1, 1] carries ``n`` Gauss-Legendre nodes; node values
of r, z and of their u-derivatives define a polynomial of degree n - 1 per panel, which is
what the boundary-integral quadrature interpolates between nodes.  Panels may have any
lengths (refined toward necks, tethers and poles).

Conventions (docs/theory.md): tangent tau = (r', z') / |x'|, outward normal
n = (z', -r') / |x'| (= (sin psi, -cos psi) with psi the tangent angle), area
A = 2 pi Int r ds, volume V = pi Int r^2 z' ds.  Lengths in units of R0.
"""
from dataclasses import dataclass

import numpy as np

from ..bie.quadrature import differentiation_matrix, gauss_legendre, interpolation_matrix


class MeridianError(ValueError):
    """A meridian that does not describe a closed, simple surface of revolution."""


@dataclass(frozen=True)
class Meridian:
    """Node data of a panelled meridian; arrays of shape (n_panels, n)."""

    r: np.ndarray
    z: np.ndarray
    dr: np.ndarray  # dr/du on each panel's reference interval
    dz: np.ndarray

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_parametrization(cls, curve, breaks, n=16, validate=True):
        """Panels [breaks[k], breaks[k+1]] of a parametrised curve.

        ``curve(t)`` returns (r, z, dr/dt, dz/dt) for an array t; ``breaks`` increasing.
        """
        breaks = np.asarray(breaks, dtype=float)
        if breaks.ndim != 1 or len(breaks) < 2 or np.any(np.diff(breaks) <= 0):
            raise MeridianError("panel breaks must be a strictly increasing sequence")
        x, _ = gauss_legendre(n)
        a, b = breaks[:-1, None], breaks[1:, None]
        half = 0.5 * (b - a)
        t = 0.5 * (a + b) + half * x[None, :]
        r, z, rt, zt = (np.asarray(v, dtype=float) for v in curve(t))
        mer = cls(r=r, z=z, dr=rt * half, dz=zt * half)
        if validate:
            mer.validate()
        return mer

    @classmethod
    def from_nodes(cls, r, z, validate=True):
        """Panels from node coordinates only; derivatives by spectral differentiation."""
        r = np.atleast_2d(np.asarray(r, dtype=float))
        z = np.atleast_2d(np.asarray(z, dtype=float))
        d = differentiation_matrix(r.shape[1])
        mer = cls(r=r, z=z, dr=r @ d.T, dz=z @ d.T)
        if validate:
            mer.validate()
        return mer

    # ------------------------------------------------------------------ sizes
    @property
    def n_panels(self):
        return self.r.shape[0]

    @property
    def n(self):
        return self.r.shape[1]

    @property
    def n_nodes(self):
        return self.r.size

    # ------------------------------------------------------------------ geometry
    @property
    def speed(self):
        return np.hypot(self.dr, self.dz)

    @property
    def ds(self):
        """Arclength quadrature weights of the nodes (Gauss-Legendre times |x_u|)."""
        return gauss_legendre(self.n)[1][None, :] * self.speed

    @property
    def normal(self):
        """Outward unit normal (n_r, n_z) at the nodes."""
        s = self.speed
        return self.dz / s, -self.dr / s

    @property
    def tangent(self):
        s = self.speed
        return self.dr / s, self.dz / s

    @property
    def panel_lengths(self):
        return self.ds.sum(axis=1)

    def length(self):
        return float(self.ds.sum())

    def area(self):
        return float(2.0 * np.pi * np.sum(self.r * self.ds))

    def volume(self):
        w = gauss_legendre(self.n)[1][None, :]
        return float(np.pi * np.sum(self.r ** 2 * self.dz * w))

    def endpoints(self):
        """(r, z) of the panels' end points, arrays of shape (n_panels, 2)."""
        e = self.interpolation_matrix(np.array([-1.0, 1.0]))
        return self.r @ e.T, self.z @ e.T

    def interpolation_matrix(self, u):
        """Matrix L with (L f)_k = interpolant of f at u_k (reference coordinates)."""
        return interpolation_matrix(self.n, u)

    def flat(self):
        """Node arrays flattened in panel order (the unknowns' ordering)."""
        return self.r.ravel(), self.z.ravel()

    # ------------------------------------------------------------------ checks
    def validate(self, rtol=1e-9):
        """Raise :class:`MeridianError` unless this is a closed simple meridian."""
        arrays = dict(r=self.r, z=self.z, dr=self.dr, dz=self.dz)
        for name, a in arrays.items():
            if a.ndim != 2 or a.shape != self.r.shape:
                raise MeridianError(f"meridian array {name} must have shape (panels, n)")
            if not np.all(np.isfinite(a)):
                raise MeridianError(f"meridian contains NaN or infinite values in {name}")
        if self.n < 2:
            raise MeridianError("need at least 2 nodes per panel")
        scale = max(np.ptp(self.z), np.max(np.abs(self.r)), 1e-300)
        tol = rtol * scale
        if np.min(self.r) < -tol:
            raise MeridianError(
                f"meridian leaves r >= 0 (min r = {np.min(self.r):.3e}); it must stay on "
                "one side of the axis")
        if np.min(self.speed) <= 0:
            raise MeridianError("meridian parametrisation is degenerate (zero speed)")
        er, ez = self.endpoints()
        # the panel interpolants need not hit the axis exactly: allow a small fraction of
        # the end panels' length (an under-resolved but closed curve still passes)
        plen = self.panel_lengths
        if abs(er[0, 0]) > 1e-3 * plen[0] or abs(er[-1, 1]) > 1e-3 * plen[-1]:
            raise MeridianError(
                "meridian is not closed: it must start and end on the axis (r = 0), "
                f"got r = {er[0, 0]:.3e} and {er[-1, 1]:.3e} at its ends")
        gap = np.hypot(er[1:, 0] - er[:-1, 1], ez[1:, 0] - ez[:-1, 1])
        allowed = 1e-3 * np.minimum(plen[1:], plen[:-1])
        if gap.size and np.any(gap > allowed):
            k = int(np.argmax(gap / allowed))
            raise MeridianError(
                f"panels {k} and {k + 1} do not join (gap {gap[k]:.3e}): the meridian "
                "must be one continuous curve")
        self._check_simple(er, ez)
        if self.volume() <= 0:
            raise MeridianError(
                "meridian is traversed the wrong way (negative volume): it must run from "
                "the bottom pole to the top pole with the body on its left")

    def _check_simple(self, er, ez):
        # polyline through panel ends and nodes; test non-adjacent segments for crossings
        pr = np.concatenate([np.column_stack([er[:, 0], self.r]).ravel(), [er[-1, 1]]])
        pz = np.concatenate([np.column_stack([ez[:, 0], self.z]).ravel(), [ez[-1, 1]]])
        p0 = np.column_stack([pr[:-1], pz[:-1]])
        p1 = np.column_stack([pr[1:], pz[1:]])
        nseg = len(p0)
        lo, hi = np.minimum(p0, p1), np.maximum(p0, p1)
        for i in range(nseg - 2):
            j = np.arange(i + 2, nseg)
            if i == 0:
                j = j[j != nseg - 1]  # the two pole segments may touch on the axis
            box = np.all(lo[j] <= hi[i], axis=1) & np.all(hi[j] >= lo[i], axis=1)
            j = j[box]
            if j.size == 0:
                continue
            d = p1[i] - p0[i]
            e = p1[j] - p0[j]
            den = d[0] * e[:, 1] - d[1] * e[:, 0]
            w = p0[j] - p0[i]
            with np.errstate(divide="ignore", invalid="ignore"):
                s = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / den
                t = (w[:, 0] * d[1] - w[:, 1] * d[0]) / den
            hit = (den != 0) & (s > 1e-12) & (s < 1 - 1e-12) & (t > 1e-12) & (t < 1 - 1e-12)
            if np.any(hit):
                k = j[np.argmax(hit)]
                raise MeridianError(
                    "meridian intersects itself near (r, z) = "
                    f"({p0[i][0]:.4g}, {p0[i][1]:.4g}) and ({p0[k][0]:.4g}, {p0[k][1]:.4g})")
