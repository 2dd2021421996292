"""Markdown tables of the benchmark and study results that are written as JSON or CSV only
(BENCHMARKS.md quotes them verbatim in include blocks, tether.analysis.markdown).

Each renderer takes the parsed file(s) and returns the lines of a page: what the file
holds, as tables, every number read from it.  ``python -m tether.analysis.benchmark_tables
NAME OUT.md INPUT...`` renders one (NAME one of RENDERERS) and writes OUT.md atomically.
"""
import argparse
import json
import math
import sys
from pathlib import Path

import pandas as pd

from ..atomic import write_text
from .markdown import finite, markdown_table

__all__ = ["RENDERERS", "blas_threads", "exact_jacobian_probe", "fig1_diagnosis",
           "fig1_targets", "reach",
           "render", "slow_manifold_step", "step_profile", "stepper_variants"]

E1 = finite(".1e")
E2 = finite(".2e")


def _source(paths):
    return "Source: " + ", ".join(f"`{p}`" for p in paths) + "."


def blas_threads(df):
    """Median seconds of a dense solve (``blas_threads.csv``: n, blas_threads,
    competitor_threads, median_seconds) for each size, thread count and competitor."""
    lines = ["Median of the dense solves of size n, with 1 or 2 BLAS threads, beside a busy "
             "process that uses 0 (alone), 1 or 2 BLAS threads [ms].", ""]
    competitors = sorted(df.competitor_threads.unique())
    threads = sorted(df.blas_threads.unique())
    def who(c):
        return "alone" if c == 0 else f"beside {c}"
    header = ["n"] + [f"{who(c)}, {t} thread{'s' if t > 1 else ''}"
                      for c in competitors for t in threads]
    rows = []
    for n, g in df.groupby("n", sort=True):
        cell = {(r.competitor_threads, r.blas_threads): r.median_seconds * 1e3
                for r in g.itertuples()}
        rows.append([n] + [cell.get((c, t), math.nan) for c in competitors for t in threads])
    return lines + markdown_table(header, rows,
                                  formats=[None] + [finite(".3g")] * (len(header) - 1))


#: the pieces of step_profile.json, with their titles and how many of each a step of each
#: scheme takes (None: the step counts below the table)
STEP_PIECES = (
    ("frame", "a frame: assembly, projection, tension operators and solve"),
    ("single_layer_assembly", "of which the single-layer assembly"),
    ("grid_projection", "of which its projection on the grid"),
    ("jacobian", "W-method Jacobian"),
    ("stage_factorisation", "stage factorisation (3N x 3N)"),
    ("stage_solve", "one stage solve"),
    ("remesh", "remeshing"),
    ("positive_modes", "W's positive modes (dense eigendecomposition)"),
    ("mode_correction", "exact Jacobian along them"),
)


def step_profile(d):
    """The cost of the pieces of one time step (``step_profile.json``) and of whole steps."""
    lines = [f"The t = {d['time']:g} shape of `{d['source']}`, N = {d['N']}, one core, median "
             f"of {d['repeats']} (tether {d['version']}).", ""]
    pieces = d["pieces_seconds"]
    lines += markdown_table(["piece", "ms"],
                            [(title, pieces[k] * 1e3) for k, title in STEP_PIECES if k in pieces],
                            formats=[None, ".1f"])
    lines += ["", "W's positive modes at this shape: "
              + ", ".join(f"{m:.4g}" for m in d["modes"]) + ".", ""]
    lines += markdown_table(
        ["scheme", "frames per step", "whole step, median [ms]", "mean [ms]"],
        [(name, s["frames_per_step"], s["median_seconds_per_step"] * 1e3,
          s["mean_seconds_per_step"] * 1e3) for name, s in d["steps"].items()],
        formats=[None, None, ".0f", ".0f"])
    return lines


def stepper_variants(d):
    """The treatments of W's positive modes over windows of the Fig. 1 run
    (``stepper_variants.json``)."""
    lines = [f"Windows of `{d['source']}` (tether {d['version']}); U is compared with the run's "
             "at the window's end.", ""]
    rows = []
    for r in d["runs"]:
        reached = f"{r['t_reached']:.4g}" + (f" (stopped: {r['error']})" if r["error"] else "")
        rows.append((f"{r['t0']:g}-{r['t1']:g}", r["variant"], reached,
                     f"{r['steps']} ({r['rejected']})", r["trend_caps"], r["max_n_grid"],
                     r["velocity_difference"], r["area_drift"],
                     f"{r['velocity_jitter']:.1e} / {r['shape_rate_jitter']:.1e}",
                     r["wall_seconds"]))
    return lines + markdown_table(
        ["window", "W's positive modes", "t reached", "steps (rejected)", "slow-growth caps",
         "N (max)", "U against the run", "area drift", "jitter of U / of the shape rate",
         "seconds"], rows,
        formats=[None, None, None, None, None, None, E1, E1, None, ".0f"])


