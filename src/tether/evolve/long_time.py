"""The long-time limit of a time-dependent run against the stationary solver
(``studies/long_time_comparison.py`` writes it).

RUN.h5 is a `tether evolve` run from the prolate spheroid to stationarity; STATE.h5 is the
`tether steady` state at the same (Delta, Bo).  Both files carry the measurements of
tether.analysis.measure under the same attribute names.  Compared, as relative
differences, against these targets:

    velocity U            1e-4
    tether_radius r       1e-3
    tether_length L       1e-3
    daughter_radius R2    1e-3

Also recorded: whether the run ended stationary (both criteria of tether.evolve.stepper), its
final time, steps, conservation errors (area, volume, max div_s u at the grid nodes) and
wall time.  The speed-up is the run's wall time over the stationary solver's time for
the same state, its `continuation_seconds`: the whole continuation from its seed (Bo = 0 for
the first state of a chain), as measured by `tether steady`.

To separate the two discretisations from the dynamics, the stationary state is also put on
the time stepper's grid at the run's final N and at twice that N (equidistributed, with
the time stepper's own tension solve): its U and co-moving velocity there.

How the stationarity test fired: the relative shape-change rate (history ``shape_rate``)
in the last few unit-time windows of the run (mean, min and max over the steps in each),
and the e-folding time of its decay from a log-linear fit over the last 30 time units.
"""
import numpy as np

from ..analysis.markdown import markdown_table
from ..analysis.rest import end_state
from ..analysis.relaxation import e_folding_time
from ..steady.files import read_attrs
from ..version import code_version
from .files import read_record
from .frame import Frame
from .initial import initial_state
from .settings import EvolveSettings
from .spectral import basis

TARGETS = {"velocity": 1e-4, "tether_radius": 1e-3, "tether_length": 1e-3,
           "daughter_radius": 1e-3}


def steady_on_evolve_grid(steady_path, delta, bond, N):
    """U and co-moving velocity of the stationary shape on an evolve grid of N nodes."""
    s = EvolveSettings(N=N)
    st = initial_state(delta, steady_path, s)
    d = Frame(basis(N, s.q, s.n), st.r, st.z, bond, 0.0).diagnostics()
    return dict(N=N, velocity=d["velocity"],
                comoving=d["rigid_residual"] / abs(d["velocity"]))


def shape_rate_decay(time, shape_rate, windows=4, fit_span=30.0):
    """The shape-change rate near the end of a run's history (``time``, ``shape_rate``):
    mean, min and max over the steps of each of the last ``windows`` unit-time windows, and
    the e-folding time of its decay over the last ``fit_span`` time units."""
    t, rate = np.asarray(time, dtype=float), np.asarray(shape_rate, dtype=float)
    rows = []
    for k in range(windows):
        m = (t > t[-1] - k - 1.0) & (t <= t[-1] - k)
        rows.append(dict(t_from=float(t[-1] - k - 1.0), t_to=float(t[-1] - k),
                         steps=int(m.sum()), mean=float(rate[m].mean()),
                         min=float(rate[m].min()), max=float(rate[m].max())))
    m = t > t[-1] - fit_span
    return dict(windows=rows, efold_time=e_folding_time(t[m], rate[m]), fit_span=fit_span)


def target_rows(ev, st, targets=TARGETS):
    """One row per quantity of ``targets`` ({attribute: relative target}): its value in the
    run's attributes ``ev`` and the state's ``st``, their relative difference, and whether
    that meets the target."""
    return end_state(ev, st, targets, run_key="evolve")


