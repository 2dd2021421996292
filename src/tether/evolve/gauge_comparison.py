"""The pressure gauges of the time stepper's frame side by side (docs/dynamics.md, "The
pressure gauge"; tether.evolve.frame.PRESSURE_GAUGES), as ``studies/pressure_gauge.py``
compares them.

A uniform normal traction c n drives no flow (S[n] = 0), so every gauge gives the same
velocity; what they change is the W-method's frozen-kernel Jacobian W and, through the
grid's own defect of S[n] = 0 along grid-scale perturbations, the exact Jacobian J.  Per
gauge this records:

* ``trajectory``: at the snapshots of the Fig. 1 run (t >= 0.004), the three largest real
  parts of W's eigenvalues, where the largest one's eigenvector peaks, the range of
  n . Df and the velocity against the first gauge's (relative);
* ``states``: at stationary states on the time stepper's grid, the shape spectrum of the
  exact Jacobian (normal-displacement problem, neutral modes removed: the leading six),
  the neutral modes' residual, W's three largest real parts, the co-moving velocity;
* ``pear``: the time stepper itself from the pear (0.93, 20) on N = 64 displaced along its
  two leading shape modes (1e-3 each), with and without the spectral filter: the decay
  rate of the shape-change rate sigma over t = 1.2-3.6 and 3.6-12 (does the stepper see
  the slowest eigenvalue?).
"""
import time

import h5py
import numpy as np

from ..steady.files import read_state
from . import spectral
from . import stability as sb
from .frame import PRESSURE_GAUGES, Frame
from .settings import EvolveSettings, EvolveState
from .stepper import Evolver

GAUGES = PRESSURE_GAUGES
#: (Delta, Bo, N): the states whose exact-Jacobian spectra are computed per gauge
STATES = [(0.93, 304.0, 256), (0.93, 304.0, 384), (0.97, 300.0, 280), (0.97, 300.0, 560)]
#: (Delta, Bo, N): states where only W is computed (the exact Jacobian costs N assemblies)
W_ONLY = [(0.97, 490.0, 704)]
#: the displaced pear of :func:`pear_relaxation`: (Delta, Bo, N), the displacement along
#: each mode, the end time, the windows of the decay rates, the filter orders and gauges
PEAR = (0.93, 20.0, 64)
PEAR_AMPLITUDE = 1e-3
PEAR_T_END = 12.0
PEAR_WINDOWS = ((1.2, 3.6), (3.6, 12.0))
PEAR_FILTERS = (36, 0)
PEAR_GAUGES = ("rear", "none")


def complex_pair(x):
    """[re, im] of a complex number, for JSON."""
    return [float(np.real(x)), float(np.imag(x))]


def w_top(fr, count=3):
    """W's ``count`` largest real parts, and where the leading eigenvector peaks."""
    lam, vec = np.linalg.eig(fr.frozen_jacobian())
    order = np.argsort(-lam.real)[:count]
    N = fr.B.N
    v = vec[:, order[0]]
    j = int(np.argmax(np.abs(v[:N]) + np.abs(v[N:])))
    return dict(eigenvalues=[complex_pair(lam[k]) for k in order], peak_r=float(fr.r[j]),
                peak_z=float(fr.z[j]), peak_node=j)


def trajectory(evolve, gauges, progress=None):
    """Per snapshot of the run ``evolve`` from t = 0.004 and per gauge: W's largest real
    parts (:func:`w_top`), the range of n . Df, and the velocity against the first
    gauge's (relative); ``progress(msg)`` is told each row."""
    with h5py.File(evolve, "r") as f:
        bond = float(f.attrs["bo"])
        snaps = [(float(g.attrs["time"]), g["grid_r"][()], g["grid_z"][()])
                 for _, g in sorted(f["snapshots"].items())]
    rows = []
    for t, r, z in snaps:
        if t < 0.004:
            continue
        B = spectral.basis(len(r))
        u0 = None
        for gauge in gauges:
            t0 = time.process_time()
            fr = Frame(B, r, z, bond, 0.0, pressure=gauge)
            U = fr.diagnostics()["velocity"]
            u0 = fr.u if u0 is None else u0
            p = fr.normal_traction()
            rows.append(dict(time=t, N=B.N, gauge=gauge, shift=fr.shift,
                             normal_traction=[float(p.min()), float(p.max())],
                             normal_traction_poles=[float(p[0]), float(p[-1])],
                             velocity=U, velocity_change=float(np.max(np.abs(fr.u - u0))
                                                               / abs(U)),
                             W=w_top(fr), cpu_seconds=time.process_time() - t0))
            if progress:
                progress(f"t = {t:g} N = {B.N} {gauge}: W "
                         + ", ".join(f"{x[0]:.4g}" for x in rows[-1]["W"]["eigenvalues"]))
    return rows


def state_spectra(path, N, gauge, full_spectrum=True):
    """The stationary state ``path`` on the time stepper's grid of N nodes in the pressure
    gauge ``gauge``: the exact Jacobian's leading six shape eigenvalues, its neutral
    modes' residual and where the leading three peak (``full_spectrum``: it costs N
    assemblies), and W's largest real parts."""
    t0 = time.process_time()
    st = read_state(path)
    B, r, z, move = sb.state_on_grid(path, float(st.delta), N)
    out = dict(delta=float(st.delta), bo=float(st.bond), N=N, gauge=gauge,
               remesh_residual=move)
    if full_spectrum:
        lin = sb.linearise(B, r, z, float(st.bond), pressure=gauge)
        sh = sb.shape_spectrum(lin, 6)
        fr = lin.frame
        out.update(velocity=lin.U, comoving=lin.comoving,
                   eigenvalues=[complex_pair(x) for x in sh["eigenvalues"]],
                   neutral=float(max(abs(x) for x in sh["neutral"])),
                   locations=[sb.mode_location(lin, sh["eigenvectors"][:, k])["s"]
                              for k in range(3)])
    else:
        fr = Frame(B, r, z, float(st.bond), 0.0, pressure=gauge)
        out.update(velocity=fr.diagnostics()["velocity"])
    out.update(W=w_top(fr), shift=fr.shift, cpu_seconds=time.process_time() - t0)
    return out


