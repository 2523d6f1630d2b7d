# Cluster: paper-scale durations, one SLURM job per rule
# (pip install snakemake-executor-plugin-slurm, i.e. `pip install -e .[slurm]`).
executor: slurm
jobs: 50
latency-wait: 60
config:
  - scale=paper
# partition and account: SLURM's own SBATCH_PARTITION / SBATCH_ACCOUNT in the environment
# (or the cluster's default), so this file is not edited per cluster
default-resources:
  runtime: 1440
  mem_mb: 8000
  cpus_per_task: 2
# A killed run resumes from its checkpoint on the next call, without manual flags:
# Snakemake's own lock is off (each run folder has its own, output/run.lock, so two runs
# never share one) and half-made outputs are remade.
nolock: true
rerun-incomplete: true
