# Laptop: 2 cores, short simulated times (set in workflow/config.yaml overrides).
cores: 2
printshellcmds: true
config:
  - scale=laptop
# A killed run resumes from its checkpoint on the next call, without manual flags:
# Snakemake's own lock is off (each run folder has its own, output/run.lock, so two runs
# never share one) and half-made outputs are remade.
nolock: true
rerun-incomplete: true
