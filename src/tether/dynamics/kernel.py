r"""The shape derivative of the deflated single layer applied to a traction, column by
column: K[:, j] = d(S~(X) t)/dX_j at fixed t, for the unknowns that move the geometry
(the node values of r, z, psi and the meridian length L).

This is the part of the step equations' Jacobian that the frozen-kernel Newton matrix
leaves out (:mod:`tether.dynamics.step`): the traction of a fixed velocity changes with the
shape by dt = -S~^-1 K dX.  A node value moves only its own panel's interpolated geometry
and, for r and z, its own target point, so a column needs the panel's columns of S (one
panel of the assembly) and the node's two rows, not a whole assembly: all 3M columns cost
about 3n + 2 assemblies (n nodes per panel) instead of 3M.  Differences along each unit
direction, central by default (their error ~eps^2 of the kernel's third derivative).
"""
import numpy as np

from ..bie.rigid import deflated_single_layer, deflation
from ..bie.single_layer import single_layer_matrix, single_layer_panel_columns, \
    single_layer_rows
from . import equations as eq
from .step import GEOMETRIC_COMPONENTS, layout, meridian_of

def _deflation_term(mer, t):
    """The rank-one part of the deflated single layer applied to t."""
    alpha, weights, normal = deflation(mer)
    return alpha * normal * float(np.dot(weights * normal, t))


def kernel_columns(mesh, X, t, S=None, eps=1e-6, central=True):
    """K (2M, 3M + 1): d(S~ t)/dX along :func:`geometric_columns`, at fixed t
    ([t_r; t_z] at the nodes).  ``S``: the single layer at X if already assembled."""
    lay = layout(mesh)
    ends, nodes, p = lay.split(X)
    L = p[eq.P_LEN]
    P, n = mesh.n_panels, mesh.n
    M = P * n
    mer0 = meridian_of(mesh, nodes, L)
    S0 = single_layer_matrix(mer0) if S is None else S
    defl0 = _deflation_term(mer0, t)
    K = np.zeros((2 * M, 3 * M + 1))
    signs = (1.0, -1.0) if central else (1.0,)
    col = 0
    for k in range(P):
        panel_cols = np.concatenate([np.arange(k * n, (k + 1) * n),
                                     M + np.arange(k * n, (k + 1) * n)])
        t_panel = t[panel_cols]
        base_cols = S0[:, panel_cols] @ t_panel
        for i in range(n):
            node = k * n + i
            for c in GEOMETRIC_COMPONENTS:
                step = eps * max(1.0, abs(nodes[k, i, c]))
                diff = np.zeros(2 * M)
                for sgn in signs:
                    pert = nodes.copy()
                    pert[k, i, c] += sgn * step
                    mer = meridian_of(mesh, pert, L)
                    change = single_layer_panel_columns(mer, k) @ t_panel - base_cols
                    if c != eq.PSI:
                        rows = single_layer_rows(mer, node)
                        rows0 = S0[[node, M + node]]
                        # the node's rows, but for its own panel's columns (counted above)
                        drow = (rows - rows0)
                        drow[:, panel_cols] = 0.0
                        change[[node, M + node]] += drow @ t
                    change += _deflation_term(mer, t) - defl0
                    diff += sgn * change
                K[:, col] = diff / (len(signs) * step) if central else diff / step
                col += 1
    step = eps * max(1.0, abs(L))
    diff = np.zeros(2 * M)
    for sgn in signs:
        mer = meridian_of(mesh, nodes, L + sgn * step)
        diff += sgn * (deflated_single_layer(mer)[0] @ t)
    K[:, col] = diff / (len(signs) * step) if central else (diff - S0 @ t - defl0) / step
    return K
