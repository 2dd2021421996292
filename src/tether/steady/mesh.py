"""Mesh adaptation of a stationary state: panels split where the Legendre tails of psi,
H or gamma exceed ``mesh_tol``, over-resolved neighbours merged, and states transferred
to new panel breaks.
"""
from dataclasses import replace

import numpy as np

from ..bie.quadrature import legendre_coefficients
from . import shape_equation as se
from .collocation import Layout, Mesh


def panel_tails(mesh, nodes, scales=None):
    """Legendre tails of psi, H, gamma per panel relative to max(range, 1), max over the three."""
    out = np.zeros(mesh.n_panels)
    for i, comp in enumerate((se.PSI, se.H, se.GAMMA)):
        v = nodes[..., comp]
        scale = max(np.ptp(v), 1.0) if scales is None else scales[i]
        c = legendre_coefficients(v)
        out = np.maximum(out, np.max(np.abs(c[:, -2:]), axis=1) / scale)
    return out


def merged_tail(mesh, nodes, k, scales):
    """Tail of the panel that would replace panels k and k+1."""
    merged = Mesh(np.array([mesh.breaks[k], mesh.breaks[k + 2]]), mesh.n)
    pair = Mesh(mesh.breaks[k:k + 3], mesh.n)
    vals = interpolate_nodes(pair, nodes[k:k + 2], merged)
    return panel_tails(merged, vals, scales)[0]


def adapted_breaks(mesh, nodes, settings):
    """New panel breaks, or None if the mesh resolves the state.

    Panels whose tail exceeds ``mesh_tol`` (or longer than ``max_panel_length``) are
    split in two; two neighbours are merged when the merged panel's tail would stay below
    mesh_tol / 100 (the factor 100 is the hysteresis that stops split/merge cycles).
    """
    scales = [max(np.ptp(nodes[..., c]), 1.0) for c in (se.PSI, se.H, se.GAMMA)]
    tails = panel_tails(mesh, nodes, scales)
    h = mesh.h
    split = (tails > settings.mesh_tol) | (h > settings.max_panel_length * (1 + 1e-12))
    breaks = mesh.breaks
    new = [breaks[0]]
    k = 0
    changed = False
    P = mesh.n_panels
    while k < P:
        if split[k]:
            new += [0.5 * (breaks[k] + breaks[k + 1]), breaks[k + 1]]
            changed = True
            k += 1
        elif (k + 1 < P and not split[k + 1]
              and max(tails[k], tails[k + 1]) < 1e-3 * settings.mesh_tol
              and breaks[k + 2] - breaks[k] <= settings.max_panel_length
              and merged_tail(mesh, nodes, k, scales) < 1e-2 * settings.mesh_tol):
            new.append(breaks[k + 2])
            changed = True
            k += 2
        else:
            new.append(breaks[k + 1])
            k += 1
    if not changed:
        return None
    return np.array(new)


def interpolate_nodes(mesh, values, new_mesh):
    """Panel-wise Lagrange interpolation of node values (panels, n, ...) to a new mesh."""
    return mesh.interpolate(values, new_mesh.nodes)


def remesh_state(state, new_breaks, n=None):
    """Transfer a state (and its traction) to new panel breaks (and, with ``n``, to ``n``
    Gauss-Legendre nodes per panel)."""
    mesh = state.mesh
    new_mesh = Mesh(np.asarray(new_breaks, dtype=float), state.n if n is None else int(n))
    ends, nodes, p = state.split()
    new_nodes = interpolate_nodes(mesh, nodes, new_mesh)
    # panel-end values: kept where a break survives (they are collocation unknowns),
    # else the nodes' polynomial at the new break
    new_ends = mesh.interpolate(nodes, new_mesh.breaks)
    old = np.searchsorted(mesh.breaks, new_mesh.breaks)
    old = np.minimum(old, mesh.n_panels)
    kept = mesh.breaks[old] == new_mesh.breaks
    new_ends[kept] = ends[old[kept]]
    lay = Layout(new_mesh, se.N_COMP, se.N_PARAM)
    X = lay.join(new_ends, new_nodes, p)
    t_n = interpolate_nodes(mesh, state.t_n[..., None], new_mesh)[..., 0]
    t_tau = interpolate_nodes(mesh, state.t_tau[..., None], new_mesh)[..., 0]
    return replace(state, breaks=new_mesh.breaks, n=new_mesh.n, X=X, t_n=t_n, t_tau=t_tau)

