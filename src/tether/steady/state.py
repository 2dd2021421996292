"""The stationary problem's data: settings, the state on its collocation mesh, the errors.

A state holds the collocation unknowns X of :mod:`tether.steady.shape_equation` on the
panels of the normalised arclength sigma = s / L (:class:`tether.steady.collocation.Mesh`)
and the rigid-body traction at the nodes, t_n = t_rig . n and t_tau = t_rig . tau.
"""
from dataclasses import dataclass, field

import numpy as np

from .. import scene
from ..surface.meridian import Meridian
from . import shape_equation as se
from .collocation import Layout, Mesh


class ConvergenceError(RuntimeError):
    """The stationary solver did not converge; the message says where and why."""


class ResolutionError(RuntimeError):
    """The shape needs more panels than allowed (a tether too thin for the settings)."""


#: the switches of the thin-tether settings (tether steady --thin-tethers); a state file
#: records them only when on, so that files of the default settings keep their content
THIN_TETHER_SWITCHES = ("uniform_pressure", "reuse_factorisation", "frozen_homotopy",
                        "rounding_floors")


@dataclass
class SteadySettings:
    n: int = 16                 # Gauss-Legendre nodes per panel
    initial_panels: int = 12    # panels of the first (Bo = 0) mesh
    max_panels: int = 240       # refuse to refine beyond this
    max_panel_length: float = 0.125   # in sigma = s / L
    mesh_tol: float = 1e-10     # Legendre tail of psi, H, gamma relative to max(range, 1)
    tol: float = 1e-9           # outer iteration: relative change of traction and state
    #                             (the traction of the first-kind solve is noisy at ~1e-10)
    newton_tol: float = 1e-12   # inner Newton: max |dX| relative to the state scale
    max_outer: int = 80
    max_newton: int = 30
    anderson: int = 12
    newton_krylov: bool = True  # rescue by Newton-Krylov on the full problem
    krylov_iterations: int = 40
    # the rigid traction's compartment modes fixed by equal interior pressures across thin
    # necks (tether.bie.rigid): without it the traction carries a noise ~ eps L / r^4 that
    # stalls the outer iteration on thin tethers (studies/stall_diagnosis.py)
    uniform_pressure: bool = False
    # solve the resistance problems of an outer iteration by GMRES preconditioned with the
    # LU of the first one on the same mesh (tether.bie.rigid.PreconditionedResistance)
    # instead of a new LU each: the traction agrees to rounding, the cost per iteration
    # falls from (2 N)^3 to a few (2 N)^2
    reuse_factorisation: bool = False
    # when the first frozen-traction Newton of a continuation step fails, reach its
    # solution by continuation from the converged state the step started from
    # (tether.steady.problem.frozen_homotopy) before any rescue or step halving
    frozen_homotopy: bool = False
    # convergence tests that know the rounding floors of thin tethers: the inner Newton
    # stops when full steps below 1e3 newton_tol no longer halve its residual; an inner
    # solve 100 times tighter than tol counts as exact for the outer acceptance, and once
    # the traction change is below 1e2 tol (the acceptance's noise band) the inner solve
    # is made that tight (without it, a traction change stagnating above tol keeps the
    # inner tolerance inexact and the stagnation test never applies)
    rounding_floors: bool = False



@dataclass
class SteadyState:
    """A stationary state on its collocation mesh (and its rigid-body traction)."""

    delta: float
    bond: float
    breaks: np.ndarray
    n: int
    X: np.ndarray               # collocation unknowns (see tether.steady.collocation.Layout)
    t_n: np.ndarray             # rigid traction . n at the nodes (panels, n)
    t_tau: np.ndarray           # rigid traction . tau
    drag: float = np.nan
    info: dict = field(default_factory=dict)

    @property
    def mesh(self):
        return Mesh(self.breaks, self.n)

    @property
    def layout(self):
        return Layout(self.mesh, se.N_COMP, se.N_PARAM)

    def split(self):
        return self.layout.split(self.X)

    @property
    def ends(self):
        return self.split()[0]

    @property
    def nodes(self):
        return self.split()[1]

    @property
    def params(self):
        return self.split()[2]

    @property
    def velocity(self):
        return float(self.params[se.P_U])

    @property
    def length(self):
        return float(self.params[se.P_LEN])

    @property
    def pressure(self):
        return float(self.params[se.P_C])

    @property
    def area(self):
        return scene.area(self.delta)

    def meridian(self):
        return state_meridian(self.mesh, self.X)

    def arclength(self):
        """Arclength s of the nodes from the front pole (panels, n)."""
        return self.mesh.nodes * self.length


def state_meridian(mesh, X):
    """The meridian (for the boundary integral) of a collocation state."""
    lay = Layout(mesh, se.N_COMP, se.N_PARAM)
    _, nodes, p = lay.split(X)
    half = 0.5 * mesh.h[:, None] * p[se.P_LEN]
    psi = nodes[..., se.PSI]
    return Meridian(r=nodes[..., se.R].copy(), z=nodes[..., se.Z].copy(),
                    dr=half * np.cos(psi), dz=half * np.sin(psi))


def state_scale(lay, X):
    """Scale of every unknown: max(|component| over the nodes, 1), max(|parameter|, 1)."""
    ends, nodes, p = lay.split(X)
    comp_scale = np.maximum(np.max(np.abs(nodes), axis=(0, 1)), 1.0)
    e = np.broadcast_to(comp_scale, ends.shape)
    nd = np.broadcast_to(comp_scale, nodes.shape)
    return lay.join(e, nd, np.maximum(np.abs(p), 1.0))


def admissible(lay, X):
    """Finite, r > 0 at every node and L > 0."""
    _, nodes, p = lay.split(X)
    return bool(np.all(np.isfinite(X)) and np.all(nodes[..., se.R] > 0) and p[se.P_LEN] > 0)

