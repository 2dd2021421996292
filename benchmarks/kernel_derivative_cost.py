"""The cost of one velocity of the kernel derivative: vector products against the matrix S_g.

Usage: python benchmarks/kernel_derivative_cost.py
           --out data/full/benchmarks/kernel_derivative_cost.csv

:func:`tether.evolve.mechanics.kernel_derivative` needs one grid velocity S_g(X) Df per
direction (N directions for a stability spectrum in the normal gauge, 2N for the full
Jacobian).  Two ways to get it, timed in turn on the same shape (a prolate spheroid of
aspect ratio 2 on the time stepper's grid) and the same traction, median of 3:

* ``vector``: the traction to the Gauss-Legendre nodes, the assembled single layer
  applied to it, the result back to the grid (:func:`tether.evolve.mechanics.grid_velocity`);
* ``matrix``: the (2N, 2N) grid matrix S_g formed first
  (:func:`tether.evolve.mechanics.grid_single_layer`, an O(N^3) product), then applied.

``assembly`` is the single layer's assembly alone, common to both.  Columns: N,
assembly_seconds, vector_seconds, matrix_seconds, ratio (matrix / vector),
relative_difference (max |u_matrix - u_vector| / max |u_vector|).  One thread.
"""
import argparse
import csv
import sys
import time

import numpy as np

from tether import threads
from tether.atomic import atomic_output
from tether.bie.single_layer import single_layer_matrix
from tether.evolve import spectral
from tether.evolve.mechanics import grid_single_layer, grid_velocity, meridian

SIZES = (352, 704, 1056, 1408, 1760, 2112)
REPEATS = 3


def matrix_velocity(B, r, z, Df):
    return grid_single_layer(B, single_layer_matrix(meridian(B, r, z))) @ Df


def timed(f, *args):
    t0 = time.perf_counter()
    out = f(*args)
    return time.perf_counter() - t0, out


def row(N):
    B = spectral.basis(N)
    r, z = np.sin(B.theta), -2.0 * np.cos(B.theta)
    Df = np.random.default_rng(0).standard_normal(2 * N)
    grid_velocity(B, r, z, Df)      # compile and warm the caches
    t_asm, t_vec, t_mat = [], [], []
    for _ in range(REPEATS):
        t_asm.append(timed(lambda: single_layer_matrix(meridian(B, r, z)))[0])
        t, u_vec = timed(grid_velocity, B, r, z, Df)
        t_vec.append(t)
        t, u_mat = timed(matrix_velocity, B, r, z, Df)
        t_mat.append(t)
    vec, mat = float(np.median(t_vec)), float(np.median(t_mat))
    return dict(N=N, assembly_seconds=float(np.median(t_asm)), vector_seconds=vec,
                matrix_seconds=mat, ratio=mat / vec,
                relative_difference=float(np.max(np.abs(u_mat - u_vec)) / np.max(np.abs(u_vec))))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--sizes", type=int, nargs="*", default=list(SIZES))
    a = ap.parse_args(argv)
    threads.limit(1)
    bad = [n for n in a.sizes if n < 8 or n % 8]
    if bad:
        print(f"--sizes: grid sizes must be multiples of 8 and >= 8, got {bad}", file=sys.stderr)
        return 2
    rows = []
    for N in a.sizes:
        rows.append(row(N))
        print(f"[kernel_derivative_cost] N = {N}: vector {rows[-1]['vector_seconds']:.3f} s, "
              f"matrix {rows[-1]['matrix_seconds']:.3f} s, ratio {rows[-1]['ratio']:.2f}",
              file=sys.stderr, flush=True)
    with atomic_output(a.out) as tmp, open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
