#!/usr/bin/env bash
# Time the README's two set-up commands from a fresh clone of this repository's HEAD and
# check that the run reproduces the committed science outputs of data/full/ byte for byte.
#
#   bash benchmarks/fresh_clone.sh [WORKDIR]      (default WORKDIR: a new directory in /tmp)
#
# Writes benchmarks/records/fresh_clone.txt in this checkout: the commit, the seconds of
# `pip install ...` and of `snakemake --cores 2`, and the tracked files the run changed
# (`git status --short` in the clone: none should appear; the run writes its timing records
# into data/full/runtime/, which git ignores, and its digests.json says which science
# output differs).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$(mktemp -d /tmp/tether-fresh-XXXX)}
git clone -q "$here" "$work/repo"
cd "$work/repo"
commit=$(git rev-parse --short HEAD)
python3 -m venv "$work/venv"
# shellcheck disable=SC1091
source "$work/venv/bin/activate"
t0=$(date +%s)
pip install -q -r envs/requirements.txt -e .
t1=$(date +%s)
snakemake --cores 2 > "$work/snakemake.log" 2>&1
t2=$(date +%s)
changed=$(git status --short --untracked-files=no)
{
    echo "# fresh clone of $commit on $(nproc) cores: the README's two set-up commands"
    echo "pip_install_seconds $((t1 - t0))"
    echo "snakemake_cores_2_seconds $((t2 - t1))"
    echo "snakemake_jobs $(grep -c '^Finished jobid' "$work/snakemake.log" || true)"
    echo "# tracked files changed by the run (git status --short):"
    if [ -n "$changed" ]; then printf '%s\n' "$changed"; else echo "(none)"; fi
} > "$here/benchmarks/records/fresh_clone.txt"
cat "$here/benchmarks/records/fresh_clone.txt"
