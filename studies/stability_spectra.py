"""Leading eigenvalues of the linearised evolution about stationary states, at two or three
grid sizes each, against the relaxation measured in the time-dependent runs.

Usage: python studies/stability_spectra.py --states DIR
           --out data/full/benchmarks/stability_spectra.json [--parts DIR] [--only DELTA:BO:N ...]

DIR holds the ``tether steady`` states as ``d{delta}/bo{bo}.h5`` (the workflow's layout).
Every (case, N) is computed by :func:`tether.evolve.stability.stationary_stability` in the normal
gauge (and, where marked, also with the remeshing gauge and with the full 2N x 2N
Jacobian) and written to ``PARTS/d{delta}_bo{bo}_N{N}_{gauge}.json`` (atomically), so an
interrupted study resumes; ``--only`` computes just the listed parts.  The summary
(OUT.json and OUT.md) is written when every part is present.  Two checks with exact
answers are included: the sphere (Delta = 0, Bo = 0; the relaxation rates of its shape
modes are known in closed form) and the translation mode of every case.

One core; the cost of each spectrum is recorded (``seconds``).
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from scipy.optimize import curve_fit

from tether import code_version, threads
from tether.analysis.measure import measure, profile_from_state
from tether.analysis.spectra import (AGREEMENT, FIXED_POINT_MAX,
                                     eigen_sensitivity, grid_verdict, high_share,
                                     mode_extent, state_rows)
from tether.atomic import atomic_output
from tether.evolve import remesh, spectral
from tether.evolve import stability as sb
from tether.evolve.settings import EvolveSettings, EvolveState
from tether.evolve.stepper import Evolver
from tether.steady.files import read_state, write_state
from tether.steady.solve import solve_state
from tether.steady.state import SteadySettings

COUNT = 8
# (delta, bo, grid sizes, extra spectra at the first grid size); the time stepper's runs
# at (0.97, 300) end on N = 280; at (0.97, 490) the stationary shape needs N >= 1408
# before it is a fixed point of the grid's equations to 2.4e-4 |U| (7.4e-3 at N = 1024,
# 1.9e-5 at 1760; fig1_diagnosis.json); 2112 is the check of the three leading rear-pole
# eigenvalues, which differ between 1408 and 1760
CASES = [
    (0.3, 0.0, (64, 128), True),
    (0.93, 100.0, (256, 384), True),
    (0.93, 200.0, (256, 384), False),
    (0.93, 304.0, (256, 384, 512), True),
    (0.93, 400.0, (768, 1024, 512), False),
    (0.97, 300.0, (280, 560, 840), True),
    (0.97, 490.0, (1408, 1760, 1024, 2112), False),
]
# relaxation measured in the time stepper's runs: e-folding time of the approach to rest
MEASURED = {
    (0.97, 300.0): dict(tau=10.7, source="data/full/benchmarks/long_time_comparison.json: "
                        "|U / U_steady - 1| ~ exp(-t / 10.7) over t = 2-79"),
}


NEAR_SPHERE = (0.3, 0.0)     # not in the workflow's chains: solved here (about 2 s)


def state_path(states, delta, bo, parts_dir=None):
    if (delta, bo) == NEAR_SPHERE and parts_dir is not None:
        return Path(parts_dir) / f"d{delta:g}_bo{bo:g}.h5"
    return Path(states) / f"d{delta:g}" / f"bo{bo:g}.h5"


def near_sphere_state(parts_dir):
    """The Bo = 0 Helfrich state at Delta = 0.3 (written once into the parts directory)."""
    path = state_path(None, *NEAR_SPHERE, parts_dir)
    if not path.exists():
        settings = SteadySettings()
        state = solve_state(*NEAR_SPHERE, settings=settings)
        write_state(path, state, measure(profile_from_state(state)), settings)
    return path


def sphere_check(Ns=(32, 64)):
    """The exact sphere (Delta = 0, Bo = 0, mean tension 0): shape modes P_l relax at
    l(l+1)(l+2)(l-1) l(l+1) / ((2l+1)(2l^2+2l-1)) (kappa / eta R0^3)."""
    l = np.arange(2, 10)
    exact = (l + 2) * (l - 1) * (l * (l + 1)) ** 2 / ((2 * l + 1) * (2 * l * l + 2 * l - 1))
    rows = []
    for N in Ns:
        t0 = time.perf_counter()
        B = spectral.basis(N)
        lin = sb.linearise(B, np.sin(B.theta), -np.cos(B.theta), 0.0, tension_gauge="mean")
        sh = sb.shape_spectrum(lin, 12)
        rates = sb.sphere_rates(sh["eigenvalues"], len(l))
        rows.append(dict(N=N, rates=list(map(float, rates)),
                         max_relative_error=float(np.max(np.abs(rates / exact - 1))),
                         translation=_translation(sh), seconds=time.perf_counter() - t0))
    return dict(l=list(map(int, l)), exact=list(map(float, exact)), grids=rows)


def _translation(sh):
    tr = sh["translation"]
    return dict(eigenvalue=[tr["eigenvalue"].real, tr["eigenvalue"].imag],
                overlap=tr["overlap"], residual=tr["residual"])


def _complex_list(v):
    v = np.asarray(v)
    return [[float(x.real), float(x.imag)] for x in v]


def part(states, delta, bo, N, gauge, full, parts_dir):
    res = sb.stationary_stability(state_path(states, delta, bo, parts_dir), N, count=COUNT,
                                  full=full, gauge=gauge)
    sh = res["shape"]
    out = dict(delta=delta, bo=bo, N=N, gauge=gauge, velocity=res["velocity"],
               comoving=res["comoving"], remesh_residual=res["remesh_residual"],
               eigenvalues=_complex_list(sh["eigenvalues"]), translation=_translation(sh),
               constraints_removed=sh["rank"], locations=res["locations"],
               neutral=_complex_list(sh.get("neutral", [])),
               neutral_content=sh.get("neutral_content", []),
               physical_content=sh.get("physical_content"),
               eigenvectors=[[float(x) for x in sh["eigenvectors"][:, k].real]
                             for k in range(min(3, sh["eigenvectors"].shape[1]))],
               grid_r=[float(x) for x in res["grid_r"]],
               grid_z=[float(x) for x in res["grid_z"]],
               seconds=res["seconds"], version=code_version())
    if full:
        out["full"] = dict(eigenvalues=_complex_list(res["full"]["eigenvalues"]),
                           normal_share=list(map(float, res["full"]["normal_share"])),
                           tangential_defect=res["full"]["tangential_defect"])
        out["frozen"] = dict(eigenvalues=_complex_list(res["frozen"]["eigenvalues"]),
                             normal_share=list(map(float, res["frozen"]["normal_share"])),
                             normal_problem=_complex_list(res["frozen"]["normal_problem"]))
    return out


CONFIRM = dict(delta=0.93, bo=304.0, N=256, amplitude=1e-5, t_end=0.06, dt_max=3e-4, tol=1e-9)
# the same start with the default step control (tol 1e-6, no step cap), as in the long runs
CONFIRM_DEFAULT = dict(CONFIRM, t_end=0.3, dt_max=1.0, tol=1e-6)
# small steps without the spectral filter
CONFIRM_UNFILTERED = dict(CONFIRM, t_end=0.1, filter_order=0)
FILTER_CHECK = dict(delta=0.93, bo=304.0, N=256, steps=(3e-4, 1e-3, 1e-2), order=36)
# the map's sensitivity to the filter: at the middle step, the filter scaled by these
FILTER_STRENGTHS = (0.01, 0.03, 0.1, 0.3)
# left eigenvectors of the shape operator: (delta, bo, grid sizes)
ADJOINT = [(0.93, 304.0, (256, 384, 512)), (0.93, 400.0, (768, 1024)),
           (0.97, 300.0, (280, 560, 840)), (0.97, 490.0, (1408,))]
ADJOINT_COUNT = 4


def filter_check(states, delta, bo, N, steps, order):
    """Leading rates log(mu)/h of the time stepper's linearised step at the state: mu the
    eigenvalues of G = P_c [F] D_R C(h J), P_c the re-centring, C(hJ) = (I - hJ/2)^-1
    (I + hJ/2) the exact flow over one step to O(h^3), D_R the remeshing's derivative, F the
    spectral filter exp(-36 (k/N)^order) on r and z (linear) -- with and without F."""
    t0 = time.perf_counter()
    path = state_path(states, delta, bo)
    st = read_state(path)
    B, r, z, _ = sb.state_on_grid(path, st.delta, N)
    lin = sb.linearise(B, r, z, st.bond, full=True)
    X = lin.X
    DR = sb.remesh_derivative(B, X, np.eye(2 * N))

    def filt(v):
        a, b = remesh.spectral_filter(B, v[:N], v[N:], order=order)
        return np.concatenate([a, b])
    F = np.column_stack([filt(e) for e in np.eye(2 * N)])
    eye = np.eye(2 * N)
    # re-centring after the step, as the time stepper does: dX -> dX - e_z dz_c(dX), with
    # dz_c = c . (normal part of dX) (a tangential move does not shift the centroid)
    t = lin.terms
    c = sb.constraint_functionals(B, r, z, t)[2] @ sb.normal_matrix(t["n_r"], t["n_z"]).T
    e_z = np.concatenate([np.zeros(N), np.ones(N)])
    Pc = eye - np.outer(e_z, c) / (c @ e_z)
    rows, sensitivity = [], None
    for h in steps:
        C = np.linalg.solve(eye - 0.5 * h * lin.J, eye + 0.5 * h * lin.J)
        if h == steps[len(steps) // 2]:
            sensitivity = filter_sensitivity(DR @ C, Pc, F, h)
        ez = np.concatenate([np.zeros(N), np.ones(N)]) / np.sqrt(N)
        for name, G in (("remeshing", Pc @ DR @ C), ("remeshing and filter", Pc @ F @ DR @ C)):
            mu, V = np.linalg.eig(G)
            keep = np.abs(mu) > 1e-8
            mu, V = mu[keep], V[:, keep]
            lam = np.log(mu.astype(complex)) / h
            lead = np.argsort(-lam.real)[:4]
            # |cos| of each eigenvector with the uniform shift e_z
            shift = np.abs(ez @ V[:, lead]) / np.linalg.norm(V[:, lead], axis=0)
            rows.append(dict(h=h, map=name, rates=_complex_list(lam[lead]),
                             shift_overlap=[float(x) for x in shift]))
    return dict(delta=delta, bo=bo, N=N, order=order, rows=rows, sensitivity=sensitivity,
                seconds=time.perf_counter() - t0, version=code_version())


def filter_sensitivity(step, Pc, F, h, count=3):
    """Why the filter F removes the growing modes of the unfiltered step map G = P_c D_R C
    (``step`` = D_R C): for G's leading modes (right v, left w, unit) the rate log(mu)/h,
    the condition 1/|w.v|, the shares of v and of w that the filter takes away,
    |(I - F) v| and |(I - F)^T w|, and the first-order change of the rate when F is
    applied, Re(dmu / mu) / h with dmu = w^H P_c (F - I) D_R C v / (w^H v); then the
    leading rates with the filter scaled, P_c (I + s (F - I)) D_R C for s in
    FILTER_STRENGTHS."""
    G = Pc @ step
    mu, V, Wl, cond = eigen_sensitivity(G, count)
    eye = np.eye(G.shape[0])
    modes = []
    for k in range(len(mu)):
        v, w = V[:, k], Wl[:, k]
        dmu = (w.conj() @ (Pc @ ((F - eye) @ (step @ v)))) / (w.conj() @ v)
        modes.append(dict(rate=float(np.log(complex(mu[k])).real / h),
                          condition=float(cond[k]),
                          right_removed=float(np.linalg.norm((eye - F) @ v)),
                          left_removed=float(np.linalg.norm((eye - F).T @ w.conj())),
                          rate_change=float((dmu / mu[k]).real / h)))
    scaled = []
    for strength in FILTER_STRENGTHS:
        mu_s = np.linalg.eigvals(Pc @ (eye + strength * (F - eye)) @ step)
        mu_s = mu_s[np.abs(mu_s) > 1e-8]
        rates = np.sort((np.log(mu_s.astype(complex)) / h).real)[::-1][:count]
        scaled.append(dict(strength=strength, rates=[float(x) for x in rates]))
    return dict(h=h, modes=modes, scaled=scaled)


def adjoint_check(states, delta, bo, N, count=ADJOINT_COUNT):
    """Left eigenvectors of the shape operator R = Q^T Pi L Q (normal gauge) for its
    ``count`` leading eigenvalues: the condition 1/|w.v|, how much of the mode (zeta = Q v)
    and of the functional that measures its amplitude (Q w) is node-to-node (upper half of
    the cosine spectrum, :func:`tether.analysis.spectra.high_share`), and where each
    peaks (arclength fraction from the front pole)."""
    t0 = time.perf_counter()
    path = state_path(states, delta, bo)
    st = read_state(path)
    B, r, z, _ = sb.state_on_grid(path, st.delta, N)
    lin = sb.linearise(B, r, z, st.bond)
    R, Q = sb.reduced_shape_operator(lin)
    lam, V, Wl, cond = eigen_sensitivity(R, count)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(r), np.diff(z)))])
    s = s / s[-1]
    modes = []
    for k in range(len(lam)):
        zeta, functional = Q @ V[:, k], Q @ Wl[:, k]
        modes.append(dict(eigenvalue=[float(lam[k].real), float(lam[k].imag)],
                          condition=float(cond[k]),
                          mode_high_share=high_share(zeta),
                          functional_high_share=high_share(functional),
                          mode_peak=float(s[np.argmax(np.abs(zeta))]),
                          functional_peak=float(s[np.argmax(np.abs(functional))])))
    return dict(delta=delta, bo=bo, N=N, comoving=lin.comoving, modes=modes,
                seconds=time.perf_counter() - t0, version=code_version())


def adjoint_name(delta, bo, N):
    return f"adjoint_d{delta:g}_bo{bo:g}_N{N}"


def pole_gap(r, z):
    """Axial distance between the rear and the front pole of the grid's meridian."""
    B = spectral.basis(len(r))
    return float((B.eval_cos(np.pi) @ z)[0] - (B.eval_cos(0.0) @ z)[0])