#: the reach study's targets: Bo up to ``bo``, tethers down to radius ``tether_radius`` and
#: up to the aspect ratio L/(2r) ``aspect_ratio``
REACH_TARGETS = {"bo": 1000.0, "tether_radius": 0.01, "aspect_ratio": 200.0}


def reach(tables):
    """One row per continuation of the reach study, and the targets REACH_TARGETS met by
    each: ``tables`` is [(status, DataFrame)], the CSV's header line (``# status: ...``)
    and its rows."""
    rows, met = [], []
    for status, df in tables:
        ok = df[df.converged.astype(bool)]
        tethered = ok[ok.has_tether.astype(bool)]
        last = ok.sort_values("bo").iloc[-1]
        first = f"{tethered.bo.min():.4g}" if len(tethered) else "none"
        rows.append((df.delta.iloc[0], first, last.bo, tethered.tether_radius.min(),
                     tethered.aspect_ratio.max(), last.velocity / last.bo,
                     int((~df.converged.astype(bool)).sum()), df.seconds.sum(), status))
        t = REACH_TARGETS

        def verdict(ok):
            return "- (no tether)" if not len(tethered) else ("yes" if ok else "no")
        met.append((df.delta.iloc[0], "yes" if last.bo >= t["bo"] else "no",
                    verdict(tethered.tether_radius.min() <= t["tether_radius"]),
                    verdict(tethered.aspect_ratio.max() >= t["aspect_ratio"])))
    return markdown_table(
        ["Delta", "first Bo with a tether", "highest Bo reached", "thinnest r",
         "largest L/(2r)", "U/Bo there", "rejected steps", "solver time [s]", "how it ended"],
        rows, formats=["g", None, ".4g", finite(".2g"), finite(".0f"), ".4f", None, ".0f", None]
    ) + ["", "The targets:", ""] + markdown_table(
        ["Delta", f"Bo {REACH_TARGETS['bo']:g} reached",
         f"r down to {REACH_TARGETS['tether_radius']:g}",
         f"L/(2r) up to {REACH_TARGETS['aspect_ratio']:g}"], met, formats=["g"] + [None] * 3)


#: the Fig. 1 run's targets at t = 1 (fig1_schemes.json): (title, the run's key, bound)
FIG1_TARGETS = (("area drift", "area_drift", 1e-6), ("volume drift", "volume_drift", 1e-6),
                ("max div_s u at the grid nodes", "max_divergence", 1e-8))
#: ROS34PW2's U(1) within this (relative) of ROS2's, and to t = 1 in this many wall seconds
FIG1_VELOCITY_AGREEMENT = 1e-5
FIG1_WALL_SECONDS = 180.0


def fig1_targets(d):
    """The Fig. 1 run's targets against both schemes' runs to t = 1 (``fig1_schemes.json``)."""
    runs = {r["scheme"]: r for r in d["runs"]}
    names = list(runs)

    def yes(ok):
        return "yes" if ok else "**no**"
    rows = [(title, f"<= {bound:.0e}", *(f"{runs[n][key]:.1e}: {yes(runs[n][key] <= bound)}"
                                          for n in names)) for title, key, bound in FIG1_TARGETS]
    if {"ros2", "ros34pw2"} <= set(runs):
        dv = d["summary"]["velocity_relative_difference"]
        rows.append(("U(1) against ROS2's", f"within {FIG1_VELOCITY_AGREEMENT:.0e}",
                     *("-" if n == "ros2" else f"{dv:.1e}: {yes(dv <= FIG1_VELOCITY_AGREEMENT)}"
                       for n in names)))
        wall = runs["ros34pw2"]["wall_seconds"]
        rows.append(("wall time to t = 1, one core, the other busy",
                     f"<= {FIG1_WALL_SECONDS:g} s (ROS34PW2)",
                     *(f"{runs[n]['wall_seconds']:.0f} s" if n == "ros2" else
                       f"{wall:.0f} s: {yes(wall <= FIG1_WALL_SECONDS)}" for n in names)))
    return markdown_table(["figure of merit", "target", *(f"{n} at t = 1" for n in names)],
                          rows)


