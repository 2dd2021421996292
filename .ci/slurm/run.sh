#!/usr/bin/env bash
# The reduced sweep through profiles/slurm on a one-node SLURM cluster, checked against
# a local run of the same configuration.
#
#   bash .ci/slurm/run.sh            (as root; CI runs it from .ci/run)
#
# 1. brings up the cluster (.ci/slurm/up.sh) and arranges that .ci/slurm/down.sh stops
#    its daemons when this script ends, however it ends;
# 2. copies the repository's tracked files twice into $WORK, without results;
# 3. runs `snakemake --cores 2 --configfile $CONFIG` in the first copy and
#    `snakemake --profile profiles/slurm --configfile $CONFIG` in the second, each under
#    a timeout that sends SIGINT (on which Snakemake cancels its SLURM jobs and stops;
#    on SIGTERM it waits for pending jobs, possibly forever), then SIGKILL 60 s later;
# 4. compares the fit JSON and the stationary table (.ci/slurm/compare.py).
#
# Settings (environment):
#   CONFIG        configuration file (default config/ci.yaml)
#   RESULTS       run directory of that configuration, relative to the workflow
#                 directory (default data/<run>, <run> the config's `run` key)
#   WORK          where the two copies go (default: a new folder under /tmp, kept)
#   RUN_TIMEOUT   seconds allowed to each Snakemake run (default 1800)
#   SLURM_UP=0    use a cluster that is already up instead of starting (and stopping) one
#   UNGROUPED=1   also run the SLURM profile on a copy whose Snakefile has its `group:`
#                 and `localrules:` lines removed (every job its own SLURM job), to
#                 measure what the grouping saves; checked against the local run too
# Prints the wall time of each run (with the load average) and the SLURM jobs submitted.
set -euo pipefail
REPO=$(cd "$(dirname "$0")/../.." && pwd)
HERE="$REPO/.ci/slurm"
CONFIG=${CONFIG:-config/ci.yaml}
RESULTS=${RESULTS:-data/$(python3 -c "import sys, yaml; print(yaml.safe_load(open(sys.argv[1]))['run'])" "$REPO/$CONFIG")}
RUN_TIMEOUT=${RUN_TIMEOUT:-1800}
WORK=${WORK:-$(mktemp -d /tmp/tether-slurm.XXXXXX)}
export OPENBLAS_NUM_THREADS=1 NUMBA_NUM_THREADS=1
if ! git -C "$REPO" rev-parse --git-dir > /dev/null 2>&1; then
  echo "run.sh: $REPO is not a git checkout (the copies are made of its tracked files)" >&2
  exit 2
fi

if [ "${SLURM_UP:-1}" != 0 ]; then
  trap 'bash "$HERE/down.sh"' EXIT
  trap 'exit 143' TERM INT HUP
  if ! dpkg -s slurmctld slurmd slurm-client munge > /dev/null 2>&1; then
    apt-get update -q > /dev/null
  fi
  bash "$HERE/up.sh"
fi

copy() {  # copy <dir>: the tracked files as they are in the work tree, no results
  rm -rf "$1"
  mkdir -p "$1"
  git -C "$REPO" ls-files -z | (cd "$REPO" && tar --null -T - -cf -) | tar -xf - -C "$1"
  rm -rf "${1:?}/${RESULTS:?}"
}

run() {  # run <name> <snakemake arguments...>: one timed run in $WORK/<name>
  local name=$1 start rc=0
  shift
  copy "$WORK/$name"
  if [ "$name" = slurm-ungrouped ]; then
    # drop the `localrules:` statement of the Snakefile and every `group:` directive (with
    # its value on the next line) of the rule files
    awk 'skip && /^[ \t]/ { next } { skip = 0 }
         /^localrules:/ { skip = 1; next } { print }' "$REPO/Snakefile" > "$WORK/$name/Snakefile"
    for smk in "$REPO"/rules/*.smk; do
      awk 'drop { drop = 0; next } /^[ \t]*group:[ \t]*$/ { drop = 1; next } { print }' \
        "$smk" > "$WORK/$name/rules/$(basename "$smk")"
    done
  fi
  echo "== $name run: snakemake $* (load: $(cut -d' ' -f1-3 /proc/loadavg))"
  start=$(date +%s)
  (cd "$WORK/$name" &&
     timeout -s INT -k 60 "$RUN_TIMEOUT" snakemake "$@" --configfile "$CONFIG" \
       > snakemake.log 2>&1) || rc=$?
  echo "$name: $(( $(date +%s) - start )) s wall, exit $rc, load after:" \
       "$(cut -d' ' -f1-3 /proc/loadavg) (log $WORK/$name/snakemake.log)"
  if [ "$rc" -ne 0 ]; then
    tail -n 40 "$WORK/$name/snakemake.log"
    [ "$rc" -eq 124 ] && echo "$name: stopped by the ${RUN_TIMEOUT} s timeout"
    # SLURM jobs of this run left behind (after SIGKILL): their name is the run ID
    local run_id
    run_id=$(sed -n 's/^SLURM run ID: //p' "$WORK/$name/snakemake.log" | head -n 1)
    [ -n "$run_id" ] && scancel --name="$run_id" 2> /dev/null
    return "$rc"
  fi
}

submitted() {  # submitted <name>: SLURM jobs the run submitted
  grep -c 'has been submitted with SLURM jobid' "$WORK/$1/snakemake.log" || true
}

run local --cores 2
run slurm --profile profiles/slurm
echo "slurm: $(submitted slurm) SLURM jobs submitted"
python "$HERE/compare.py" "$WORK/local/$RESULTS" "$WORK/slurm/$RESULTS"
if [ "${UNGROUPED:-0}" = 1 ]; then
  run slurm-ungrouped --profile profiles/slurm
  echo "slurm-ungrouped: $(submitted slurm-ungrouped) SLURM jobs submitted"
  python "$HERE/compare.py" "$WORK/local/$RESULTS" "$WORK/slurm-ungrouped/$RESULTS"
fi
echo "SLURM stage: ${SECONDS} s in all"
