"""The positive real eigenvalues of the time stepper's frozen-kernel W along a run.

Usage: python studies/frozen_jacobian_modes.py --evolve RUN.h5 --out OUT.json [--t-min 0.05]

For every snapshot of a `tether evolve` run (from t-min on) the frame of the grid shape is
built as the time stepper builds it, and W = P Z (the W-method's Jacobian with the
single-layer kernel frozen, divergence-free at the shape: tether.evolve.frame.Frame.
frozen_jacobian) is diagonalised.  Recorded per snapshot: N, the real eigenvalues of W
above 10 (Frame.positive_modes) with where their eigenvector peaks, the exact Jacobian's
rate along each mode, w . J v with J = W + P K - S T A^-1 D_u (Frame.mode_rates: K by
single-layer assemblies along v), and the steps h* = 1 / (gamma lam) at which the stage
matrix I - gamma h W of ROS2 and of ROS34PW2 is singular (docs/dynamics.md, "A third-order
stepper").  In the centroid pressure gauge (``PRESSURE = "none"``: Df with Bo z n, z from the
centroid); studies/pressure_gauge.py has W along the same run in every gauge.
"""
import argparse
import json
import sys
import time

import h5py
import numpy as np

from tether import code_version, threads
from tether.atomic import write_json_and_markdown
from tether.evolve import spectral
from tether.evolve.frame import Frame
from tether.evolve.scheme import SCHEMES

LAM_MIN = 10.0
PRESSURE = "none"


def snapshot_modes(r, z, bond, settings):
    t0 = time.perf_counter()
    N = len(r)
    B = spectral.basis(N, settings.get("q", 8), settings.get("n", 16))
    fr = Frame(B, r, z, bond, 0.0, pressure=PRESSURE)
    modes = fr.positive_modes(LAM_MIN, count=6)
    rows = []
    if modes is not None:
        lam, V, Wl = modes
        lam_exact = fr.mode_rates(lam, V, Wl)
        for k in range(len(lam)):
            amp = np.hypot(V[:N, k], V[N:, k])
            j = int(np.argmax(amp))
            normal = V[:N, k] * fr.terms0["n_r"] + V[N:, k] * fr.terms0["n_z"]
            rows.append(dict(
                eigenvalue=float(lam[k]), exact_rate=float(lam_exact[k]),
                peak_r=float(r[j]), peak_z=float(z[j]),
                normal_share=float(np.linalg.norm(normal) / np.linalg.norm(V[:, k])),
                singular_step={name: float(1.0 / (s.gamma * lam[k]))
                               for name, s in SCHEMES.items()}))
    return dict(N=N, modes=rows, seconds=time.perf_counter() - t0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--evolve", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--t-min", type=float, default=0.05)
    a = ap.parse_args(argv)
    threads.limit(1)
    with h5py.File(a.evolve, "r") as f:
        bond = float(f.attrs["bo"])
        settings = json.loads(f.attrs["settings"])
        snaps = [(float(g.attrs["time"]), g["grid_r"][()], g["grid_z"][()])
                 for _, g in sorted(f["snapshots"].items())]
    out = []
    for t, r, z in snaps:
        if t < a.t_min:
            continue
        row = dict(time=t, **snapshot_modes(r, z, bond, settings))
        out.append(row)
        print(f"[frozen_jacobian_modes] t = {t:.3g}, N = {row['N']}: "
              + ", ".join(f"{m['eigenvalue']:.4g} (J: {m['exact_rate']:.3g})"
                          for m in row["modes"]), file=sys.stderr, flush=True)
    res = dict(version=code_version(), source=str(a.evolve), lam_min=LAM_MIN,
               gamma={name: s.gamma for name, s in SCHEMES.items()}, snapshots=out)
    write_json_and_markdown(res, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
