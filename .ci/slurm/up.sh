#!/usr/bin/env bash
# Bring up a one-node SLURM cluster on this machine, for exercising profiles/slurm.
#
# Needs root on Debian 12 (bookworm) or a derivative; works without systemd (the daemons
# are started directly, not as services).  Installs the Debian packages slurmctld, slurmd,
# slurm-client and munge (run `apt-get update` first on a fresh machine), writes
# /etc/slurm/slurm.conf for one node with this machine's CPUs and 85 % of its memory, in
# one partition `debug`, with no accounting database (sacct does not work, so Snakemake's
# SLURM plugin must be told `--slurm-status-command squeue`, as profiles/slurm does), and
# starts munged, slurmctld and slurmd.  Their PIDs are written to pid files under
# $SLURM_RUN_DIR (default /run/tether-slurm); .ci/slurm/down.sh stops exactly those PIDs.
#
#   bash .ci/slurm/up.sh            # ~3 s once installed
#   bash .ci/slurm/down.sh
set -euo pipefail
RUN_DIR=${SLURM_RUN_DIR:-/run/tether-slurm}

if [ "$(id -u)" -ne 0 ]; then
  echo "up.sh: must run as root (it installs packages and starts system daemons)" >&2
  exit 2
fi
for pidfile in "$RUN_DIR"/*.pid; do
  if [ -s "$pidfile" ] && kill -0 "$(cat "$pidfile")" 2>/dev/null; then
    echo "up.sh: a daemon from an earlier start still runs ($pidfile); run down.sh first" >&2
    exit 2
  fi
done
# a cluster this script did not start would fight over ports 6817/6818
if [ -e /run/slurmctld.pid ] && kill -0 "$(cat /run/slurmctld.pid)" 2>/dev/null; then
  echo "up.sh: another slurmctld runs (/run/slurmctld.pid); not starting a second one" >&2
  exit 2
fi

echo "== installing slurmctld slurmd slurm-client munge"
DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
  slurmctld slurmd slurm-client munge > /dev/null

install -d -m 755 "$RUN_DIR"
mkdir -p /var/lib/slurm/slurmctld /var/lib/slurm/slurmd /var/log/slurm
chown slurm:slurm /var/lib/slurm/slurmctld /var/log/slurm

# slurmctld must resolve its own host name
node=$(hostname -s)
getent hosts "$node" > /dev/null || echo "127.0.0.1 $node" >> /etc/hosts

# The node as slurmd sees it (CPUs, sockets, cores, memory), with RealMemory lowered to
# 85 %: a node that reports less memory than configured is drained.
hw=$(slurmd -C | head -n 1)
mem=$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<< "$hw")
hw=$(sed "s/RealMemory=[0-9]*/RealMemory=$((mem * 85 / 100))/" <<< "$hw")

cat > /etc/slurm/slurm.conf <<CONF
# One-node cluster written by .ci/slurm/up.sh
ClusterName=tether-ci
SlurmctldHost=$node
SlurmUser=slurm
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
ReturnToService=2
SlurmctldPidFile=$RUN_DIR/slurmctld.pid
SlurmdPidFile=$RUN_DIR/slurmd.pid
SlurmdSpoolDir=/var/lib/slurm/slurmd
StateSaveLocation=/var/lib/slurm/slurmctld
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
# no slurmdbd: squeue is the only status query that works; finished jobs stay visible
# to it for MinJobAge seconds
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=300
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
$hw State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF

# munge authenticates every SLURM message; the Debian package creates the key
[ -s /etc/munge/munge.key ] || mungekey --create --keyfile=/etc/munge/munge.key
chown munge:munge /etc/munge/munge.key
chmod 600 /etc/munge/munge.key
install -d -o munge -g munge -m 755 /run/munge
# munged writes its pid file as user munge: a directory of its own
install -d -o munge -g munge -m 755 "$RUN_DIR/munge"
runuser -u munge -- /usr/sbin/munged --pid-file="$RUN_DIR/munge/munged.pid"
munge -n | unmunge > /dev/null

echo "== starting slurmctld, slurmd"
/usr/sbin/slurmctld
/usr/sbin/slurmd
state=
for _ in $(seq 60); do
  state=$(sinfo -h -o %T 2> /dev/null || true)
  [ "$state" = idle ] && break
  sleep 1
done
if [ "$state" != idle ]; then
  echo "up.sh: the node did not become idle within 60 s (state '$state');" \
       "see /var/log/slurm/slurmctld.log and slurmd.log" >&2
  exit 1
fi
sinfo
srun -n 1 true
echo "== SLURM up (pid files in $RUN_DIR)"
