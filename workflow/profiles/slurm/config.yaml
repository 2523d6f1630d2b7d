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
# A run longer than a job (runtime) is chained over jobs without a person: `sedflow run`
# reads its job's time limit from squeue and stops SEDFLOW_STOP_MARGIN s before it
# (default 600, at most a quarter of the job) at the next exchange with a checkpoint,
# exit 75; the retries below submit the next job, which goes on from that checkpoint
# (Paper-scale 2b, ~2300 core-hours, needs about 3-4 jobs of 24 h). A failed job is
# retried as well, and fails again in its first minutes. No --signal in slurm_extra:
# SLURM signals every process of the job's step, and the Snakemake and the shell around
# `sedflow run` end on SIGUSR1 (with B: the batch shell does, which ends the job).
retries: 10
