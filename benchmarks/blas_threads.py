"""Dense solves with 1 or 2 BLAS threads, alone and beside a busy process (why jobs use 1).

Usage: python benchmarks/blas_threads.py --out data/full/benchmarks/blas_threads.csv

For n = 352 (the evolve tension system at N = 352) and n = 1056 (its stage system), the
median of 7 solves of a random n x n system is timed in a fresh interpreter with
OPENBLAS_NUM_THREADS = 1 or 2: on an otherwise idle machine, and beside a busy process
(matrix products) that itself uses 1 or 2 BLAS threads -- two Snakemake jobs on two
cores, with and without the one-thread rule.  Columns: n, blas_threads,
competitor_threads (0: no competitor), median_seconds.
"""
import argparse
import subprocess
import sys
import time

from tether.atomic import atomic_output
from tether.threads import environment

TIMER = r"""
import time, numpy as np
n = {n}
rng = np.random.default_rng(0)
A = rng.random((n, n)) + n * np.eye(n); b = rng.random(n)
np.linalg.solve(A, b)
ts = []
for _ in range(7):
    t0 = time.perf_counter(); np.linalg.solve(A, b); ts.append(time.perf_counter() - t0)
print(sorted(ts)[3])
"""

BUSY = r"""
import numpy as np
A = np.random.default_rng(1).random((600, 600))
while True:
    A = A @ A; A /= np.abs(A).max()
"""


def timed(n, threads):
    out = subprocess.run([sys.executable, "-c", TIMER.format(n=n)], env=environment(threads),
                         check=True, capture_output=True, text=True).stdout
    return float(out.strip())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    rows = []
    for competitor in (0, 1, 2):
        busy = None
        if competitor:
            busy = subprocess.Popen([sys.executable, "-c", BUSY], env=environment(competitor))
            time.sleep(1.0)
        try:
            for n in (352, 1056):
                for threads in (1, 2):
                    t = timed(n, threads)
                    rows.append((n, threads, competitor, t))
                    print(f"n = {n}, {threads} BLAS threads, competitor threads {competitor}: "
                          f"{t * 1e3:.2f} ms", file=sys.stderr, flush=True)
        finally:
            if busy is not None:
                busy.kill()
                busy.wait()
    with atomic_output(args.out) as tmp:
        tmp.write_text("n,blas_threads,competitor_threads,median_seconds\n"
                       + "".join(f"{n},{k},{c},{t:.6g}\n" for n, k, c, t in rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
