"""A run toward rest against the stationary state of the same (Delta, Bo): where it ended,
how its end state compares with ``tether steady``, how it closed in (the late e-folding
against the slowest mode of the linearisation), and what steps it took.

Usage: python -m tether.analysis.rest RUN.h5 STEADY.h5 OUT.json [--formation OTHER.h5]
           [--spectrum SPECTRA.json] [--markdown OUT.md]

RUN.h5 is a run of ``tether evolve`` (either discretisation), STEADY.h5 a ``tether steady``
state, OTHER.h5 a run of the same case on the other discretisation over part of the time
(the overlap: both from the prolate shape); SPECTRA.json the stability study's result
(:mod:`tether.dynamics.stability`).  The
targets of the comparison: U to 1e-5 relative, the tether's radius and length and the
daughter's radius to 1e-4.  Timings are not in it (they change from run to run; the
rule's benchmark record has them), so two runs of the same code write the same file.
"""
import argparse
import json

import h5py
import numpy as np

from ..atomic import atomic_output
from .markdown import markdown_table
from ..version import code_version
from .relaxation import e_folding_time

#: quantity -> relative target of the end state against tether steady
TARGETS = {"velocity": 1e-5, "tether_radius": 1e-4, "tether_length": 1e-4,
           "tether_length_model": 1e-4, "daughter_radius": 1e-4,
           "daughter_radius_pole": 1e-4}
#: times at which the step size is reported
STEP_TIMES = (1.1, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 1000.0, 5000.0)
#: the median step is reported over the run after this time too
LATE_FROM = 20.0


def read(path):
    """(attrs, history) of a tether evolve or tether steady file."""
    with h5py.File(path, "r") as f:
        attrs = {k: (v.item() if hasattr(v, "item") else v) for k, v in f.attrs.items()}
        hist = {k: f["history"][k][()] for k in f["history"]} if "history" in f else {}
    return attrs, hist


def end_state(run, steady, targets=TARGETS, run_key="run"):
    """Rows (quantity, ``run_key``: the run's value, steady, relative difference, target,
    met), one per quantity of ``targets`` ({attribute: relative target})."""
    rows = []
    for k, target in targets.items():
        a, b = float(run[k]), float(steady[k])
        diff = abs(a / b - 1.0)
        rows.append({"quantity": k, run_key: a, "steady": b, "relative_difference": diff,
                     "target": target, "met": bool(diff <= target)})
    return rows


def closing_in(hist, steady_velocity, tau=None):
    """E-folding times over the second half of the run's time of |U / U_steady - 1|, the
    shape-change rate and (panel runs) the co-moving velocity, against tau."""
    t = np.asarray(hist["time"], float)
    late = t >= 0.5 * t[-1]
    out = dict(fit_from=float(t[late][0]), fit_to=float(t[-1]))
    gap = np.abs(np.asarray(hist["velocity"]) / steady_velocity - 1.0)
    series = dict(velocity_gap=gap, shape_rate=hist["shape_rate"])
    if "comoving" in hist:
        series["comoving"] = hist["comoving"]
    for name, y in series.items():
        y = np.asarray(y, float)[late]
        ok = y > 0
        out[f"{name}_efold"] = e_folding_time(t[late][ok], y[ok]) if ok.sum() > 1 else None
    if tau is not None:
        out["relaxation_time"] = tau
        out["velocity_gap_efold_vs_tau"] = out["velocity_gap_efold"] / tau - 1.0
    return out


def steps(hist):
    """The step size at STEP_TIMES and the median step over decades of time."""
    t, dt = np.asarray(hist["time"], float), np.asarray(hist["dt"], float)
    at = {f"{T:g}": float(dt[min(np.searchsorted(t, T), len(t) - 1)]) for T in STEP_TIMES
          if T <= t[-1]}
    edges = [t[0]] + [e for e in (2.0, 10.0, 100.0, 1000.0) if t[0] < e < t[-1]] + [t[-1]]
    medians = [dict(t_from=float(a), t_to=float(b),
                    steps=int(np.sum((t > a) & (t <= b))),
                    median_dt=float(np.median(dt[(t > a) & (t <= b)])))
               for a, b in zip(edges[:-1], edges[1:]) if np.any((t > a) & (t <= b))]
    late = t > LATE_FROM
    return dict(at=at, medians=medians, count=int(len(t)),
                late_from=LATE_FROM, late_steps=int(late.sum()),
                late_median_dt=float(np.median(dt[late])) if late.any() else None)


def slowest_mode(spectra, delta, bo):
    """The reference row's slowest eigenvalue of the stability study at (delta, bo)."""
    for case in spectra.get("cases", []):
        if np.isclose(case["delta"], delta) and np.isclose(case["bo"], bo):
            return case["slowest"][0]
    return None


def relative_comoving(run):
    """The run's final co-moving velocity relative to |U|, as its stationarity test
    measures it: a panel run stores max |w| (``comoving``) and the test divides by
    max(|U|, 1); a grid run stores the ratio (``residual``)."""
    if "comoving" in run:
        return float(run["comoving"]) / max(abs(float(run["velocity"])), 1.0)
    return float(run.get("residual", np.nan))