def compare(evolve_path, steady_path):
    """The long-time comparison of the run ``evolve_path`` with the state ``steady_path``
    (module docstring); ValueError unless both are at the same (Delta, Bo)."""
    ev = read_attrs(evolve_path)
    st = read_attrs(steady_path)
    for key in ("delta", "bo"):
        if abs(float(ev[key]) - float(st[key])) > 1e-12 * max(1.0, abs(float(st[key]))):
            raise ValueError(f"{key} differs: {ev[key]} in {evolve_path}, {st[key]} in "
                             f"{steady_path}; compare runs at the same (Delta, Bo)")
    rows = target_rows(ev, st)
    history = read_record(evolve_path).history
    steady_seconds = float(st["continuation_seconds"])
    N = int(ev["n_grid"])
    on_grid = [steady_on_evolve_grid(steady_path, float(st["delta"]), float(st["bo"]), n)
               for n in (N, 2 * N)]
    for g in on_grid:
        g["velocity_relative_difference"] = abs(g["velocity"] / float(st["velocity"]) - 1.0)
    return dict(
        delta=float(ev["delta"]), bo=float(ev["bo"]), evolve_file=evolve_path,
        steady_file=steady_path, rows=rows, all_met=all(r["met"] for r in rows),
        stationary=bool(ev["stationary"]), final_time=float(ev["final_time"]),
        steps=int(ev["steps"]), area_drift=float(ev["area_drift"]),
        volume_drift=float(ev["volume_drift"]),
        max_surface_divergence=float(ev["max_surface_divergence"]),
        evolve_wall_seconds=float(ev["wall_seconds"]), steady_seconds=steady_seconds,
        steady_seed=str(st.get("seed", "")) or "Bo = 0",
        steady_on_evolve_grid=on_grid,
        shape_rate=shape_rate_decay(history["time"], history["shape_rate"]),
        speed_up=float(ev["wall_seconds"]) / steady_seconds,
        evolve_version=str(ev["version"]), steady_version=str(st["version"]),
        version=code_version())


def markdown(res):
    """The comparison ``res`` of :func:`compare` as a Markdown page."""
    lines = [f"Long-time limit of `{res['evolve_file']}` against `{res['steady_file']}` "
             f"(Delta = {res['delta']:g}, Bo = {res['bo']:g}).", ""]
    keys = ("quantity", "evolve", "steady", "relative_difference", "target", "met")
    lines += markdown_table(
        ["quantity", "time-dependent", "stationary solver", "relative difference", "target",
         "met"], [[r[k] for k in keys] for r in res["rows"]],
        formats=[None, ".8g", ".8g", ".1e", "g", lambda met: "yes" if met else "NO"])
    lines += ["", f"Run: stationary = {res['stationary']}, t = {res['final_time']:.4g}, "
              f"{res['steps']:,} steps, {res['evolve_wall_seconds']:.0f} s; area drift "
              f"{res['area_drift']:.1e}, volume drift {res['volume_drift']:.1e}, max div_s u "
              f"{res['max_surface_divergence']:.1e}.  Stationary solver: "
              f"{res['steady_seconds']:.1f} s for the continuation to this state from its "
              f"seed ({res['steady_seed']}); speed-up "
              f"{res['speed_up']:.0f}x.", "",
              "The stationary shape on the time stepper's grid (its own tension solve): "
              + "; ".join(f"N = {g['N']}: U differs from the stationary solver's by "
                          f"{g['velocity_relative_difference']:.1e}, co-moving velocity "
                          f"{g['comoving']:.1e} |U|" for g in res["steady_on_evolve_grid"])
              + ".", ""]
    sr = res["shape_rate"]
    lines += ["Relative shape-change rate at the end of the run (per unit time; mean, min and "
              "max over the steps of each window): "
              + "; ".join(f"t = {w['t_from']:.1f}-{w['t_to']:.1f}: {w['mean']:.1e} "
                          f"({w['min']:.1e}-{w['max']:.1e}, {w['steps']} steps)"
                          for w in sr["windows"])
              + f".  It decays with e-folding time {sr['efold_time']:.1f} (log-linear fit over "
              f"the last {sr['fit_span']:g} time units).", ""]
    return "\n".join(lines)
