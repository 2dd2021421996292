# Reproduction workflow for Boedec, Jaeger & Leonetti, PRE 88, 010702(R) (2013).
#
#   snakemake --cores 2                       figures 1-4, the lambda fit, tables (target all)
#   snakemake --cores 2 benchmarks            work-precision studies (not in `all`)
#   snakemake figures/fig4_tension.pdf        one figure from the cached results
#   snakemake --cores 2 --configfile config/ci.yaml      the reduced CI configuration
#
# Stages: simulate (HDF5 under data/states) -> extract (data/tables) -> fit (data/fit)
# -> plot (figures/).  Stationary states are continuation chains: for each excess area
# Delta the listed Bond numbers are solved in increasing order, each job seeded by the
# previous state of its chain, so the DAG follows the branch.  Every heavy rule records
# its cost with `benchmark:` under data/benchmarks/runtime/.

import os

from snakemake.utils import min_version, validate

min_version("9.0")

# Every rule is single-threaded (threads: 1, and two jobs share the two cores): two jobs
# with 2 OpenBLAS threads each made a 1056 x 1056 solve 10x slower (BENCHMARKS.md 4d).
for _blas in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_blas, "1")


configfile: "config/config.yaml"


validate(config, "config/schema.yaml")

# Light post-processing (seconds each): on a cluster, Snakemake runs these itself on the
# submitting node instead of queueing one SLURM job for each.
localrules: stationary_table, runtime_table, fit_lambda, fig1_dynamics, fig2_shapes,
    fig3_profiles, fig4_tension, paper

ENV = "envs/environment.yml"
RUNTIME = "data/benchmarks/runtime"


def fmt(x):
    """Canonical spelling of a parameter in file names (0.93, 304, 1.1)."""
    return f"{float(x):g}"


CHAINS = {fmt(c["delta"]): sorted({fmt(b) for b in c["bo"]}, key=float) for c in config["chains"]}
STATES = [f"data/states/d{d}/bo{b}.h5" for d, bos in CHAINS.items() for b in bos]
FIG2 = [f"data/states/d{fmt(config['fig2']['delta'])}/bo{fmt(b)}.h5" for b in config["fig2"]["bo"]]
FIG3_TOP = f"data/states/d{fmt(config['fig3']['top']['delta'])}/bo{fmt(config['fig3']['top']['bo'])}.h5"
FIG3_BOTTOM = [
    f"data/states/d{fmt(d)}/bo{fmt(config['fig3']['bottom']['bo'])}.h5"
    for d in config["fig3"]["bottom"]["delta"]
]
STEADY = config["steady"]
STEADY_OPTS = (
    f"--order {STEADY['order']} --mesh-tol {STEADY['mesh_tol']} --tol {STEADY['tol']} "
    f"--max-panels {STEADY['max_panels']} --bo-step {STEADY['bo_step']}"
)
FIG1 = config["fig1"]
FIGURES = ["fig2_shapes", "fig3_profiles", "fig4_tension"] + (
    ["fig1_dynamics"] if FIG1["enabled"] else []
)


wildcard_constraints:
    delta=r"[0-9]+(\.[0-9]+)?",
    bo=r"[0-9]+(\.[0-9]+)?",


rule all:
    input:
        expand("figures/{name}.pdf", name=FIGURES),
        "data/fit/lambda.json",
        "data/tables/stationary.csv",
        "data/tables/runtime.csv",
        ["paper/reproduction.md"] if FIG1["enabled"] else [],


REACH = config["benchmarks"].get("reach", {"deltas": [], "bo_max": 1000, "wall_limit": 900})
EVOLVE_HARD = config["benchmarks"].get("evolve_hard", {"cases": []})
EVOLVE_HARD_CASES = {f"d{fmt(c['delta'])}_bo{fmt(c['bo'])}": c for c in EVOLVE_HARD["cases"]}
LONG_TIME = config["benchmarks"].get("long_time")
LONG_TIME_CASE = f"d{fmt(LONG_TIME['delta'])}_bo{fmt(LONG_TIME['bo'])}" if LONG_TIME else None
LONG_TIME_STEADY = (f"data/states/d{fmt(LONG_TIME['delta'])}/bo{fmt(LONG_TIME['bo'])}.h5"
                    if LONG_TIME else [])


