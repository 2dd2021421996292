"""``tether stability``: the leading eigenvalues of the linearised evolution about a
stationary state, written into the state file.

    tether stability --state FILE.h5 [--grid N [N ...]] [--count K] [--gauge G] [--full]
                     [--pressure-gauge P]

FILE.h5 is a ``tether steady`` state.  For every grid size N the state is put on the time
stepper's Fourier grid (as ``tether evolve --initial FILE.h5 --grid N`` starts from it) and
the spectra of :mod:`tether.evolve.stability` are computed: the shape spectrum (normal-displacement
problem, the translation and the area and volume directions removed), and with ``--full``
also the spectrum of the whole 2N x 2N Jacobian with the normal share of each eigenvector
(which eigenvalues belong to the motion of the nodes) and that of the frozen-kernel Jacobian
of the time stepper.  Results go to the group ``/stability/N<N>`` of FILE.h5 (replaced if
present; the rest of the file is untouched), written atomically: the file is copied, the
copy extended and renamed over FILE.h5, so it is never half-written.

Layout of ``/stability/N<N>``: datasets ``eigenvalues`` (K, 2: real, imaginary parts, largest
real part first), ``eigenvectors_re``/``eigenvectors_im`` (N, K: normal displacement at the
grid nodes), ``grid_r``, ``grid_z``; with ``--full`` also ``full_eigenvalues`` (K, 2),
``full_normal_share`` (K), ``frozen_eigenvalues`` (K, 2), ``frozen_normal_problem`` (K, 2).
Attributes: ``N``, ``gauge``, ``pressure_gauge``, ``velocity`` (U on this grid), ``comoving``
(max |u - U e_z| / |U|: how far the state is from a fixed point of this grid's equations),
``leading`` (largest real part), ``stable`` (leading < 0), ``relaxation_time`` (-1/leading
if stable, else NaN),
``translation_eigenvalue`` (re, im), ``translation_overlap``, ``constraints_removed``,
``seconds``, ``version``; with ``--full`` ``tangential_defect``.

Exit status: 0 done; 2 bad input (one line naming the parameter), nothing written.
"""
import os
import shutil
import sys
import time

from .common import InputError, add_threads_argument, int_in, set_threads

#: --grid in [32, 4096], a multiple of 8: the time stepper's grids (tether evolve --grid)
GRID_MIN, GRID_MAX = 32, 4096
#: --count in [1, 1000]: eigenvalues kept per spectrum
COUNT_MAX = 1000
#: --pressure-gauge: tether.evolve.frame.PRESSURE_GAUGES (spelled here so that the parser
#: needs no numpy; tests/test_evolve_gauge.py checks they agree); rear is the default here
PRESSURE_GAUGE_NAMES = ("rear", "fit", "front", "mean", "subtracted", "none")

# The solver modules are imported inside run(), not at the top, so that ``tether --help``
# and the input checks stay fast.


def add_parser(sub):
    p = sub.add_parser(
        "stability", help="leading eigenvalues about a stationary state (into its file)",
        description="Linear stability of a stationary state of tether steady on the time "
        "stepper's discretisation: the leading eigenvalues of the linearised evolution in the "
        "co-moving frame, with the translation mode removed, written into the state file "
        "(group /stability/N<N>).")
    p.add_argument("--state", required=True, help="HDF5 state written by tether steady "
                   "(extended in place, atomically)")
    p.add_argument("--grid", type=int_in("--grid", GRID_MIN, GRID_MAX, multiple_of=8),
                   nargs="+", default=[256],
                   help=f"Fourier grid sizes N, integers in [{GRID_MIN}, {GRID_MAX}], "
                   "multiples of 8 (default 256); two or more show the convergence")
    p.add_argument("--count", type=int_in("--count", 1, COUNT_MAX), default=8,
                   help=f"eigenvalues kept per spectrum, in [1, {COUNT_MAX}] (default 8)")
    p.add_argument("--gauge", choices=("normal", "remeshed"), default="normal",
                   help="how a shape perturbation sits on the grid: nodes on the fixed "
                   "normals (default) or re-equidistributed as the time stepper does "
                   "(2N more remeshings per grid)")
    p.add_argument("--pressure-gauge", choices=PRESSURE_GAUGE_NAMES, default="rear",
                   help="which uniform normal traction the linearisation removes from the "
                   "traction jump (it drives no flow, but the grid's Jacobian depends on it; "
                   "docs/stability.md, \"The pressure gauge\"): rear (n . Df = 0 at the "
                   "rear pole, the default), fit, front, mean, subtracted, none")
    p.add_argument("--full", action="store_true",
                   help="also the whole Jacobian's spectrum with normal shares (2N "
                   "single-layer assemblies per grid instead of N)")
    add_threads_argument(p)
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=run)
    return p


