# Reproduction workflow for Boedec, Jaeger & Leonetti, PRE 88, 010702(R) (2013).
#
#   snakemake --cores 2                 everything (default target `all`)
#   snakemake --cores 2 benchmarks      the work-precision studies
#   snakemake figures/<name>.pdf        one figure from the cached results
#
# Stages: simulate (HDF5 under data/) -> extract (tables) -> fit -> plot (figures/).
# Every heavy rule records its cost with `benchmark:` under data/benchmarks/runtime/.

from snakemake.utils import min_version, validate

min_version("9.0")

configfile: "config/config.yaml"


validate(config, "config/schema.yaml")

ENV = "envs/environment.yml"
RUNTIME = "data/benchmarks/runtime"


rule all:
    input:
        "figures/bie_work_precision.pdf",


rule benchmarks:
    input:
        "figures/bie_work_precision.pdf",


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
    log:
        "logs/fig_bie_work_precision.log",
    conda:
        ENV
    shell:
        "python figures/bie_work_precision.py {input} {output.pdf} {output.png} > {log} 2>&1"