def fig1_diagnosis(d):
    """The Fig. 1 run at t = 1 against the stationary state (``fig1_diagnosis.json``)."""
    dyn, st = d["dynamic_state"], d["steady_attrs"]
    lines = [f"The Fig. 1 run at t = {dyn['time']:g} against the stationary solver's state "
             f"(Delta = {d['delta']:g}, Bo = {d['bo']:g}; tether {d['code_version']}).", ""]
    quantities = ("velocity", "tether_radius", "tether_length", "daughter_radius")
    lines += markdown_table(["state", *quantities],
                            [("run, t = 1", *(dyn[q] for q in quantities)),
                             ("continued run, its end",
                              *(d["continued"]["end"][q] for q in quantities)),
                             ("rate over t = 1 -> 2 [per unit time]",
                              *(d["continued"]["rates"][q] for q in quantities)),
                             ("stationary solver", *(st[q] for q in quantities))],
                            formats=[None] + [".7g"] * 4)
    grid = ["N", "U", "co-moving velocity / abs(U)", "shape-change rate",
            "max div_s u, nodes", "max div_s u, Gauss-Legendre points", "spectral tail"]

    def grid_rows(states):
        return [(s["N"], s["velocity"], s["comoving"], s["shape_rate"], s["divergence"],
                 s["divergence_gl"], s["tail"]) for s in states]
    fmt = [None, ".9g", E2, ".3g", E1, E1, E1]
    lines += ["", "The t = 1 state resampled on N grid nodes:", ""]
    lines += markdown_table(grid, grid_rows(d["dynamic_resampled"]), formats=fmt)
    lines += ["", "The stationary solver's state on the time stepper's grid, with its own "
              "tension solve:", ""]
    lines += markdown_table(grid, grid_rows(d["steady_on_evolve_grid"]), formats=fmt)
    t = d["transfer"]
    lines += ["", f"The t = 1 state on a collocation mesh of {t['panels']} panels: co-moving "
              f"velocity {t['comoving_on_collocation_mesh']:.2e} abs(U); tangential traction "
              f"off the stationary form by up to {t['max_tangential_traction_defect']:.3g} "
              f"(of {t['max_tangential_traction']:.3g}); `tether steady` from it: "
              f"{t['steady_from_transfer']} ({t['steady_seconds']:.0f} s).  Collocation "
              "defects of the stationary equations:", ""]
    lines += markdown_table(["equation", "max defect", "max right-hand side"],
                            [(k, v["max_defect"], v["max_rhs"]) for k, v in t["defects"].items()],
                            formats=[None, ".2e", ".4g"])
    return lines


def slow_manifold_step(d):
    """The step-size limit on the slow manifold (``slow_manifold_step.json``)."""
    lines = [f"From the continued Fig. 1 run at its time {d['time']:g} (N = {d['N']}, step "
             f"in the run {d['step_in_run']:.2e} at tol {d['tol_in_run']:g}; tether "
             f"{d['version']}).", "",
             "Error estimate of one trial step of size h, with the frozen-kernel W and with "
             "the kernel's geometric derivative K added (`errors` of `kernel_derivative`):", ""]
    with_k = {e["h"]: e for e in d["kernel_derivative"]["errors"]}
    lines += markdown_table(
        ["h", "error estimate, W", "at node (r, z)", "with K", "at node (r, z)"],
        [(e["h"], e["max_normal_error"], f"{e['node']} ({e['r']:.3f}, {e['z']:.3f})",
          with_k[e["h"]]["max_normal_error"] if e["h"] in with_k else math.nan,
          (f"{with_k[e['h']]['node']} ({with_k[e['h']]['r']:.3f}, {with_k[e['h']]['z']:.3f})"
           if e["h"] in with_k else "-")) for e in d["error_estimate"]],
        formats=["g", E1, None, E1, None])
    lines += ["", f"True local error, one step of h in 1, 2 or 4 substeps against 8 "
              f"(observed order {d['local_error_order']:.2f}):", ""]
    lines += markdown_table(["h", "substeps", "max normal difference"],
                            [(e["h"], e["substeps"], e["max_normal_difference"])
                             for e in d["local_error"]], formats=["g", None, E1])
    loose = d["loose_tolerance"]
    lines += ["", f"Tolerance {loose['tol']:g}: {len(loose['steps'])} steps, "
              f"{loose['guard_rejections']} guard rejections; stopped: {loose['stopped']}.", ""]
    lines += markdown_table(["h", "shape-change rate", "N", "U"],
                            [(s["h"], s["shape_rate"], s["N"], s["velocity"])
                             for s in loose["steps"]], formats=[".2e", ".3g", None, ".8g"])
    k = d["kernel_derivative"]
    worst = max(c["relative_difference"] for c in k["difference_check"])
    five = k["five_steps"]
    lines += ["", f"K: {k['seconds']:.0f} s; its columns agree with central differences to "
              f"{worst:.1e} (worst of {len(k['difference_check'])}); 2-norm of K "
              f"{k['norm2_K']:.2g}, of the frozen part {k['norm2_frozen']:.2g}; five steps "
              f"with K: h from {min(five['h']):.2e} to {max(five['h']):.2e}, "
              f"{five['rejected']} rejected."]
    return lines


