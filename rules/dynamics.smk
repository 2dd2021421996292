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
        "--tol {params.tol} {params.dt_max} {params.filter_order} "
        "--snapshots {params.snapshots} --resume "
        "--threads {threads} "
        "--out {output} 2> {log}"
