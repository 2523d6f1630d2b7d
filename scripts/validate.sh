#!/usr/bin/env bash
# README's main command: set up (apt, solver build, .venv), then the laptop validation.
# Plain bash, so it runs on a bare Debian 12 without make. PROFILE=slurm for a cluster.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/snakemake --profile "workflow/profiles/${PROFILE:-laptop}" "${@:-validate_all}"