def confirm_with_time_stepper(states, delta, bo, N, amplitude, t_end, dt_max, tol,
                              filter_order=36):
    """The time stepper itself (remeshing and filter on, fixed N, small steps), started from the
    stationary state plus ``amplitude`` times the leading shape mode (remeshing gauge):
    the pole-to-pole distance against time, and the growth rate of a fit
    c + a exp(lambda t)."""
    t0 = time.perf_counter()
    path = state_path(states, delta, bo)
    st = read_state(path)
    B, r, z, _ = sb.state_on_grid(path, st.delta, N)
    lin = sb.linearise(B, r, z, st.bond, gauge="remeshed")
    sh = sb.shape_spectrum(lin, 2)
    zeta = sh["eigenvectors"][:, 0].real
    zeta = zeta / zeta[np.argmax(np.abs(zeta))]
    t = lin.terms
    dX = sb.remesh_derivative(B, lin.X, sb.normal_matrix(t["n_r"], t["n_z"]) @ zeta[:, None])[:, 0]
    settings = EvolveSettings(N=N, adapt_N=False, tol=tol, dt_max=dt_max,
                                 filter_order=filter_order)
    state = EvolveState(r=r + amplitude * dX[:N], z=z + amplitude * dX[N:], dt=1e-5)
    evo = Evolver(st.delta, st.bond, state, settings)
    g0 = pole_gap(r, z)
    times, gaps = [0.0], [pole_gap(state.r, state.z) - g0]
    while state.t < t_end:
        evo.step()
        times.append(state.t)
        gaps.append(pole_gap(state.r, state.z) - g0)
    times, gaps = np.array(times), np.array(gaps)
    def model(x, c, a, lam):
        return c + a * np.exp(lam * x)
    best, p = np.inf, (np.nan,) * 3
    for guess in (10.0, -10.0):
        try:
            q, _ = curve_fit(model, times, gaps, p0=(0.0, gaps[0], guess), maxfev=20000)
        except RuntimeError:
            continue
        res = float(np.sum((model(times, *q) - gaps) ** 2))
        if res < best:
            best, p = res, q
    return dict(delta=delta, bo=bo, N=N, amplitude=amplitude, dt_max=dt_max, tol=tol,
                filter_order=filter_order,
                predicted=float(sh["eigenvalues"][0].real), fitted_rate=float(p[2]),
                times=times.tolist(), gap_change=gaps.tolist(), steps=int(state.steps),
                seconds=time.perf_counter() - t0, version=code_version())


