"""The stall of the stationary continuation on thin tethers: the measured quantities of
the states probed, the smoothness of the branch across the probes, and the page.

The probes themselves are :mod:`tether.steady.stall`'s; this module adds the shape's
measures (:mod:`tether.analysis.measure`) and assembles the rows of the report:
:func:`probe_row` (quadrature and conditioning at fixed shape), :func:`fixed_point_row`
(the outer map's leading eigenvalue), :func:`residual_against_mesh`, :func:`smoothness`
and :func:`unit_crossing` over the fixed-point rows, and :func:`markdown`, the page.
"""
from dataclasses import replace

import numpy as np

from ..bie.rigid import ResistanceOperator
from ..steady import shape_equation as se
from ..steady.solve import solve_state
from ..steady.stall import equilibrated_svd, frozen_shapes_along_modes, \
    frozen_smallest_singular_value, near_null_mode_profile, outer_eigenvalue, \
    rounding_noise, traction_refinement
from ..steady.state import state_meridian
from .markdown import markdown_table
from .measure import measure, profile_from_state

#: the seed of the random perturbation of :func:`tether.steady.stall.rounding_noise`
NOISE_SEED = 7


def mode_responses(state, Vt, col_scale, modes=(1, 2), amplitude=1e-6):
    """{'response_mode<k>': dict(U, r, R2)}: the relative change of U, the tether radius
    and the daughter radius per unit of ``amplitude`` when the traction is moved along the
    k-th smallest singular vector (:func:`tether.steady.stall.frozen_shapes_along_modes`)."""
    X0, moved = frozen_shapes_along_modes(state, Vt, col_scale, modes, amplitude)
    lay = state.layout

    def U_and_measures(X):
        return lay.split(X)[2][se.P_U], measure(profile_from_state(replace(state, X=X)))

    U0, m0 = U_and_measures(X0)
    out = {}
    for k, X1 in moved.items():
        U1, m1 = U_and_measures(X1)
        out[f"response_mode{k}"] = dict(
            U=float((U1 / U0 - 1) / amplitude),
            r=float((m1["tether_radius"] / m0["tether_radius"] - 1) / amplitude),
            R2=float((m1["daughter_radius"] / m0["daughter_radius"] - 1) / amplitude))
    return out


def conditioning(state, m):
    """The conditioning of the first-kind solve at ``state`` (its measures ``m``:
    tether_radius, tether_length, neck_s, daughter_junction_s): the singular values of the
    equilibrated deflated single layer relative to the largest ('sigma_min', 'sigma_2')
    and their ratio 'cond', r^4 / L, the smallest singular vector's profile (the daughter:
    beyond the daughter junction, the mother: before the neck), the rounding noise of the
    traction and the shape's response to the first two modes."""
    mer = state_meridian(state.mesh, state.X)
    op = ResistanceOperator(mer)
    s, Vt = equilibrated_svd(op)
    sarc = state.arclength().ravel()
    out = dict(cond=float(s[0] / s[-1]), sigma_min=float(s[-1] / s[0]),
               sigma_2=float(s[-2] / s[0]),
               r4_over_L=float(m["tether_radius"] ** 4 / m["tether_length"]))
    out.update(near_null_mode_profile(mer, op, Vt[-1] * op.col_scale,
                                      sarc > m["daughter_junction_s"], sarc < m["neck_s"]))
    out.update(rounding_noise(state, op, Vt, np.random.default_rng(NOISE_SEED)))
    out.update(mode_responses(state, Vt, op.col_scale))
    return out


def probe_row(state):
    """The quadrature and conditioning of one probed state, with its Bo, r and L."""
    m = measure(profile_from_state(state))
    return dict(bo=state.bond, tether_radius=m["tether_radius"],
                tether_length=m["tether_length"], quadrature=traction_refinement(state),
                conditioning=conditioning(state, m))


def fixed_point_row(state, plain_too=False):
    """The outer map's leading eigenvalue at ``state`` (compartment pressures fixed; with
    ``plain_too`` also without, 'mu_plain_traction'), the frozen-traction Jacobian's
    smallest scaled singular value, and the state's Bo, r, L and U."""
    m = measure(profile_from_state(state))
    row = outer_eigenvalue(state)
    row.update(bo=state.bond, tether_radius=m["tether_radius"],
               tether_length=m["tether_length"], velocity=state.velocity,
               frozen_sigma_min=frozen_smallest_singular_value(state)["sigma_min"])
    if plain_too:
        row["mu_plain_traction"] = outer_eigenvalue(state, uniform_pressure=False)["mu"]
    return row


def residual_against_mesh(state, tols, settings):
    """``state`` solved again (seeded by itself) with ``settings`` on the meshes of each
    mesh tolerance of ``tols``: panels, independent residual, U and the tether radius."""
    out = []
    for tol in tols:
        s = solve_state(state.delta, state.bond, seed=state,
                        settings=replace(settings, mesh_tol=tol))
        m = measure(profile_from_state(s))
        out.append(dict(mesh_tol=tol, panels=s.mesh.n_panels, residual=s.info["residual"],
                        velocity=s.velocity, tether_radius=m["tether_radius"]))
    return out