rule benchmarks:
    input:
        "figures/bie_work_precision.pdf",
        "figures/steady_work_precision.pdf",
        "figures/evolve_work_precision.pdf",
        "data/benchmarks/fig1_diagnosis.json",
        "data/benchmarks/slow_manifold_step.json",
        "data/benchmarks/exact_jacobian_probe.json",
        ["data/benchmarks/long_time_comparison.json", "figures/long_time.pdf"]
        if LONG_TIME else [],
        "data/benchmarks/blas_threads.csv",
        "paper/benchmarks.md",
        "figures/continuation_reach.pdf",
        "data/tables/hard_cases.md",


rule hard_cases:
    """One table of the hard cases of both solvers, failures included."""
    input:
        table="data/tables/stationary.csv",
        evolve="data/evolve/fig1.h5",
        reach=[f"data/reach/d{fmt(d)}.csv" for d in REACH["deltas"]],
        evolve_hard=expand("data/evolve/hard/{case}.json", case=EVOLVE_HARD_CASES),
    output:
        csv="data/tables/hard_cases.csv",
        md="data/tables/hard_cases.md",
    log:
        "logs/hard_cases.log",
    conda:
        ENV
    shell:
        "python benchmarks/hard_cases.py {output.csv} {output.md} {input.table} "
        "{input.evolve} {input.reach} {input.evolve_hard} 2> {log}"


rule evolve_hard:
    """A time-dependent hard case from the prolate spheroid; its outcome (complete, capped
    by the wall-time limit, or failed with the solver's diagnosis) goes to the JSON.  The
    run file (params.run) is not a declared output: a failed run leaves none."""
    output:
        "data/evolve/hard/{case}.json",
    params:
        case=lambda wc: EVOLVE_HARD_CASES[wc.case],
        run="data/evolve/hard/{case}.h5",
        max_wall=EVOLVE_HARD.get("max_wall"),
        tol=EVOLVE_HARD.get("tol"),
        filter_order=EVOLVE_HARD.get("filter_order"),
        max_grid=EVOLVE_HARD.get("max_grid"),
    log:
        "logs/evolve_hard/{case}.log",
    benchmark:
        f"{RUNTIME}/evolve_hard/{{case}}.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "python benchmarks/evolve_hard.py --delta {params.case[delta]} --bo {params.case[bo]} "
        "--t-end {params.case[t_end]} --max-wall {params.max_wall} --tol {params.tol} "
        "--filter-order {params.filter_order} --max-grid {params.max_grid} "
        "--out {params.run} --status {output} 2> {log}"


rule steady_work_precision:
    """Accuracy against time of the stationary solver, from a neighbouring state."""
    output:
        "data/benchmarks/steady_work_precision.csv",
    log:
        "logs/steady_work_precision.log",
    benchmark:
        f"{RUNTIME}/steady_work_precision.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "python benchmarks/steady_work_precision.py --out {output} > {log} 2>&1"


rule fig_steady_work_precision:
    input:
        "data/benchmarks/steady_work_precision.csv",
    output:
        pdf="figures/steady_work_precision.pdf",
        png="figures/steady_work_precision.png",
        md="data/benchmarks/steady_summary.md",
    log:
        "logs/fig_steady_work_precision.log",
    conda:
        ENV
    shell:
        "(python figures/steady_work_precision.py {input} {output.pdf} {output.png} && "
        "python benchmarks/summarize_steady.py {input} {output.md}) > {log} 2>&1"


