"""Why the stationary continuation stalled on thin tethers (Delta = 0.93 at Bo ~ 900), measured.

Usage: python studies/stall_diagnosis.py --states S1.h5 S2.h5 ... --crossing B1 B2 ...
           --probe B --mesh-tols T1 T2 ... --max-panels N --out OUT.json --md OUT.md

The states (tether steady files of one chain, increasing Bo: config/range.yaml's
range.stall_study) are the probes; from the next-to-last the study continues the chain
itself (thin-tether settings, at most --max-panels panels) to each --crossing Bo, all
between the last two states.  What is measured (tether.steady.stall, tether.analysis.stall):

1. **Quadrature of the traction on the thin tube**: t_rig at fixed shape on split panels
   and with 24 nodes per panel, at every input state and the crossing state --probe.
2. **Conditioning of the first-kind solve** there: the singular values of the deflated,
   equilibrated single layer against r^4 / L, its near-null mode, the rounding noise of
   t_rig and the shape's response to the first two modes.
3. **The fixed point** at every crossing Bo: the leading eigenvalue mu of the outer map
   t -> t_rig(shape(t)) and the frozen-traction Jacobian's smallest singular value; the Bo
   where mu = 1; the smoothness of U/Bo, r and L across the crossing.
4. **The first Newton of a step** from the first two crossing states to a step twice as
   long: the secant and aligned predictors against the converged state.
5. **The default settings at the stall**: the outer iteration at --probe + 0.5 from the
   probe and the crossing state before it, and the independent residual of the probe on
   meshes of each of --mesh-tols.

Writes OUT.json (every number) and OUT.md (its tables).  One core, about 3 CPU minutes.
"""
import argparse
import sys
import time

from tether import code_version, threads
from tether.analysis.stall import fixed_point_row, markdown, probe_row, \
    residual_against_mesh, smoothness, unit_crossing
from tether.atomic import write_json_and_markdown
from tether.bie.rigid import rigid_traction
from tether.steady.continuation import aligned_predict
from tether.steady.files import read_state
from tether.steady.solve import solve_state
from tether.steady.stall import continue_through, default_settings_trace, \
    predictor_errors, thin_tether_settings
from tether.steady.state import state_meridian


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def parse(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--states", nargs="+", required=True)
    ap.add_argument("--crossing", nargs="+", type=float, required=True)
    ap.add_argument("--probe", type=float, required=True)
    ap.add_argument("--mesh-tols", nargs="+", type=float, required=True)
    ap.add_argument("--max-panels", type=int, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--md", required=True)
    args = ap.parse_args(argv)
    if len(args.states) < 2:
        ap.error(f"--states: {len(args.states)} state given, need at least 2")
    crossing = args.crossing
    if len(crossing) < 2 or any(b1 <= b0 for b0, b1 in zip(crossing[:-1], crossing[1:])):
        ap.error(f"--crossing: {crossing}: need at least 2 Bond numbers, increasing")
    if args.probe not in crossing[1:]:
        ap.error(f"--probe: {args.probe:g} must be one of --crossing after the first "
                 f"({crossing[1:]})")
    if args.max_panels < 1 or any(not 0 < t < 1 for t in args.mesh_tols):
        ap.error(f"--max-panels {args.max_panels}, --mesh-tols {args.mesh_tols}: need "
                 "max-panels >= 1 and every mesh tolerance in (0, 1)")
    return ap, args


def main(argv=None):
    ap, args = parse(argv)
    threads.limit(1)
    t_start = time.process_time()
    try:
        states = [read_state(p) for p in args.states]
    except (OSError, ValueError) as exc:
        ap.error(f"--states: {exc}")
    bonds = [s.bond for s in states]
    if any(b1 <= b0 for b0, b1 in zip(bonds[:-1], bonds[1:])) or \
            len({s.delta for s in states}) > 1:
        ap.error(f"--states: Bo {bonds}, Delta {[s.delta for s in states]}: the states of "
                 "one chain (one Delta), increasing Bo")
    if not bonds[-2] < args.crossing[0] <= args.crossing[-1] < bonds[-1]:
        ap.error(f"--crossing: {args.crossing} must lie between the last two states' Bo "
                 f"({bonds[-2]:g}, {bonds[-1]:g})")
    settings = thin_tether_settings(args.max_panels)
    rigid_traction(state_meridian(states[0].mesh, states[0].X))  # load the kernels
    result = dict(version=code_version(), delta=states[0].delta)
    base = states[-2]
    log(f"continuing from Bo {base.bond:g} to {args.crossing}")
    chain = continue_through(base, base.info.get("previous"), args.crossing, settings)
    near = chain[args.probe]
    result["probes"] = []
    for st in sorted(states + [near], key=lambda s: s.bond):
        log(f"Bo {st.bond:g}: quadrature, conditioning")
        result["probes"].append(probe_row(st))
    result["crossing"] = []
    for bo, st in sorted(chain.items()):
        row = fixed_point_row(st, plain_too=bo == args.probe)
        log(f"Bo {bo:g}: mu = {row['mu']:.4f} (spread {row['spread']:.3f})")
        result["crossing"].append(row)
    result["smoothness"] = smoothness(result["crossing"])
    crossing_bo = unit_crossing([(row["bo"], row["mu"]) for row in result["crossing"]])
    if crossing_bo is not None:
        result["mu_crossing_bo"] = crossing_bo
    # the first Newton of a step: from the first two crossing states to a step twice as long
    prev, st = chain[args.crossing[0]], chain[args.crossing[1]]
    bo = st.bond + 2 * (st.bond - prev.bond)
    target = solve_state(st.delta, bo, seed=aligned_predict(st, prev, "bond", bo),
                         settings=settings)
    log("predictors")
    result["predictors"] = predictor_errors(prev, st, target)
    log("default settings near the stall")
    before = chain[max(b for b in chain if b < near.bond)]
    result["old_settings"] = default_settings_trace(near, before, near.bond + 0.5,
                                                    args.max_panels)
    log("residual against the mesh")
    result["residual_mesh"] = residual_against_mesh(near, args.mesh_tols, settings)
    result["cpu_seconds"] = time.process_time() - t_start
    write_json_and_markdown(result, args.out, args.md, markdown)
    log(f"done in {result['cpu_seconds']:.0f} CPU s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