def smoothness(rows, degree=4):
    """{'U/Bo', 'r', 'L'}: the largest deviation of U / Bo, the tether radius and length of
    the fixed-point ``rows`` from a least-squares polynomial of ``degree`` in Bo through
    them, relative to the quantity's range."""
    bo = np.array([row["bo"] for row in rows])
    out = {}
    for name, y in (("U/Bo", np.array([row["velocity"] for row in rows]) / bo),
                    ("r", np.array([row["tether_radius"] for row in rows])),
                    ("L", np.array([row["tether_length"] for row in rows]))):
        fit = np.polyval(np.polyfit(bo, y, degree), bo)
        out[name] = float(np.max(np.abs(y - fit)) / np.ptp(y))
    return out


def unit_crossing(points):
    """The Bo at which mu reaches 1, linearly interpolated between the (Bo, mu) ``points``
    (increasing Bo) around it: the last such crossing, or None."""
    crossing = None
    for (b0, m0), (b1, m1) in zip(points[:-1], points[1:]):
        if m0 < 1.0 <= m1:
            crossing = b0 + (1.0 - m0) * (b1 - b0) / (m1 - m0)
    return crossing


def _probe_table(result):
    rows = []
    for row in result["probes"]:
        c, q = row["conditioning"], row["quadrature"]
        split, split_p = q["split"], q["split_uniform_pressure"]
        rows.append([row["bo"], row["tether_radius"], row["tether_length"], c["sigma_min"],
                     c["r4_over_L"], c["sigma_2"],
                     f"{c['noise_plain']:.1e} / {c['noise_uniform_pressure']:.1e}",
                     c["noise_share_mode1_plain"],
                     f"{c['response_mode1']['U']:.2e}, {c['response_mode1']['R2']:.2e}",
                     f"{c['response_mode2']['U']:.2e}, {c['response_mode2']['R2']:.2e}",
                     f"{max(split['t_n'], split['t_tau']):.1e} / "
                     f"{max(split_p['t_n'], split_p['t_tau']):.1e}"])
    return markdown_table(
        ["Bo", "r", "L", "sigma_min / sigma_max", "r^4 / L", "sigma_2",
         "noise of t (plain / equal pressures)", "share of the noise on mode 1",
         "dU/U, dR2/R2 per unit t on mode 1", "on mode 2",
         "t change, panels split (plain / equal pressures)"], rows,
        [".1f", ".4g", ".3g", ".2e", ".2e", ".2e", None, ".3f", None, None, None])


def _fixed_point_lines(result):
    lines = markdown_table(
        ["Bo", "r", "leading eigenvalue mu of the outer map", "spread",
         "smallest singular value of the frozen-traction Jacobian (scaled)"],
        [[row["bo"], row["tether_radius"], row["mu"], row["spread"], row["frozen_sigma_min"]]
         for row in result["crossing"]], [".1f", ".4g", ".3f", ".3f", ".3e"])
    if result.get("mu_crossing_bo"):
        lines += ["", f"mu = 1 at Bo = {result['mu_crossing_bo']:.1f} (linear interpolation)."]
    return lines + ["", "Across these states U/Bo, r and L differ from a quartic in Bo by at "
                    "most " + ", ".join(f"{v:.1e}" for v in result["smoothness"].values())
                    + " of their ranges (" + ", ".join(result["smoothness"]) + ")."]


def _predictor_lines(p):
    return [f"## The first Newton of a step (Bo {p['step'][0]:g}, {p['step'][1]:g} -> "
            f"{p['step'][2]:g})", ""] + markdown_table(
        ["predictor", "error psi", "error H", "error Q", "t_n", "t_tau", "frozen Newton",
         "homotopy"],
        [[name, p[name]["error"]["psi"], p[name]["error"]["H"], p[name]["error"]["Q"],
          p[name]["t_n"], p[name]["t_tau"], p[name]["newton"], p[name].get("homotopy", "-")]
         for name in ("secant", "aligned")],
        [None, ".2e", ".2e", ".2e", ".2e", ".2e", None, None])


def _trace_lines(t):
    return [f"## The default settings at Bo = {t['bo']:.2f}", "",
            f"Outcome: {t['outcome']} ({len(t['traction_change'])} outer iterations, "
            f"{t['cpu_seconds']:.0f} CPU s).  Traction changes of the last ten: "
            + ", ".join(f"{x:.1e}" for x in t["traction_change"][-10:])
            + "; state changes: " + ", ".join(f"{x:.1e}" for x in t["state_change"][-10:])
            + "."]


def markdown(result):
    """The page of the study's ``result`` (the JSON the study writes): its tables."""
    lines = ["# The stall of the stationary continuation on thin tethers, measured", "",
             f"Code version {result['version']}; states of Delta = {result['delta']:g}.", "",
             "## Conditioning and quadrature at fixed shape", ""]
    lines += _probe_table(result)
    lines += ["", "## The fixed point", ""] + _fixed_point_lines(result)
    lines += [""] + _predictor_lines(result["predictors"])
    lines += [""] + _trace_lines(result["old_settings"])
    lines += ["", "## The independent residual against the mesh", ""]
    lines += markdown_table(
        ["mesh_tol", "panels", "residual", "U", "r"],
        [[row["mesh_tol"], row["panels"], row["residual"], row["velocity"],
          row["tether_radius"]] for row in result["residual_mesh"]],
        [".0e", None, ".1e", ".12g", ".12g"])
    return "\n".join(lines) + "\n"