QUADRATURE = dict(delta=0.93, bo=100.0, N=256, panels=((8, 16), (4, 16), (8, 24)))


def quadrature_check(states, delta, bo, N, panels):
    """The shape spectrum with other single-layer panels: q grid intervals per panel and
    n Gauss-Legendre nodes per panel (the time stepper's default is q = 8, n = 16)."""
    path = state_path(states, delta, bo)
    st = read_state(path)
    rows = []
    for q, n in panels:
        t0 = time.perf_counter()
        B, r, z, _ = sb.state_on_grid(path, st.delta, N, settings=EvolveSettings(q=q, n=n))
        lin = sb.linearise(B, r, z, st.bond)
        sh = sb.shape_spectrum(lin, 4)
        rows.append(dict(q=q, n=n, eigenvalues=_complex_list(sh["eigenvalues"]),
                         comoving=lin.comoving, seconds=time.perf_counter() - t0))
    return dict(delta=delta, bo=bo, N=N, rows=rows, version=code_version())


def jobs():
    for delta, bo, Ns, extra in CASES:
        for i, N in enumerate(Ns):
            yield delta, bo, N, "normal", bool(extra and i == 0)
        if extra:
            yield delta, bo, Ns[0], "remeshed", False


def part_name(delta, bo, N, gauge):
    return f"d{delta:g}_bo{bo:g}_N{N}_{gauge}.json"