def pear_relaxation(path, gauge, filter_order, case=PEAR, t_end=PEAR_T_END,
                    windows=PEAR_WINDOWS):
    """The stepper from the stationary state ``path`` at ``case`` = (Delta, Bo, N)
    displaced along its two leading shape modes (PEAR_AMPLITUDE each), to ``t_end``: the
    decay rate of its sigma over each time window of ``windows``."""
    t0 = time.process_time()
    delta, bo, N = case
    B, r, z, _ = sb.state_on_grid(path, delta, N)
    lin = sb.linearise(B, r, z, bo, pressure=gauge)
    sh = sb.shape_spectrum(lin, 2)
    d = np.zeros(N)
    for k in range(2):
        zeta = sh["eigenvectors"][:, k].real
        d += PEAR_AMPLITUDE * zeta / np.max(np.abs(zeta))
    s = EvolveSettings(N=N, adapt_N=False, tol=1e-7, filter_order=filter_order,
                       pressure_gauge=gauge, scheme="ros34pw2", deflate_every=0)
    ev = Evolver(delta, bo, EvolveState(r=r + d * lin.terms["n_r"], z=z + d * lin.terms["n_z"],
                                        dt=1e-3), s)
    ev.frame()
    while ev.state.t < t_end - 1e-12:
        ev.step(t_end)
    t = np.array(ev.history["time"])
    sigma = np.array(ev.history["sigma"])
    rates = []
    for a, b in windows:
        m = (t >= a) & (t <= b)
        rates.append(float(np.polyfit(t[m], np.log(sigma[m]), 1)[0]))
    return dict(gauge=gauge, filter_order=filter_order, eigenvalues=[
        complex_pair(x) for x in sh["eigenvalues"]], windows=[list(w) for w in windows],
        sigma_rates=rates, sigma=[float(sigma[0]), float(sigma[-1])], steps=ev.state.steps,
        cpu_seconds=time.process_time() - t0)


def format_eigenvalue(lam):
    """An eigenvalue [re, im] as text: re, with +- |im| i where it is complex."""
    x, y = lam
    return f"{x:.4g}" + (f" +- {abs(y):.2g}i" if abs(y) > 1e-9 else "")


def markdown(res):
    """The comparison ``res`` ({version, gauges, trajectory, states, pear}) as a page."""
    lines = ["# The pressure gauges side by side", "",
             "Written by `studies/pressure_gauge.py` (" + res["version"] + ").  W: the "
             "W-method's frozen-kernel Jacobian; J: the exact Jacobian (shape spectrum, "
             "normal-displacement problem, translation, area and volume removed).", "",
             "## W along the Fig. 1 run", "",
             "| t | N | gauge | W: largest real parts | peak (r, z) | n . Df range | "
             "front, rear n . Df | velocity change |", "|---|---|---|---|---|---|---|---|"]
    for row in res["trajectory"]:
        w = row["W"]
        lines.append(f"| {row['time']:g} | {row['N']} | {row['gauge']} | "
                     + ", ".join(format_eigenvalue(x) for x in w["eigenvalues"])
                     + f" | ({w['peak_r']:.4f}, {w['peak_z']:.2f}) | "
                     f"{row['normal_traction'][0]:.0f} to {row['normal_traction'][1]:.0f} | "
                     f"{row['normal_traction_poles'][0]:.0f}, "
                     f"{row['normal_traction_poles'][1]:.0f} | "
                     f"{row['velocity_change']:.1e} |")
    lines += ["", "## Stationary states", "",
              "| Delta | Bo | N | gauge | co-moving | J: leading shape eigenvalues | "
              "neutral residual | W: largest real parts | CPU s |",
              "|---|---|---|---|---|---|---|---|---|"]
    for row in res["states"]:
        lam = ", ".join(format_eigenvalue(x) for x in row.get("eigenvalues", [])[:4]) or "-"
        lines.append(f"| {row['delta']:g} | {row['bo']:g} | {row['N']} | {row['gauge']} | "
                     + (f"{row['comoving']:.1e}" if "comoving" in row else "-")
                     + f" | {lam} | "
                     + (f"{row['neutral']:.1e}" if "neutral" in row else "-") + " | "
                     + ", ".join(format_eigenvalue(x) for x in row["W"]["eigenvalues"])
                     + f" | {row['cpu_seconds']:.0f} |")
    lines += ["", "## The time stepper from the displaced pear (0.93, 20), N = 64", "",
              "| gauge | filter order | J: leading two | decay rate of sigma, t = "
              + " and ".join(f"{a:g}-{b:g}" for a, b in PEAR_WINDOWS)
              + " | sigma at t = 0, 12 | steps |", "|---|---|---|---|---|---|"]
    for row in res["pear"]:
        lines.append(f"| {row['gauge']} | {row['filter_order']} | "
                     + ", ".join(format_eigenvalue(x) for x in row["eigenvalues"]) + " | "
                     + ", ".join(f"{x:.3f}" for x in row["sigma_rates"])
                     + f" | {row['sigma'][0]:.1e}, {row['sigma'][1]:.1e} | {row['steps']} |")
    return "\n".join(lines) + "\n"
