# The time-dependent run of Fig. 1 (tether evolve, resumable).


rule evolve_fig1:
    """Time-dependent settling from the prolate spheroid (resumes from its checkpoint)."""
    output:
        f"{OUT}/evolve/fig1.h5",
    params:
        delta=FIG1["delta"],
        bo=FIG1["bo"],
        t_end=f"--t-end {FIG1['t_end']}" if FIG1.get("t_end") is not None else "",
        tol=FIG1.get("tol", 5e-6),
        dt_max=f"--dt-max {FIG1['dt_max']}" if FIG1.get("dt_max") else "",
        filter_order=f"--filter-order {FIG1['filter_order']}" if "filter_order" in FIG1 else "",
        scheme=f"--scheme {FIG1['scheme']}" if "scheme" in FIG1 else "",
        snapshots=",".join(str(t) for t in FIG1.get("snapshots", [])),
    log:
        f"{LOGS}/evolve_fig1.log",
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
        "--tol {params.tol} {params.dt_max} {params.filter_order} {params.scheme} "
        "--snapshots {params.snapshots} --resume "
        "--threads {threads} "
        "--out {output} 2> {log}"


rule evolve_fig1_rest:
    """The Fig. 1 run continued toward rest, across invocations: each one resumes the run
    file and adds up to fig1.rest_wall seconds (100-300 time units remain at t = 1, hours of
    computing; docs/dynamics.md).  The run file is not a rule output, so neither a forced
    rerun nor a failed job deletes it; the output is the status file.  Run it again with
        snakemake --cores 2 --forcerun evolve_fig1_rest evolve_fig1_rest"""
    input:
        evolve=f"{OUT}/evolve/fig1.h5",
        steady=state(FIG1["delta"], FIG1["bo"]),
    output:
        committed(f"{OUT}/evolve/fig1_rest_status.json"),
    params:
        run=f"{OUT}/evolve/fig1_rest.h5",
        delta=FIG1["delta"],
        bo=FIG1["bo"],
        tol=FIG1.get("tol", 5e-6),
        filter_order=f"--filter-order {FIG1['filter_order']}" if "filter_order" in FIG1 else "",
        scheme=f"--scheme {FIG1['scheme']}" if "scheme" in FIG1 else "",
        wall=FIG1.get("rest_wall", 3000),
        max_grid=FIG1.get("rest_max_grid", 2048),
    log:
        f"{LOGS}/evolve_fig1_rest.log",
    threads: 1
    resources:
        runtime=int(FIG1.get("rest_wall", 3000) / 60) + 10,
    conda:
        ENV
    shell:
        # exit 4: the wall budget ended the invocation before rest (the run file is kept)
        "budget=$(python studies/fig1_rest_status.py --budget {params.run} {params.wall}) && "
        "(tether evolve --delta {params.delta} --bo {params.bo} --initial {input.evolve} "
        "--tol {params.tol} {params.filter_order} {params.scheme} "
        "--max-grid {params.max_grid} --max-wall $budget --resume --threads {threads} "
        "--out {params.run} || [ $? -eq 4 ]) 2> {log} && "
        "python studies/fig1_rest_status.py --evolve {params.run} --steady {input.steady} "
        "--out {output} 2>> {log}"