rule evolve_work_precision:
    """Error at a fixed time against cost of the time stepper, tolerance and grid sweeps."""
    output:
        "data/benchmarks/evolve_work_precision.csv",
    log:
        "logs/evolve_work_precision.log",
    benchmark:
        f"{RUNTIME}/evolve_work_precision.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "python benchmarks/evolve_work_precision.py --out {output} > {log} 2>&1"


rule fig_evolve_work_precision:
    input:
        "data/benchmarks/evolve_work_precision.csv",
    output:
        pdf="figures/evolve_work_precision.pdf",
        png="figures/evolve_work_precision.png",
        md="data/benchmarks/evolve_summary.md",
    log:
        "logs/fig_evolve_work_precision.log",
    conda:
        ENV
    shell:
        "(python figures/evolve_work_precision.py {input} {output.pdf} {output.png} && "
        "python benchmarks/summarize_evolve.py {input} {output.md}) > {log} 2>&1"


rule paper_benchmarks:
    """The write-up's benchmark part: work-precision and hard cases, from generated files."""
    input:
        bie="data/benchmarks/bie_work_precision.csv",
        steady_wp="data/benchmarks/steady_work_precision.csv",
        evolve_wp="data/benchmarks/evolve_work_precision.csv",
        hard="data/tables/hard_cases.md",
        diagnosis="data/benchmarks/fig1_diagnosis.json",
        long_time=["data/benchmarks/long_time_comparison.md"] if LONG_TIME else [],
    output:
        "paper/benchmarks.md",
    log:
        "logs/paper_benchmarks.log",
    conda:
        ENV
    shell:
        "python paper/build_benchmarks.py {output} {input.bie} {input.steady_wp} "
        "{input.evolve_wp} {input.hard} {input.diagnosis} {input.long_time} 2> {log}"


rule blas_threads:
    """Dense solves with 1 or 2 BLAS threads beside a busy process (why every job uses 1).
    It takes both cores of a 2-core run (threads are capped by --cores), so that no other
    job of the DAG runs beside its timings."""
    output:
        "data/benchmarks/blas_threads.csv",
    log:
        "logs/blas_threads.log",
    threads: 2
    conda:
        ENV
    shell:
        "python benchmarks/blas_threads.py --out {output} 2> {log}"


rule reach:
    """Continuation in Bo at fixed Delta until Bo_max, a stall or the wall-time limit."""
    output:
        "data/reach/d{delta}.csv",
    params:
        bo_max=REACH["bo_max"],
        wall=REACH["wall_limit"],
    log:
        "logs/reach/d{delta}.log",
    benchmark:
        f"{RUNTIME}/reach/d{{delta}}.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "python benchmarks/reach.py --delta {wildcards.delta} --bo-max {params.bo_max} "
        "--wall-limit {params.wall} --out {output} 2> {log}"


rule fig_continuation_reach:
    """r, L and U against Bo along each continuation of the reach study."""
    input:
        [f"data/reach/d{fmt(d)}.csv" for d in REACH["deltas"]],
    output:
        pdf="figures/continuation_reach.pdf",
        png="figures/continuation_reach.png",
    log:
        "logs/fig_continuation_reach.log",
    conda:
        ENV
    shell:
        "python figures/continuation_reach.py {output.pdf} {output.png} {input} 2> {log}"


def seed_of(wildcards):
    bos = CHAINS[wildcards.delta]
    i = bos.index(wildcards.bo)
    return [] if i == 0 else [f"data/states/d{wildcards.delta}/bo{bos[i - 1]}.h5"]


rule steady_state:
    """One stationary state, continued from the previous state of its chain."""
    input:
        seed=seed_of,
    output:
        "data/states/d{delta}/bo{bo}.h5",
    params:
        seed=lambda wildcards, input: f"--seed {input.seed}" if input.seed else "",
        opts=STEADY_OPTS,
    log:
        "logs/steady/d{delta}_bo{bo}.log",
    benchmark:
        f"{RUNTIME}/steady/d{{delta}}_bo{{bo}}.tsv"
    # on a cluster, --group-components steady=N packs N whole chains into one job
    # (profiles/slurm); local runs ignore groups
    group: "steady"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    conda:
        ENV
    shell:
        "tether steady --delta {wildcards.delta} --bo {wildcards.bo} --out {output} "
        "{params.seed} {params.opts} --threads {threads} 2> {log}"


