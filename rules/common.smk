# Paths, cases and helpers shared by the rule files.
#
# Every output of a configuration lies under its run directory OUT = data/<run>/: states,
# tables, fit, figures, write-up, benchmarks, timing records (OUT/runtime) and logs.  The
# configuration is checked first (by tether.workflow.check_config, against the
# schema, then the cases); bad input stops the workflow with exit status 2.

import os
import sys

from tether.workflow import ConfigError, check_config, spell, state_name

# Threads: Snakemake gives each job's shell command OMP_NUM_THREADS, OPENBLAS_NUM_THREADS
# and MKL_NUM_THREADS equal to the rule's `threads` (1 unless a rule says otherwise), the
# `tether` commands get `--threads {threads}` and the scripts pin one thread themselves
# (tether.threads): two jobs with 2 OpenBLAS threads each made a 1056 x 1056 solve 10x
# slower (BENCHMARKS.md 4d).

try:
    check_config(config, "config/schema.yaml", workflow.config_settings.overwrite_config)
except ConfigError as err:
    sys.stderr.write(f"config error: {err}\n")
    sys.exit(2)

# conda: paths in a rule file are relative to that file
ENV = "../envs/environment.yml"
OUT = f"data/{config['run']}"
RUNTIME = f"{OUT}/runtime"
LOGS = f"{OUT}/logs"


def state(delta, bo):
    """Path of the stationary state at (delta, bo) in this run."""
    return f"{OUT}/states/{state_name(delta, bo)}.h5"


CHAINS = {spell(c["delta"]): [spell(b) for b in c["bo"]] for c in config["chains"]}
STATES = [state(d, b) for d, bos in CHAINS.items() for b in bos]
FIG1 = config["fig1"]
FIGURES = ["fig2_shapes", "fig3_profiles", "fig4_tension", "lambda_sensitivity",
           "inference_loo"] + (
    ["fig1_dynamics"] if FIG1["enabled"] else []
)
BENCH = config["benchmarks"]
REACH = BENCH.get("reach", {"deltas": [], "bo_max": 1000, "wall_limit": 900})
EVOLVE_HARD = BENCH.get("evolve_hard", {"cases": []})
EVOLVE_HARD_CASES = {f"d{spell(c['delta'])}_bo{spell(c['bo'])}": c for c in EVOLVE_HARD["cases"]}
LONG_TIME = BENCH.get("long_time")
LONG_TIME_CASE = f"d{spell(LONG_TIME['delta'])}_bo{spell(LONG_TIME['bo'])}" if LONG_TIME else None
LONG_TIME_STEADY = state(LONG_TIME["delta"], LONG_TIME["bo"]) if LONG_TIME else []


def seed_of(wildcards):
    """The previous state of the chain of (delta, bo), none for the first."""
    bos = CHAINS[wildcards.delta]
    i = bos.index(wildcards.bo)
    return [] if i == 0 else [state(wildcards.delta, bos[i - 1])]



# the linear stability study's result (target studies, about 4 hours): Fig. 1 and the
# write-up quote it when it is there, without making it an input
STABILITY_JSON = f"{OUT}/benchmarks/stability_spectra.json"
