# Cluster: paper-scale durations, one SLURM job per rule
# (pip install snakemake-executor-plugin-slurm, i.e. `pip install -e .[slurm]`).
executor: slurm
jobs: 50
latency-wait: 60
config:
  - scale=paper
default-resources:
  slurm_partition: "compute"
  runtime: 1440
  mem_mb: 8000
  cpus_per_task: 2