rule stationary_table:
    """All measurements of all stationary states, one row per state."""
    input:
        STATES,
    output:
        "data/tables/stationary.csv",
    log:
        "logs/stationary_table.log",
    conda:
        ENV
    shell:
        "python -m tether.tables {output} {input} 2> {log}"


rule runtime_table:
    """Cost of every stationary job (Snakemake benchmark records), one row per state."""
    input:
        STATES,
    output:
        "data/tables/runtime.csv",
    params:
        runtime=RUNTIME,
    log:
        "logs/runtime_table.log",
    conda:
        ENV
    shell:
        "python -m tether.runtime {output} {params.runtime}/steady {input} 2> {log}"


rule fit_lambda:
    """Friction prefactor lambda through the origin, bootstrap interval, sensitivity."""
    input:
        "data/tables/stationary.csv",
    output:
        json="data/fit/lambda.json",
        tex="paper/lambda.tex",
    params:
        min_aspect=config["fit"]["min_aspect_ratio"],
        boot=config["fit"]["bootstrap"],
    log:
        "logs/fit_lambda.log",
    conda:
        ENV
    shell:
        "python -m tether.fit {input} {output.json} {output.tex} --min-aspect "
        "{params.min_aspect} --boot {params.boot} > {log} 2>&1"


rule fig2_shapes:
    input:
        FIG2,
    output:
        pdf="figures/fig2_shapes.pdf",
        png="figures/fig2_shapes.png",
    log:
        "logs/fig2_shapes.log",
    conda:
        ENV
    shell:
        "python figures/fig2_shapes.py {output.pdf} {output.png} {input} 2> {log}"


rule fig3_profiles:
    input:
        top=FIG3_TOP,
        bottom=FIG3_BOTTOM,
    output:
        pdf="figures/fig3_profiles.pdf",
        png="figures/fig3_profiles.png",
    log:
        "logs/fig3_profiles.log",
    conda:
        ENV
    shell:
        "python figures/fig3_profiles.py {output.pdf} {output.png} {input.top} "
        "{input.bottom} 2> {log}"


rule fig4_tension:
    input:
        table="data/tables/stationary.csv",
        fit="data/fit/lambda.json",
    output:
        pdf="figures/fig4_tension.pdf",
        png="figures/fig4_tension.png",
    log:
        "logs/fig4_tension.log",
    conda:
        ENV
    shell:
        "python figures/fig4_tension.py {output.pdf} {output.png} {input.table} "
        "{input.fit} 2> {log}"


rule evolve_fig1:
    """Time-dependent settling from the prolate spheroid (resumes from its checkpoint)."""
    output:
        "data/evolve/fig1.h5",
    params:
        delta=FIG1["delta"],
        bo=FIG1["bo"],
        t_end=f"--t-end {FIG1['t_end']}" if FIG1.get("t_end") is not None else "",
        tol=FIG1.get("tol", 5e-6),
        dt_max=f"--dt-max {FIG1['dt_max']}" if FIG1.get("dt_max") else "",
        filter_order=f"--filter-order {FIG1['filter_order']}" if "filter_order" in FIG1 else "",
        snapshots=",".join(str(t) for t in FIG1.get("snapshots", [])),
    log:
        "logs/evolve_fig1.log",
    benchmark:
        f"{RUNTIME}/evolve_fig1.tsv"
    threads: 1
    priority: 10
    resources:
        mem_mb=4000,
        runtime=60,
    conda:
        ENV
    shell:
        "tether evolve --delta {params.delta} --bo {params.bo} --initial prolate {params.t_end} "
        "--tol {params.tol} {params.dt_max} {params.filter_order} "
        "--snapshots {params.snapshots} --resume "
        "--threads {threads} "
        "--out {output} 2> {log}"


