#!/usr/bin/env bash
# Stop the daemons .ci/slurm/up.sh started, by the PIDs in its pid files (nothing else).
# Jobs still in the queue are cancelled first, so that slurmd leaves no job steps behind.
set -uo pipefail
RUN_DIR=${SLURM_RUN_DIR:-/run/tether-slurm}

stop() {  # stop <pid file>: SIGTERM, wait up to 10 s, then SIGKILL
  local pidfile=$1 pid
  [ -s "$pidfile" ] || return 0
  pid=$(cat "$pidfile")
  if kill -0 "$pid" 2> /dev/null; then
    kill "$pid"
    for _ in $(seq 20); do kill -0 "$pid" 2> /dev/null || break; sleep 0.5; done
    if kill -0 "$pid" 2> /dev/null; then
      kill -KILL "$pid"
      echo "down.sh: killed $pidfile ($pid) after 10 s"
    else
      echo "down.sh: stopped $pidfile ($pid)"
    fi
  fi
  rm -f "$pidfile"
}

if [ -s "$RUN_DIR/slurmctld.pid" ] && kill -0 "$(cat "$RUN_DIR/slurmctld.pid")" 2> /dev/null; then
  scancel --full --quiet --user="$(id -un)" 2> /dev/null || true
fi
stop "$RUN_DIR/slurmd.pid"
stop "$RUN_DIR/slurmctld.pid"
stop "$RUN_DIR/munge/munged.pid"
