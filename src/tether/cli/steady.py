"""``tether steady --delta D --bo B --out FILE.h5 [--seed FILE.h5]``: one stationary
settling vesicle, reached by continuation (from the seed, or from Bo = 0), written
atomically to an HDF5 file (layout: :mod:`tether.steady.files`).  A solver that does not
converge exits with status 3, writes nothing at the output path and explains why on
stderr."""
import logging
import sys
import time

from .common import InputError, add_case_arguments, add_threads_argument, int_at_least, \
    number, set_threads

# The solver modules are imported inside run(), not at the top: ``tether`` sets the BLAS
# thread variables from --threads (common.limit_blas_threads) before numpy is first loaded,
# and ``tether --help`` stays fast.


def add_parser(sub):
    p = sub.add_parser("steady", help="one stationary settling vesicle (HDF5 output)",
                       description="Stationary shape, tension and velocity of a vesicle of "
                       "excess area Delta settling at Bond number Bo (units R0, kappa, eta: "
                       "docs/theory.md), "
                       "reached by continuation in Bo (and Delta) from --seed or from the "
                       "Bo = 0 Helfrich shape.")
    add_case_arguments(p)
    p.add_argument("--out", required=True, help="output HDF5 file (written atomically)")
    p.add_argument("--seed", help="HDF5 state to continue from (a neighbouring state)")
    p.add_argument("--bo-step", type=number("--bo-step", 0.0, strict=True), default=20.0,
                   help="initial continuation step in Bo (default 20; halved on failure)")
    p.add_argument("--order", type=int_at_least("--order", 6), default=16,
                   help="Gauss-Legendre nodes per panel (default 16)")
    p.add_argument("--mesh-tol", type=number("--mesh-tol", 0.0, strict=True), default=1e-10,
                   help="panel refinement tolerance on the Legendre tails of psi, H, gamma "
                   "(default 1e-10)")
    p.add_argument("--tol", type=number("--tol", 0.0, strict=True), default=1e-9,
                   help="outer-iteration tolerance on the relative change of traction and "
                   "state (default 1e-9; the first-kind traction solve is noisy at ~1e-10)")
    p.add_argument("--max-panels", type=int_at_least("--max-panels", 4), default=240,
                   help="refuse shapes that need more panels (default 240)")
    add_threads_argument(p)
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=run)
    return p


def run(args):
    from ..steady.files import read_state, write_state
    from ..analysis.measure import measure, profile_from_state
    from ..steady.continuation import continuation
    from ..steady.state import ConvergenceError, ResolutionError, SteadySettings

    set_threads(args.threads)
    settings = SteadySettings(n=args.order, mesh_tol=args.mesh_tol, tol=args.tol,
                              max_panels=args.max_panels)
    quiet = args.quiet

    def progress(msg):
        if not quiet:
            print(f"[tether steady] {msg}", file=sys.stderr, flush=True)

    logging.basicConfig(level=logging.WARNING)
    seed = None
    if args.seed:
        try:
            seed = read_state(args.seed)
        except (OSError, KeyError, ValueError) as exc:
            raise InputError(f"--seed {args.seed}: cannot read a tether steady state ({exc})")
        if seed.n != settings.n:
            raise InputError(f"--seed has {seed.n} nodes per panel but --order is {settings.n}")
    t0 = time.perf_counter()
    try:
        state, path = continuation(args.delta, args.bo, seed=seed, settings=settings,
                                   bond_step=args.bo_step, progress=progress)
    except (ConvergenceError, ResolutionError) as exc:
        print(f"tether steady: no stationary state written: {exc}", file=sys.stderr)
        return 3
    m = measure(profile_from_state(state))
    total = time.perf_counter() - t0
    write_state(args.out, state, m, settings, path_record=path,
                extra=dict(continuation_seconds=total, continuation_steps=len(path),
                           seed=str(args.seed or "")))
    progress(f"wrote {args.out}: U = {state.velocity:.10g}, tether radius "
             f"{m['tether_radius']:.6g}, length {m['tether_length']:.6g}, residual "
             f"{state.info['residual']:.1e}, {total:.1f} s")