#: the entry of ``seconds`` that is the cost of each Jacobian beyond W
JACOBIAN_SECONDS = {"J_fd": "J_fd", "J_ex": "K", "J_band5": "K_band5", "J_band20": "K_band20"}


def exact_jacobian_probe(d):
    """The Jacobians of the time stepper compared at one state (``exact_jacobian_probe.json``)."""
    lines = [f"From the continued Fig. 1 run at its time {d['time']:g} (N = {d['N']}; tether "
             f"{d['version']}).  W: the frozen-kernel Jacobian; J_ex = W + P K; J_fd: one-sided "
             "differences; J_band5, J_band20: K banded to 5 or 20 nodes.", ""]
    sec = d["seconds"]
    names = list(d["translation_defect"])

    def eig(e):
        return f"{e['re']:.3g}" + (f"{e['im']:+.2g}i" if e["im"] else "")
    lines += markdown_table(
        ["Jacobian", "translation defect max abs(M e_z)", "2-norm", "leading eigenvalues",
         "seconds (beyond W)"],
        [(n, d["translation_defect"][n], d["norm2"][n],
          ", ".join(eig(e) for e in d["leading_eigenvalues"].get(n, [])[:3]),
          sec.get(JACOBIAN_SECONDS.get(n), math.nan))
         for n in names],
        formats=[None, ".2g", ".4g", None, finite(".1f")])
    lines += ["", "ROS2 error estimate of one step of h, and the difference of two half steps "
              "from it:", ""]
    ros2 = d["ros2"]
    hs = [e["h"] for e in next(iter(ros2.values()))]
    lines += markdown_table(
        ["h", *(f"{n}: estimate / two half steps" for n in ros2)],
        [(h, *(f"{ros2[n][k]['estimate']:.1e} / {ros2[n][k]['two_half_steps']:.1e}"
               for n in ros2)) for k, h in enumerate(hs)],
        formats=["g"] + [None] * len(ros2))
    lines += ["", "Backward Euler by Newton-Krylov (W-preconditioned GMRES):", ""]
    rows = []
    for b in d["backward_euler"]:
        for k, it in enumerate(b["newton"]):
            rows.append((b["h"], k, it["normal_residual"], it["evaluations"],
                         it.get("gmres_iterations", "-"),
                         {True: "yes", False: "no"}.get(it.get("gmres_converged"), "-"),
                         b["seconds"] if k == len(b["newton"]) - 1 else math.nan))
    lines += markdown_table(["h", "Newton step", "normal residual", "velocity solves",
                             "GMRES iterations", "GMRES converged", "seconds"], rows,
                            formats=["g", None, ".2g", None, None, None, finite(".1f", "")])
    return lines


def _json(paths):
    return json.loads(Path(paths[0]).read_text())


def _reach_tables(paths):
    out = []
    for p in paths:
        with open(p) as f:
            status = f.readline().removeprefix("# status:").strip()
        out.append((status, pd.read_csv(p, comment="#")))
    return sorted(out, key=lambda t: t[1].delta.iloc[0])


#: NAME: (renderer, reader of its input paths, number of inputs: None for one or more)
RENDERERS = {
    "blas_threads": (blas_threads, lambda p: pd.read_csv(p[0]), 1),
    "step_profile": (step_profile, _json, 1),
    "stepper_variants": (stepper_variants, _json, 1),
    "fig1_diagnosis": (fig1_diagnosis, _json, 1),
    "slow_manifold_step": (slow_manifold_step, _json, 1),
    "exact_jacobian_probe": (exact_jacobian_probe, _json, 1),
    "fig1_targets": (fig1_targets, _json, 1),
    "reach": (reach, _reach_tables, None),
}


def render(name, paths):
    """The text of the page ``name`` of RENDERERS from the files ``paths``."""
    fun, read, _ = RENDERERS[name]
    return "\n".join([_source(paths), ""] + fun(read(paths))) + "\n"


def main(argv=None):
    p = argparse.ArgumentParser(description="Render a benchmark result file as a Markdown page.")
    p.add_argument("name", choices=sorted(RENDERERS))
    p.add_argument("out")
    p.add_argument("inputs", nargs="+")
    a = p.parse_args(argv)
    count = RENDERERS[a.name][2]
    if count is not None and len(a.inputs) != count:
        p.error(f"inputs: {a.name} reads {count} file(s), got {len(a.inputs)}")
    missing = [i for i in a.inputs if not Path(i).is_file()]
    if missing:
        p.error(f"inputs: no such file: {', '.join(missing)}")
    write_text(a.out, render(a.name, a.inputs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
