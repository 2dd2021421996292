"""Would an exact Jacobian let the Fig. 1 run take long steps on its slow drift?

Usage: python studies/exact_jacobian_probe.py --evolve data/full/evolve/fig1_continued.h5
           --out data/full/benchmarks/exact_jacobian_probe.json

The state is the final one of --evolve (Delta = 0.97, Bo = 490, t = 2).  The Jacobians
W, J_fd, J_ex and the banded J_band5, J_band20 (in the centroid pressure gauge) and the
steps are tether.evolve.jacobian_probe's; its docstring describes them.

Measured and written to OUT.json (a line per item on stderr):

1. Translation invariance: V does not change when the shape is shifted along z, so
   max |M e_z| should vanish for each Jacobian M (e_z: the uniform shift of every node).
2. The eigenvalues with the largest real part of W, J_ex and the banded ones, and where the
   eigenvector peaks (r, z of the node, share of the normal component).  A positive eigenvalue lam
   makes the stage matrix I - g h M singular at h = 1 / (g lam).
3. ROS2 trial steps (tether.evolve.scheme, the dense M in place of the saddle-point stage
   solve, velocities taken in the frame moving with the initial U) for M = W and
   the other Jacobians: the error estimate max |e.n| against the difference to two half steps.
4. Backward Euler solved by Newton-Krylov (GMRES on difference products of V, right-
   preconditioned by the W stage solve): Newton residual history at two step sizes.

One core, about 5 minutes at N = 352.
"""
import argparse
import sys
import time

import numpy as np

from tether import code_version, threads
from tether.atomic import write_json_and_markdown
from tether.evolve.files import read_record
from tether.evolve.jacobian_probe import NEWTON_STEPS, Probe


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--evolve", required=True)
    p.add_argument("--out", required=True)
    a = p.parse_args(argv)
    threads.limit(1)
    t_start = time.perf_counter()
    rec = read_record(a.evolve)
    probe = Probe(rec)
    out = dict(source=a.evolve, time=rec.state.t, N=probe.N, velocity=probe.U0,
               version=code_version())
    M, seconds = probe.jacobians()
    out["seconds"] = seconds
    out["translation_defect"] = {k: float(np.max(np.abs(m @ probe.shift)))
                                 for k, m in M.items()}
    out["norm2"] = {k: float(np.linalg.norm(m, 2)) for k, m in M.items()}
    log("[1] max |M e_z|: " + ", ".join(f"{k} {v:.2e}"
                                         for k, v in out["translation_defect"].items()))
    stepped = [k for k in M if k != "J_fd"]
    out["leading_eigenvalues"] = {k: probe.leading_eigenvalues(M[k]) for k in stepped}
    for k, rows in out["leading_eigenvalues"].items():
        log(f"[2] {k}: " + ", ".join(f"{r['re']:.3g}{r['im']:+.2g}i (r {r['r']:.4f}, "
                                      f"z {r['z']:.2f})" for r in rows))
    out["ros2"] = {k: probe.ros2_trials(M[k]) for k in stepped}
    for k, rows in out["ros2"].items():
        for r in rows:
            log(f"[3] {k} h {r['h']:g}: " + (f"estimate {r['estimate']:.2e}, two half steps "
                                             f"{r['two_half_steps']:.2e}" if "estimate" in r
                                             else f"failed: {r['failed']}"))
    out["backward_euler"] = [probe.backward_euler(h) for h in NEWTON_STEPS]
    for row in out["backward_euler"]:
        log(f"[4] h {row['h']:g}: normal residual " + " -> ".join(
            f"{n['normal_residual']:.1e}" for n in row["newton"])
            + f" ({row['newton'][-1]['evaluations']} velocity solves, {row['seconds']:.0f} s)")
    out["wall_seconds"] = time.perf_counter() - t_start
    write_json_and_markdown(out, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
