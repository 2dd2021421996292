# Linear stability of stationary states (studies/stability_spectra.py, docs/stability.md).
#
#   snakemake --cores 2 stability_spectra
#
# The spectrum at (0.97, 490) on N = 2112 takes 1.4 hours on one core beside another job
# (N single-layer velocities), the whole study about 4 hours; each spectrum is kept under
# benchmarks/stability_spectra_parts/ of the run directory as soon as it is done, so an
# interrupted run resumes there (the parts are not rule outputs: a forced rerun keeps them).

STABILITY_CASES = [(0.93, 100), (0.93, 200), (0.93, 304), (0.93, 400), (0.97, 300), (0.97, 490)]


rule stability_spectra:
    """Leading eigenvalues about stationary states at two grid sizes, the sphere check,
    the time stepper's own response to the leading mode."""
    input:
        states=[state(d, b) for d, b in STABILITY_CASES],
        script="studies/stability_spectra.py",
    output:
        json=committed(f"{OUT}/benchmarks/stability_spectra.json"),
        md=committed(f"{OUT}/benchmarks/stability_spectra.md"),
    params:
        # the states' directory (d<Delta>/bo<Bo>.h5 below it), from the first state's path
        states=lambda wildcards, input: os.path.dirname(os.path.dirname(input.states[0])),
        parts=f"{OUT}/benchmarks/stability_spectra_parts",
    log:
        f"{LOGS}/stability_spectra.log",
    benchmark:
        f"{RUNTIME}/stability_spectra.tsv"
    threads: 1
    resources:
        mem_mb=6000,
        runtime=420,
    conda:
        ENV
    shell:
        "python {input.script} --states {params.states} --parts {params.parts} "
        "--out {output.json} 2> {log}"


rule fig_stability_spectra:
    input:
        spectra=f"{OUT}/benchmarks/stability_spectra.json",
        script="figures/stability_spectra.py",
    output:
        pdf=committed(f"{OUT}/figures/stability_spectra.pdf"),
        png=committed(f"{OUT}/figures/stability_spectra.png"),
    log:
        f"{LOGS}/fig_stability_spectra.log",
    conda:
        ENV
    shell:
        "python {input.script} {input.spectra} {output.pdf} {output.png} 2> {log}"
