# Snakemake profile for a SLURM cluster (Snakemake 9 with its SLURM executor plugin).
#
#   pip install -r envs/requirements.txt -r envs/requirements-slurm.txt -e .
#   snakemake --profile profiles/slurm     # on the login node, inside tmux or screen
#
# Exercised by CI on a one-node SLURM 22.05 without accounting (.ci/slurm/run.sh).
# Lines marked SITE are the ones a cluster may need changed (README.md, "On a cluster").
executor: slurm
jobs: 50                       # SLURM jobs queued or running at once
latency-wait: 60               # a shared file system can show a job's output late
rerun-incomplete: true
retries: 0                     # a state the solver refuses fails again the same way
show-failed-logs: true         # print the log of a failed job, not only its path
local-cores: 1                 # the tables, the fit, the figures (localrules) run here

# Job status.  SITE: `squeue` works on every cluster, for MinJobAge seconds after a job
# has ended (300 by default: `scontrol show config | grep MinJobAge`).  The plugin's own
# default, `sacct`, needs the accounting database: where `sacct -X` answers "Slurm
# accounting storage is disabled", every sacct status query fails and Snakemake waits
# forever after the jobs have ended.  Where sacct works, either command does.
slurm-status-command: squeue
# Seconds before the first status query, and between queries while jobs finish (the
# plugin adds 10 s after each query in which nothing finished, up to 180 s); its default
# is 40.  SITE: a busy cluster may ask for longer.
slurm-init-seconds-before-status-checks: 10

# Job size.  A stationary state takes seconds to minutes: as a SLURM job of its own it
# would spend longer queueing than computing.  The states of one continuation chain
# (rule steady_state, group "steady") run in one job, and this many chains share a job,
# side by side on as many cores: a job of 2 chains asks for 2 CPUs, 2 x 2000 MB and
# the sum of its states' `runtime` along the longer chain (30 min each: 2 h for 4
# states).  SITE: more chains per job make fewer, wider jobs; never more than the CPUs
# of one node, or the job is accepted but never starts (squeue: PartitionConfig).
group-components:
  - steady=2

default-resources:
  # SITE: the partition; without it sbatch uses the cluster's default partition.  An
  # unknown name is refused ("invalid partition specified"); `sinfo -s` lists them.
  # slurm_partition: "compute"
  # SITE: the account to charge (sbatch -A) where the cluster requires one.  Without it
  # the plugin tries to guess one from sacct (plugin 2.8.0: the guess always fails and
  # it submits without -A, after the warning "Unable to guess SLURM account").
  # slurm_account: "my_project"
  runtime: 30                  # minutes (sbatch --time) for a rule that sets none
  mem_mb: 2000
