"""``tether drag --axial A --equatorial B [--panels N] [--order Q] [--json]``: the axial
drag coefficient (eta = U = 1) of the rigid spheroid with those semi-axes, with the exact
value and the relative error."""
import json
import time

from .. import __version__
from .common import add_threads_argument, int_at_least, positive, set_threads

# The solver modules are imported inside run(), not at the top: ``tether`` sets the BLAS
# thread variables from --threads (common.limit_blas_threads) before numpy is first loaded,
# and ``tether --help`` stays fast.


def add_parser(sub):
    p = sub.add_parser("drag", help="axial drag of a rigid spheroid (eta = U = 1)",
                       description="Drag coefficient D of a rigid spheroid translating along "
                       "its axis with unit velocity in a fluid of unit viscosity (force "
                       "-D e_z), by the boundary-integral resistance solve, with the exact "
                       "value for comparison.")
    p.add_argument("--axial", type=positive("--axial"), required=True,
                   help="semi-axis along the direction of motion")
    p.add_argument("--equatorial", type=positive("--equatorial"), required=True,
                   help="equatorial semi-axis")
    p.add_argument("--panels", type=int_at_least("--panels", 2), default=8,
                   help="uniform panels in the polar angle before refinement toward the "
                   "points of highest curvature (default 8); the output reports the total")
    p.add_argument("--order", type=int_at_least("--order", 4), default=16,
                   help="Gauss-Legendre nodes per panel (default 16)")
    add_threads_argument(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)
    return p


def run(args):
    from ..bie.exact import spheroid_drag
    from ..bie.rigid import rigid_traction
    from ..surface.shapes import sphere, spheroid

    set_threads(args.threads)
    t0 = time.perf_counter()
    rigid_traction(sphere(1.0, 2, n=args.order))  # load or compile the kernels
    jit_seconds = time.perf_counter() - t0
    t0 = time.perf_counter()
    mer = spheroid(args.axial, args.equatorial, n_uniform=args.panels, n=args.order)
    res = rigid_traction(mer)
    seconds = time.perf_counter() - t0
    exact = spheroid_drag(args.axial, args.equatorial)
    out = dict(drag=res.drag, exact=exact, rel_error=abs(res.drag - exact) / exact,
               axial=args.axial, equatorial=args.equatorial,
               aspect_ratio=max(args.axial, args.equatorial) / min(args.axial, args.equatorial),
               panels=mer.n_panels, base_panels=args.panels, order=args.order,
               nodes=mer.n_nodes, unknowns=res.n_unknowns, residual=res.residual,
               null_component=res.null_component,
               refinement_steps=res.refinement_steps, seconds=seconds, jit_seconds=jit_seconds,
               version=__version__)
    if args.json:
        print(json.dumps(out))
    else:
        print(f"drag D = {res.drag:.15g}   (exact {exact:.15g}, relative error "
              f"{out['rel_error']:.2e})")
        print(f"{mer.n_panels} panels x {args.order} nodes = {mer.n_nodes} nodes, "
              f"{res.n_unknowns} unknowns, {seconds:.3f} s (kernel load {jit_seconds:.2f} s)")
    return 0