def summary_rows(parts):
    rows = []
    for delta, bo, Ns, _ in CASES:
        for N in Ns:
            if (delta, bo, N, "normal") not in parts:
                continue
            p = parts[(delta, bo, N, "normal")]
            lam = np.array([complex(*x) for x in p["eigenvalues"]])
            stable_part = lam[lam.real < 0]
            slow = stable_part[0] if len(stable_part) else complex("nan")
            row = dict(delta=delta, bo=bo, N=N, comoving=p["comoving"],
                       leading=[float(lam[0].real), float(lam[0].imag)],
                       unstable=int(np.sum(lam.real > 0)),
                       slowest_decaying=[float(slow.real), float(slow.imag)],
                       translation_eigenvalue=p["translation"]["eigenvalue"],
                       translation_overlap=p["translation"]["overlap"],
                       leading_at=p["locations"][0], seconds=p["seconds"]["total"])
            # how wide the first two modes are on the shape, and their grid-scale share
            row["mode_extent"] = [dict(zip(("half_width", "high_share"),
                                           mode_extent(p["grid_r"], p["grid_z"], v)))
                                  for v in p["eigenvectors"][:2]]
            m = MEASURED.get((delta, bo))
            if m:
                row["measured_rate"] = 1.0 / m["tau"]
                row["predicted_tau"] = -1.0 / slow.real
            rows.append(row)
    return rows