rule evolve_fig1_continued:
    """The Fig. 1 run continued from its final state (benchmarks: the slow drift)."""
    input:
        "data/evolve/fig1.h5",
    output:
        "data/evolve/fig1_continued.h5",
    params:
        delta=FIG1["delta"],
        bo=FIG1["bo"],
        t_end=FIG1.get("continued_t_end", 1.0),
        tol=FIG1.get("tol", 5e-6),
        dt_max=f"--dt-max {FIG1['dt_max']}" if FIG1.get("dt_max") else "",
        filter_order=f"--filter-order {FIG1['filter_order']}" if "filter_order" in FIG1 else "",
    log:
        "logs/evolve_fig1_continued.log",
    benchmark:
        f"{RUNTIME}/evolve_fig1_continued.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "tether evolve --delta {params.delta} --bo {params.bo} --initial {input} "
        "--t-end {params.t_end} --tol {params.tol} {params.dt_max} {params.filter_order} --resume "
        "--threads {threads} --out {output} 2> {log}"


rule fig1_diagnosis:
    """Why the Fig. 1 run is not yet stationary: resolution, the stationary state on the
    time stepper's grid, an exact transfer to the stationary solver, the drift."""
    input:
        evolve="data/evolve/fig1.h5",
        steady=f"data/states/d{fmt(FIG1['delta'])}/bo{fmt(FIG1['bo'])}.h5",
        continued="data/evolve/fig1_continued.h5",
    output:
        "data/benchmarks/fig1_diagnosis.json",
    log:
        "logs/fig1_diagnosis.log",
    benchmark:
        f"{RUNTIME}/fig1_diagnosis.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "python benchmarks/fig1_diagnosis.py --evolve {input.evolve} --steady {input.steady} "
        "--continued {input.continued} --out {output} 2> {log}"


rule slow_manifold_step:
    """What sets the time step on the slow drift of the Fig. 1 run: the error estimate
    against h, the true local error, a loosened tolerance, the kernel derivative in W."""
    input:
        "data/evolve/fig1_continued.h5",
    output:
        "data/benchmarks/slow_manifold_step.json",
    log:
        "logs/slow_manifold_step.log",
    benchmark:
        f"{RUNTIME}/slow_manifold_step.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "python benchmarks/slow_manifold_step.py --evolve {input} --kernel-derivative "
        "--out {output} 2> {log}"


rule exact_jacobian_probe:
    """Would the exact Jacobian allow long steps on the slow drift?  Translation defect and
    leading eigenvalues of the frozen-kernel, difference, exact and banded Jacobians, ROS2
    trial steps with them, backward Euler by Newton-Krylov."""
    input:
        "data/evolve/fig1_continued.h5",
    output:
        "data/benchmarks/exact_jacobian_probe.json",
    log:
        "logs/exact_jacobian_probe.log",
    benchmark:
        f"{RUNTIME}/exact_jacobian_probe.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "python benchmarks/exact_jacobian_probe.py --evolve {input} --out {output} 2> {log}"


rule evolve_long_time:
    """From the prolate spheroid until stationary (no --t-end), for the comparison with the
    stationary solver.  Exit code 4 (the wall-time cap) still leaves a resumable file with
    complete = False, which the comparison reports as not stationary."""
    output:
        f"data/evolve/long_time/{LONG_TIME_CASE}.h5",
    params:
        case=LONG_TIME,
    log:
        f"logs/evolve_long_time/{LONG_TIME_CASE}.log",
    benchmark:
        f"{RUNTIME}/evolve_long_time/{LONG_TIME_CASE}.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "tether evolve --delta {params.case[delta]} --bo {params.case[bo]} --initial prolate "
        "--tol {params.case[tol]} --filter-order {params.case[filter_order]} "
        "--max-grid {params.case[max_grid]} --max-wall {params.case[max_wall]} "
        "--checkpoint-seconds 300 --resume --threads {threads} --out {output} 2> {log} "
        "|| test $? -eq 4"