def summary(run_path, steady_path, formation_path=None, spectra=None):
    run, hist = read(run_path)
    steady, _ = read(steady_path)
    lam = slowest_mode(spectra, run["delta"], run["bo"]) if spectra else None
    tau = -1.0 / lam if lam is not None and lam < 0 else None
    out = dict(version=code_version(), delta=float(run["delta"]), bo=float(run["bo"]),
               final_time=float(run["final_time"]), stationary=bool(run["stationary"]),
               complete=bool(run.get("complete", False)), steps=int(run["steps"]),
               rejected_steps=int(run["rejected_steps"]),
               comoving=relative_comoving(run),
               shape_rate=float(run["shape_rate"]),
               area_drift=float(np.max(np.abs(hist["area_rel_error"]))),
               volume_drift=float(np.max(np.abs(hist["volume_rel_error"]))),
               stationarity=json.loads(run["settings"]),
               end_state=end_state(run, steady),
               closing_in=closing_in(hist, float(steady["velocity"]), tau),
               steps_taken=steps(hist))
    out["stationarity"] = {k: out["stationarity"][k] for k in ("stat_tol", "stat_rate",
                                                               "stat_steps", "tol")}
    out["all_met"] = bool(all(r["met"] for r in out["end_state"]))
    if formation_path:
        out["overlap"] = overlap(hist, *read(formation_path))
    return out


def overlap(hist, other, other_hist):
    """The run against another run of the same case (the other discretisation) over their
    common times: U at the other's final time (the history interpolated linearly between
    the steps around it) and the largest difference of U over the common times."""
    t, u = np.asarray(hist["time"], float), np.asarray(hist["velocity"], float)
    to, uo = np.asarray(other_hist["time"], float), np.asarray(other_hist["velocity"], float)
    end = float(other["final_time"])
    common = (to >= max(t[0], to[0])) & (to <= min(t[-1], end))
    diff = np.abs(np.interp(to[common], t, u) / uo[common] - 1.0)
    at_end = float(np.interp(end, t, u))
    return dict(time=end, velocity=at_end, other_velocity=float(other["velocity"]),
                relative_difference=abs(at_end / float(other["velocity"]) - 1.0),
                max_relative_difference=float(np.max(diff)) if diff.size else None,
                other_steps=int(other["steps"]), steps_to_time=int(np.sum(t <= end)),
                other_discretisation=str(other.get("discretisation", "grid")))


NAMES = {"velocity": "U", "tether_radius": "tether radius r",
         "tether_length": "tether length L", "tether_length_model": "model length L_m",
         "daughter_radius": "daughter radius R2", "daughter_radius_pole": "rear-pole R2"}


def markdown(status):
    """The status as a page: where the run ended, its end state against tether steady,
    how it closed in, the overlap with the other discretisation and its steps."""
    st, ci, steps_taken = status["stationarity"], status["closing_in"], status["steps_taken"]
    verdict = ("the stationarity test fired" if status["stationary"] else
               "the stationarity test has not fired")
    lines = [f"Run from the prolate shape at (Delta, Bo) = ({status['delta']:g}, "
             f"{status['bo']:g}): t = {status['final_time']:.6g} after {status['steps']} steps "
             f"({status['rejected_steps']} rejected), {verdict} (co-moving velocity "
             f"{status['comoving']:.2e} abs(U) against {st['stat_tol']:g}, shape-change rate "
             f"{status['shape_rate']:.2e} against {st['stat_rate']:g}; local error tolerance "
             f"{st['tol']:g}).  Area and volume drift at most {status['area_drift']:.1e} and "
             f"{status['volume_drift']:.1e}.", ""]
    lines += markdown_table(
        ["end state", "run", "tether steady", "relative difference", "target", "met"],
        [[NAMES.get(r["quantity"], r["quantity"]), r["run"], r["steady"],
          r["relative_difference"], r["target"], "yes" if r["met"] else "no"]
         for r in status["end_state"]], [None, ".9g", ".9g", ".1e", "g", None])
    efold = ci["velocity_gap_efold"]
    lines += ["", f"Closing in, over t = {ci['fit_from']:.4g} to {ci['fit_to']:.4g}: "
              f"e-folding time of abs(U / U_steady - 1) {efold:.4g}"
              + (f", the slowest mode's -1/lambda {ci['relaxation_time']:.4g} "
                 f"({ci['velocity_gap_efold_vs_tau']:+.1%})" if "relaxation_time" in ci
                 else "") + "."]
    ov = status.get("overlap")
    if ov:
        lines += ["", f"Overlap with the {ov['other_discretisation']} run of the same case: "
                  f"U(t = {ov['time']:g}) = {ov['velocity']:.9g} against "
                  f"{ov['other_velocity']:.9g} (relative difference "
                  f"{ov['relative_difference']:.1e}; at most "
                  f"{ov['max_relative_difference']:.1e} over the common times), "
                  f"{ov['steps_to_time']} steps against {ov['other_steps']}."]
    lines += ["", "Steps: the step size at given times and the median step over intervals "
              f"({steps_taken['count']} levels in all; after t = {steps_taken['late_from']:g}, "
              f"{steps_taken['late_steps']} steps of median {steps_taken['late_median_dt']:.3g})"
              ".", ""]
    lines += markdown_table(["t", *steps_taken["at"]],
                            [["dt", *steps_taken["at"].values()]],
                            [None] + [".3g"] * len(steps_taken["at"]))
    lines += [""] + markdown_table(
        ["t from", "t to", "steps", "median dt"],
        [[m["t_from"], m["t_to"], m["steps"], m["median_dt"]] for m in steps_taken["medians"]],
        [".4g", ".4g", None, ".3g"])
    return "\n".join(lines) + "\n"


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run")
    p.add_argument("steady")
    p.add_argument("out")
    p.add_argument("--markdown", default=None, help="the status as a Markdown page too")
    p.add_argument("--formation", default=None)
    p.add_argument("--spectrum", default=None)
    a = p.parse_args(argv)
    spectra = json.load(open(a.spectrum)) if a.spectrum else None
    res = summary(a.run, a.steady, a.formation, spectra)
    with atomic_output(a.out) as tmp, open(tmp, "w") as f:
        json.dump(res, f, indent=1)
    if a.markdown:
        with atomic_output(a.markdown) as tmp, open(tmp, "w") as f:
            f.write(markdown(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
