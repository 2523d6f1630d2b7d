# Laptop: 2 cores, short simulated times (set in workflow/config.yaml overrides).
cores: 2
printshellcmds: true
config:
  - scale=laptop
