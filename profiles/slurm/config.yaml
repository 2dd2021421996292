# Snakemake profile for a SLURM cluster (Snakemake >= 8, executor plugin):
#   pip install snakemake-executor-plugin-slurm
#   snakemake --profile profiles/slurm
# Each stationary state is one single-core job (rule steady_state declares threads: 1,
# mem_mb and runtime); chains are sequential, so at most one job per chain runs at once.
# Adapt slurm_partition / slurm_account to your site.  Not exercised here: this machine has
# no scheduler.
executor: slurm
jobs: 50
latency-wait: 60
retries: 1
rerun-incomplete: true
default-resources:
  slurm_partition: "standard"
  slurm_account: "your_account"
  runtime: 30
  mem_mb: 2000
  cpus_per_task: 1
