# Linear stability of stationary states (studies/stability_spectra.py, docs/stability.md).
# Included from the Snakefile; uses its ENV, RUNTIME and steady_state rule.
#
#   snakemake --cores 2 stability_spectra
#
# The spectrum at (0.97, 490) on N = 1408 takes ~25 minutes of one free core (1408
# single-layer assemblies), the whole study about an hour; each spectrum is kept under
# data/benchmarks/stability_spectra_parts/ as soon as it is done, so an interrupted run
# resumes there (the parts are not rule outputs: a forced rerun keeps them).

# the stationary states the study analyses (one place: their directory may move)
STABILITY_STATES_DIR = "data/states"
STABILITY_STATES = [
    f"{STABILITY_STATES_DIR}/d{d}/bo{b}.h5"
    for d, b in (("0.93", "100"), ("0.93", "200"), ("0.93", "304"), ("0.93", "400"),
                 ("0.97", "300"), ("0.97", "490"))
]


rule stability_spectra:
    """Leading eigenvalues about stationary states at two grid sizes, the sphere check,
    the time stepper's own response to the leading mode."""
    input:
        states=STABILITY_STATES,
        script="studies/stability_spectra.py",
    output:
        json="data/benchmarks/stability_spectra.json",
        md="data/benchmarks/stability_spectra.md",
    params:
        states=STABILITY_STATES_DIR,
        parts="data/benchmarks/stability_spectra_parts",
    log:
        "logs/stability_spectra.log",
    benchmark:
        f"{RUNTIME}/stability_spectra.tsv"
    threads: 1
    resources:
        mem_mb=6000,
        runtime=150,
    conda:
        ENV
    shell:
        "python {input.script} --states {params.states} --parts {params.parts} "
        "--out {output.json} 2> {log}"


rule fig_stability_spectra:
    input:
        "data/benchmarks/stability_spectra.json",
        script="figures/stability_spectra.py",
    output:
        pdf="figures/stability_spectra.pdf",
        png="figures/stability_spectra.png",
    log:
        "logs/fig_stability_spectra.log",
    conda:
        ENV
    shell:
        "python {input.script} {input[0]} {output.pdf} {output.png} 2> {log}"