rule long_time_comparison:
    """The long-time limit against `tether steady` at the same (Delta, Bo): U, r, L, R2."""
    input:
        evolve=f"data/evolve/long_time/{LONG_TIME_CASE}.h5",
        steady=LONG_TIME_STEADY,
    output:
        json="data/benchmarks/long_time_comparison.json",
        md="data/benchmarks/long_time_comparison.md",
    log:
        "logs/long_time_comparison.log",
    conda:
        ENV
    shell:
        "python benchmarks/long_time_comparison.py --evolve {input.evolve} "
        "--steady {input.steady} --out {output.json} --md {output.md} 2> {log}"


rule fig_long_time:
    """The run of `evolve_long_time`: shapes, |U / U_steady - 1|, tether radius, shape rate."""
    input:
        evolve=f"data/evolve/long_time/{LONG_TIME_CASE}.h5",
        steady=LONG_TIME_STEADY,
    output:
        pdf="figures/long_time.pdf",
        png="figures/long_time.png",
    log:
        "logs/fig_long_time.log",
    conda:
        ENV
    shell:
        "python figures/fig1_dynamics.py {output.pdf} {output.png} {input.evolve} "
        "{input.steady} --times 0,0.032,0.128,0.512,2.048,8.192,32.768 --relative-velocity "
        "2> {log}"


rule fig1_dynamics:
    input:
        evolve="data/evolve/fig1.h5",
        steady=f"data/states/d{fmt(FIG1['delta'])}/bo{fmt(FIG1['bo'])}.h5",
    output:
        pdf="figures/fig1_dynamics.pdf",
        png="figures/fig1_dynamics.png",
    log:
        "logs/fig1_dynamics.log",
    conda:
        ENV
    shell:
        "python figures/fig1_dynamics.py {output.pdf} {output.png} {input.evolve} "
        "{input.steady} 2> {log}"


rule paper:
    """The write-up: our results beside the paper's claims, from generated files only."""
    input:
        fit="data/fit/lambda.json",
        table="data/tables/stationary.csv",
        runtime="data/tables/runtime.csv",
        bie="data/benchmarks/bie_work_precision.csv",
        steady_wp="data/benchmarks/steady_work_precision.csv",
        evolve="data/evolve/fig1.h5",
        evolve_wp="data/benchmarks/evolve_work_precision.csv",
    output:
        "paper/reproduction.md",
    log:
        "logs/paper.log",
    conda:
        ENV
    shell:
        "python paper/build.py {output} {input.fit} {input.table} {input.runtime} "
        "{input.bie} {input.steady_wp} {input.evolve} {input.evolve_wp} 2> {log}"


rule bie_work_precision:
    """Drag error against wall time for rigid spheroids of aspect ratio 1-200."""
    output:
        "data/benchmarks/bie_work_precision.csv",
    params:
        repeats=config["benchmarks"]["bie"]["repeats"],
        quick="--quick" if config["benchmarks"]["bie"]["quick"] else "",
    log:
        "logs/bie_work_precision.log",
    benchmark:
        f"{RUNTIME}/bie_work_precision.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "python benchmarks/bie_work_precision.py --out {output} --repeats {params.repeats} "
        "{params.quick} > {log} 2>&1"


rule fig_bie_work_precision:
    input:
        "data/benchmarks/bie_work_precision.csv",
    output:
        pdf="figures/bie_work_precision.pdf",
        png="figures/bie_work_precision.png",
        md="data/benchmarks/bie_summary.md",
    log:
        "logs/fig_bie_work_precision.log",
    conda:
        ENV
    shell:
        "(python figures/bie_work_precision.py {input} {output.pdf} {output.png} && "
        "python benchmarks/summarize_bie.py {input} {output.md}) > {log} 2>&1"