def _check_state(path):
    import h5py

    if not os.path.isfile(path):
        raise InputError(f"--state {path}: no such file")
    try:
        with h5py.File(path, "r") as f:
            missing = [k for k in ("delta", "bo", "velocity") if k not in f.attrs]
            fmt = f.attrs.get("format")
    except OSError as exc:
        raise InputError(f"--state {path}: not an HDF5 file ({exc})")
    if fmt == "tether-evolve-1" or missing:
        raise InputError(f"--state {path}: not a tether steady state (needs the attributes "
                         "delta, bo, velocity of a stationary state)")


def write_stability(path, results, version):
    """Add the spectra to the state file: copy, extend the copy, rename (atomic)."""
    import h5py
    import numpy as np

    from ..atomic import atomic_output

    with atomic_output(path) as tmp:
        shutil.copyfile(path, tmp)
        with h5py.File(tmp, "a") as f:
            top = f.require_group("stability")
            for res in results:
                name = f"N{res['N']}"
                if name in top:
                    del top[name]
                g = top.create_group(name)
                sh = res["shape"]
                lam = np.asarray(sh["eigenvalues"])
                g.create_dataset("eigenvalues", data=np.column_stack([lam.real, lam.imag]))
                g.create_dataset("eigenvectors_re", data=sh["eigenvectors"].real)
                g.create_dataset("eigenvectors_im", data=sh["eigenvectors"].imag)
                g.create_dataset("grid_r", data=res["grid_r"])
                g.create_dataset("grid_z", data=res["grid_z"])
                lead = float(lam.real[0])
                tr = sh["translation"]
                g.attrs.update(dict(
                    N=res["N"], gauge=res["gauge"], pressure_gauge=res["pressure"],
                    velocity=res["velocity"],
                    comoving=res["comoving"],
                    leading=lead, stable=bool(lead < 0),
                    relaxation_time=-1.0 / lead if lead < 0 else float("nan"),
                    translation_eigenvalue=np.array([tr["eigenvalue"].real,
                                                     tr["eigenvalue"].imag]),
                    translation_overlap=tr["overlap"], constraints_removed=sh["rank"],
                    seconds=res["seconds"]["total"], version=version))
                if "full" in res:
                    fl, fz = res["full"], res["frozen"]
                    for key, v in (("full_eigenvalues", fl["eigenvalues"]),
                                   ("frozen_eigenvalues", fz["eigenvalues"]),
                                   ("frozen_normal_problem", fz["normal_problem"])):
                        v = np.asarray(v)
                        g.create_dataset(key, data=np.column_stack([v.real, v.imag]))
                    g.create_dataset("full_normal_share", data=fl["normal_share"])
                    g.attrs["tangential_defect"] = fl["tangential_defect"]


def run(args):
    from .. import __version__
    from ..evolve.stability import stationary_stability

    _check_state(args.state)
    set_threads(args.threads)
    results = []
    for N in args.grid:
        t0 = time.perf_counter()
        res = stationary_stability(args.state, N, count=args.count, full=args.full,
                                   gauge=args.gauge, pressure=args.pressure_gauge)
        results.append(res)
        if not args.quiet:
            lam = res["shape"]["eigenvalues"]
            print(f"[tether stability] N = {N}: leading " + ", ".join(
                f"{x.real:.6g}{x.imag:+.3g}i" for x in lam[:4])
                + f"  (co-moving {res['comoving']:.1e}, {time.perf_counter() - t0:.0f} s)",
                file=sys.stderr, flush=True)
    write_stability(args.state, results, __version__)
    return 0