def write_markdown(path, out):
    lines = ["Leading eigenvalues of the linearised evolution about stationary states "
             "(`tether.evolve.stability`, normal gauge, translation, area and volume modes "
             "removed; time unit eta R0^3 / kappa).", "",
             "| Delta | Bo | N | co-moving | lambda_1 | lambda_2 | lambda_3 | lambda_1 at (r, z) "
             "| neutral modes of Pi L: max abs(lambda) | seconds |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for delta, bo, Ns, _ in CASES:
        for N in Ns:
            if part_name(delta, bo, N, "normal") not in out["parts"]:
                lines.append(f"| {delta:g} | {bo:g} | {N} | not computed | | | | | | |")
                continue
            p = out["parts"][part_name(delta, bo, N, "normal")]
            lam = [complex(*x) for x in p["eigenvalues"]]
            loc = p["locations"][0]
            neutral = (f"{max(abs(complex(*x)) for x in p['neutral']):.1e}" if p.get("neutral")
                       else "-")
            lines.append(
                f"| {delta:g} | {bo:g} | {N} | {p['comoving']:.1e} | " + " | ".join(
                    f"{x.real:.4g}" + (f"{x.imag:+.2g}i" if abs(x.imag) > 1e-9 else "")
                    for x in lam[:3])
                + f" | ({loc['r']:.3f}, {loc['z']:.2f}) | {neutral} | "
                f"{p['seconds']['total']:.0f} |")
    lines += ["", "Convergence in the grid (`tether.analysis.spectra.grid_verdict`): the two "
              f"finest grids on which the state is a fixed point (co-moving < "
              f"{FIXED_POINT_MAX:g}) compared; converged when they have the same number of "
              f"unstable eigenvalues and their leading and slowest decaying eigenvalues agree "
              f"to {100 * AGREEMENT:g} %:", "",
              "| Delta | Bo | grids compared | unstable | leading | slowest decaying | verdict |",
              "|---|---|---|---|---|---|---|"]
    for delta, bo, _, _ in CASES:
        verdict, compared = grid_verdict(state_rows(out, delta, bo))
        lines.append(f"| {delta:g} | {bo:g} | " + " / ".join(str(r["N"]) for r in compared)
                     + " | " + " / ".join(str(r["unstable"]) for r in compared) + " | "
                     + " / ".join(f"{r['leading'][0]:.4g}" for r in compared) + " | "
                     + " / ".join(f"{r['slowest_decaying'][0]:.4g}" for r in compared)
                     + f" | {verdict} |")
    lines += ["", "Extent of the first two modes on the shape "
              "(`tether.analysis.spectra.mode_extent`): arclength from the mode's peak to "
              "where |zeta| falls below half its maximum, and the share of its energy in the "
              "upper half of its cosine spectrum over the node index (1 for a node-to-node "
              "oscillation):", "",
              "| Delta | Bo | N | lambda_1: half-width, high share | lambda_2: half-width, "
              "high share |", "|---|---|---|---|---|"]
    for row in out["rows"]:
        lines.append(f"| {row['delta']:g} | {row['bo']:g} | {row['N']} | " + " | ".join(
            f"{m['half_width']:.3f}, {m['high_share']:.1e}" for m in row["mode_extent"]) + " |")
    lines += ["", "Gauge check (the same shape put on the grid by the time stepper's "
              "re-equidistribution):", "",
              "| Delta | Bo | N | lambda_1 (normal) | lambda_1 (remeshed) | lambda_2 (normal) "
              "| lambda_2 (remeshed) |", "|---|---|---|---|---|---|---|"]
    for delta, bo, Ns, extra in CASES:
        if not extra or part_name(delta, bo, Ns[0], "remeshed") not in out["parts"]:
            continue
        a = out["parts"][part_name(delta, bo, Ns[0], "normal")]["eigenvalues"]
        b = out["parts"][part_name(delta, bo, Ns[0], "remeshed")]["eigenvalues"]
        lines.append(f"| {delta:g} | {bo:g} | {Ns[0]} | {a[0][0]:.5g} | {b[0][0]:.5g} | "
                     f"{a[1][0]:.5g} | {b[1][0]:.5g} |")
    lines += ["", "Whole 2N x 2N Jacobian (exact, J) and the time stepper's frozen-kernel "
              "Jacobian (W): largest eigenvalues and the normal share of their eigenvectors; "
              "N^T W N is W's normal-displacement problem.", "",
              "| Delta | Bo | N | J: lambda (normal share) | W: lambda (normal share) "
              "| N^T W N | max abs(J T) / max abs(J N) |", "|---|---|---|---|---|---|---|"]
    for delta, bo, Ns, extra in CASES:
        if not extra or part_name(delta, bo, Ns[0], "normal") not in out["parts"]:
            continue
        p = out["parts"][part_name(delta, bo, Ns[0], "normal")]
        f, w = p["full"], p["frozen"]
        lines.append(
            f"| {delta:g} | {bo:g} | {Ns[0]} | " + ", ".join(
                f"{x[0]:.3g} ({s:.2f})" for x, s in zip(f["eigenvalues"][:3],
                                                      f["normal_share"][:3]))
            + " | " + ", ".join(f"{x[0]:.3g} ({s:.2f})" for x, s in
                                zip(w["eigenvalues"][:2], w["normal_share"][:2]))
            + " | " + ", ".join(f"{x[0]:.3g}" for x in w["normal_problem"][:3])
            + f" | {f['tangential_defect']:.2f} |")
    lines += ["", "Slowest decaying eigenvalue against the relaxation measured in the runs "
              f"(grids on which the state is a fixed point to better than {FIXED_POINT_MAX:g} "
              "|U|):", "",
              "| Delta | Bo | N | slowest decaying lambda | predicted tau = -1/lambda "
              "| measured tau |", "|---|---|---|---|---|---|"]
    for row in out["rows"]:
        if "measured_rate" in row and row["comoving"] < FIXED_POINT_MAX:
            lines.append(f"| {row['delta']:g} | {row['bo']:g} | {row['N']} | "
                         f"{row['slowest_decaying'][0]:.4g} | {row['predicted_tau']:.3g} | "
                         f"{1.0 / row['measured_rate']:.3g} |")
    cf = out["confirm"]
    c = cf["confirm"]
    lines += ["", f"The time stepper itself (remeshing on, N = {c['N']}) from the stationary "
              f"state at ({c['delta']:g}, {c['bo']:g}) plus {c['amplitude']:g} times the leading "
              f"mode (lambda = {c['predicted']:.4g}): change of the pole-to-pole distance "
              "(initially 7.1e-6), and its log-slope over the second half of the run:", "",
              "| filter order | steps | tol | t_end | steps taken | largest step | change at t_end "
              "| log-slope |", "|---|---|---|---|---|---|---|---|"]
    for key in ("confirm", "confirm_unfiltered", "confirm_default"):
        row = cf[key]
        h = np.diff(row["times"])
        what = "error control only" if row["dt_max"] >= 1 else f"<= {row['dt_max']:g}"
        t, g = np.array(row["times"]), np.abs(np.array(row["gap_change"]))
        m = len(t) // 2
        slope = np.log(g[-1] / g[m]) / (t[-1] - t[m])
        lines.append(f"| {row.get('filter_order', 36)} | {what} | {row['tol']:g} | "
                     f"{row['times'][-1]:.3g} | {row['steps']} | {h.max():.2e} | "
                     f"{row['gap_change'][-1]:.2e} | {slope:.3g} |")
    fc = out["filter_check"]
    lines += ["", f"Linearised step of the time stepper at ({fc['delta']:g}, {fc['bo']:g}), "
              f"N = {fc['N']}: leading rates log(mu)/h of G = P_c [F] D_R C(hJ) (P_c the "
              f"re-centring), with and without the filter of order {fc['order']} (in brackets: "
              "abs(cos) of the eigenvector with the uniform shift e_z):", "",
              "| h | map | leading rates |", "|---|---|---|"]
    for row in fc["rows"]:
        lines.append(f"| {row['h']:g} | {row['map']} | " + ", ".join(
            f"{x[0]:.4g}" + (f"{x[1]:+.3g}i" if abs(x[1]) > 1e-9 else "")
            + (f" ({c:.4f})" if "shift_overlap" in row else "")
            for x, c in zip(row["rates"][:3], row.get("shift_overlap", [0] * 3))) + " |")
    sens = fc.get("sensitivity")
    if sens:
        lines += ["", f"Why the filter removes the growing modes (h = {sens['h']:g}): for the "
                  "leading modes of the unfiltered map G = P_c D_R C, the condition 1/|w.v| "
                  "(v, w the unit right and left eigenvectors), what the filter takes from v and "
                  "from w (|(I - F) v|, |(I - F)^T w|), and the rate change that first-order "
                  "perturbation theory predicts for the filter:", "",
                  "| rate | condition | removed from v | removed from w | predicted change |",
                  "|---|---|---|---|---|"]
        for m in sens["modes"]:
            lines.append(f"| {m['rate']:.4g} | {m['condition']:.3g} | {m['right_removed']:.2e} "
                         f"| {m['left_removed']:.3f} | {m['rate_change']:.3g} |")
        lines += ["", "Leading rates with the filter scaled by s, P_c (I + s (F - I)) D_R C: "
                  + "; ".join(f"s = {x['strength']:g}: " + ", ".join(f"{y:.4g}" for y in x["rates"])
                              for x in sens["scaled"]) + "."]
    if out.get("adjoint"):
        lines += ["", "Left eigenvectors of the shape operator (normal gauge): the condition "
                  "1/|w.v| of each leading eigenvalue, the node-to-node share (upper half of the "
                  "cosine spectrum) of the mode zeta and of the functional w that measures its "
                  "amplitude, and where each peaks (arclength fraction from the front pole):", "",
                  "| Delta | Bo | N | eigenvalue | condition | mode: node-to-node share | "
                  "w: node-to-node share | mode peak | w peak |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for name, res in out["adjoint"].items():
            for m in res["modes"]:
                lam = m["eigenvalue"]
                lines.append(f"| {res['delta']:g} | {res['bo']:g} | {res['N']} | {lam[0]:.4g}"
                             + (f"{lam[1]:+.3g}i" if abs(lam[1]) > 1e-9 else "")
                             + f" | {m['condition']:.3g} | {m['mode_high_share']:.1e} | "
                             f"{m['functional_high_share']:.4f} | {m['mode_peak']:.3f} | "
                             f"{m['functional_peak']:.3f} |")
    qc = out["quadrature"]
    lines += ["", f"Quadrature check at ({qc['delta']:g}, {qc['bo']:g}), N = {qc['N']}: leading "
              "eigenvalues with q grid intervals and n Gauss-Legendre nodes per panel:", "",
              "| q | n | lambda_1 | lambda_2 | lambda_3 |", "|---|---|---|---|---|"]
    for row in qc["rows"]:
        lines.append(f"| {row['q']} | {row['n']} | " + " | ".join(
            f"{x[0]:.5g}" for x in row["eigenvalues"][:3]) + " |")
    if out["missing"]:
        lines += ["", "Not computed: " + ", ".join(out["missing"]) + "."]
    s = out["sphere"]
    lines += ["", "Sphere (Delta = 0, Bo = 0): shape-mode rates against the closed form, max "
              "relative error " + ", ".join(f"{g['max_relative_error']:.1e} (N = {g['N']})"
                                            for g in s["grids"]) + ".", ""]
    with atomic_output(path) as tmp, open(tmp, "w") as f:
        f.write("\n".join(lines))


def _load(path):
    with open(path) as f:
        return json.load(f)


def _compute_once(path, wanted, compute):
    """compute() written to ``path`` (atomically) if ``wanted`` and not there yet; returns
    the result, or None when nothing was computed (an interrupted study resumes)."""
    if not wanted or path.exists():
        return None
    res = compute()
    with atomic_output(path) as tmp, open(tmp, "w") as f:
        json.dump(res, f)
    return res


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--states", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--parts", default=None, help="directory of the per-spectrum results "
                   "(default: OUT without .json + '_parts')")
    p.add_argument("--only", nargs="*", default=None, help="DELTA:BO:N:GAUGE parts to compute "
                   "(or confirm, confirm_default, confirm_unfiltered, quadrature, "
                   "filter_check, adjoint_d<DELTA>_bo<BO>_N<N>); no summary")
    p.add_argument("--summarize", action="store_true", help="compute nothing: summarize the "
                   "parts present (the missing ones are listed as not computed)")
    a = p.parse_args(argv)
    threads.limit(1)
    out_path = Path(a.out)
    parts_dir = Path(a.parts) if a.parts else out_path.with_name(out_path.stem + "_parts")
    parts_dir.mkdir(parents=True, exist_ok=True)
    todo = [] if a.summarize else list(jobs())
    if a.only is not None:
        want = {tuple(x.split(":")) for x in a.only}
        todo = [j for j in todo if (f"{j[0]:g}", f"{j[1]:g}", str(j[2]), j[3]) in want]
    for delta, bo, N, gauge, full in todo:
        name = parts_dir / part_name(delta, bo, N, gauge)
        if name.exists():
            continue
        t0 = time.perf_counter()
        if (delta, bo) == NEAR_SPHERE:
            near_sphere_state(parts_dir)
        res = part(a.states, delta, bo, N, gauge, full, parts_dir)
        with atomic_output(name) as tmp, open(tmp, "w") as f:
            json.dump(res, f)
        lam = res["eigenvalues"]
        print(f"[stability] ({delta:g}, {bo:g}) N = {N} {gauge}: " + ", ".join(
            f"{x[0]:.5g}{x[1]:+.2g}i" for x in lam[:4]) + f"  co-moving {res['comoving']:.1e}"
            f"  {time.perf_counter() - t0:.0f} s", file=sys.stderr, flush=True)
    def wanted(key):
        return not a.summarize and (a.only is None or key in a.only)

    quad_path = parts_dir / "quadrature.json"
    _compute_once(quad_path, wanted("quadrature"), lambda: quadrature_check(a.states, **QUADRATURE))
    filt_path = parts_dir / "filter_check.json"
    _compute_once(filt_path, wanted("filter_check"), lambda: filter_check(a.states, **FILTER_CHECK))
    adjoint = {}
    for delta, bo, Ns in ADJOINT:
        for N in Ns:
            name = adjoint_name(delta, bo, N)
            path = parts_dir / f"{name}.json"
            res = _compute_once(path, wanted(name),
                                lambda: adjoint_check(a.states, delta, bo, N))
            if res is not None:
                print(f"[stability] {name}: conditions " + ", ".join(
                    f"{m['condition']:.2g}" for m in res["modes"]) + f"  {res['seconds']:.0f} s",
                    file=sys.stderr, flush=True)
            if path.exists():
                adjoint[name] = _load(path)
    confirm = {}
    for key, kw in (("confirm", CONFIRM), ("confirm_default", CONFIRM_DEFAULT),
                    ("confirm_unfiltered", CONFIRM_UNFILTERED)):
        path = parts_dir / f"{key}.json"
        res = _compute_once(path, wanted(key), lambda: confirm_with_time_stepper(a.states, **kw))
        if res is not None:
            print(f"[stability] {key}: time stepper from the perturbed state, fitted rate "
                  f"{res['fitted_rate']:.4g} (predicted {res['predicted']:.4g}), "
                  f"{res['steps']} steps, {res['seconds']:.0f} s", file=sys.stderr, flush=True)
        if a.only is None:
            confirm[key] = _load(path)
    if a.only is not None:
        return 0
    parts, missing = {}, []
    for delta, bo, N, gauge, _ in jobs():
        name = parts_dir / part_name(delta, bo, N, gauge)
        if not name.exists():
            missing.append(name.name)
            continue
        with open(name) as f:
            parts[(delta, bo, N, gauge)] = json.load(f)
    out = dict(version=code_version(), count=COUNT, cases=[list(c[:3]) for c in CASES],
               measured={f"{k[0]:g}:{k[1]:g}": v for k, v in MEASURED.items()},
               sphere=sphere_check(), rows=summary_rows(parts), confirm=confirm,
               missing=missing, quadrature=_load(quad_path), filter_check=_load(filt_path),
               adjoint=adjoint,
               parts={part_name(*k): v for k, v in parts.items()})
    with atomic_output(out_path) as tmp, open(tmp, "w") as f:
        json.dump(out, f, indent=1)
    write_markdown(out_path.with_suffix(".md"), out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
