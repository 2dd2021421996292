"""``tether drag --axial A --equatorial B [--panels N] [--order Q] [--json]``: the axial
drag coefficient (eta = U = 1) of the rigid spheroid with those semi-axes, with the exact
value and the relative error."""
import json
import time

from .. import __version__
from .common import InputError, add_threads_argument, int_in, real_in, set_threads

#: semi-axes in [1e-6, 1e6] (units of R0): the drag scales with the size, and the solve
#: reproduces the exact value to <= 2e-16 at both ends (a sphere of radius 1e100 gives nan)
SEMI_AXIS_MIN, SEMI_AXIS_MAX = 1e-6, 1e6
#: aspect ratio max/min of the semi-axes at most 200: the resistance solve is tested
#: against the exact drag up to aspect ratio 200 (tests/test_bie_rigid.py)
MAX_ASPECT_RATIO = 200.0
#: --panels in [2, 128]: the dense system has 2 x panels x order unknowns (plus the tip
#: refinement); measured: 128 panels x 32 nodes at aspect ratio 200 took 31 s and 2.5 GB
#: --order in [5, 32]: with 4 nodes the interpolants of coarse panels miss the axis or
#: their neighbour (measured: 24 of 400 random spheroids in range fail to build, none
#: with 5 or 6 nodes)
PANELS_MAX, ORDER_MIN, ORDER_MAX = 128, 5, 32

# The solver modules are imported inside run(), not at the top, so that ``tether --help``
# and the input checks stay fast.


def add_parser(sub):
    p = sub.add_parser("drag", help="axial drag of a rigid spheroid (eta = U = 1)",
                       description="Drag coefficient D of a rigid spheroid translating along "
                       "its axis with unit velocity in a fluid of unit viscosity (force "
                       "-D e_z), by the boundary-integral resistance solve, with the exact "
                       "value for comparison.")
    axis = real_in("semi-axis", SEMI_AXIS_MIN, SEMI_AXIS_MAX)
    p.add_argument("--axial", type=real_in("--axial", SEMI_AXIS_MIN, SEMI_AXIS_MAX),
                   required=True, help=f"semi-axis along the direction of motion, in "
                   f"{axis.accepted}")
    p.add_argument("--equatorial", type=real_in("--equatorial", SEMI_AXIS_MIN,
                                                SEMI_AXIS_MAX), required=True,
                   help=f"equatorial semi-axis, in {axis.accepted}; the aspect ratio "
                   f"max/min of the two is at most {MAX_ASPECT_RATIO:g}")
    p.add_argument("--panels", type=int_in("--panels", 2, PANELS_MAX), default=8,
                   help="uniform panels in the polar angle before refinement toward the "
                   f"points of highest curvature, in [2, {PANELS_MAX}] (default 8); the "
                   "output reports the total")
    p.add_argument("--order", type=int_in("--order", ORDER_MIN, ORDER_MAX), default=16,
                   help=f"Gauss-Legendre nodes per panel, in [{ORDER_MIN}, {ORDER_MAX}] "
                   "(default 16)")
    add_threads_argument(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)
    return p


def check_aspect_ratio(axial, equatorial):
    """InputError unless max/min of the semi-axes is at most MAX_ASPECT_RATIO."""
    ratio = max(axial, equatorial) / min(axial, equatorial)
    if ratio > MAX_ASPECT_RATIO * (1 + 1e-12):     # 2e-4 / 1e-6 is 200 to round-off
        raise InputError(f"--axial / --equatorial: the aspect ratio max/min must be in "
                         f"[1, {MAX_ASPECT_RATIO:g}] (the range the resistance solve is "
                         f"tested on), got {ratio:.6g}")


def run(args):
    check_aspect_ratio(args.axial, args.equatorial)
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
