#!/usr/bin/env bash
# README's test command: set up (apt, solver build, .venv), then the test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export PATH="$PWD/.venv/bin:$PATH"
exec pytest -q "$@"
