#!/usr/bin/env bash
# Idempotent set-up of everything sedflow needs on Debian 12 (run as root):
# Debian's OpenFOAM v1912 and LIGGGHTS 3.8, the custom solver sedflowFoam, and the
# Python environment (.venv) with sedflow installed. Quick when already done.
set -euo pipefail
cd "$(dirname "$0")/.."
PREFIX=${SEDFLOW_PREFIX:-/opt/sedflow}
# libgl1 ... libxt6: VTK's off-screen rendering (pyvista, Fig. 9) on a machine without X;
# chromium: the headless browser that opens the HTML report (tests/test_report.py)
pkgs="openfoam liggghts libliggghts-dev build-essential flex bison zlib1g-dev libopenmpi-dev openmpi-bin dpkg-dev python3-venv libgl1 libegl1 libosmesa6 libgl1-mesa-dri libxrender1 libxt6 chromium"
stamp=$PREFIX/.apt-done-$(echo "$pkgs" | md5sum | cut -c1-8)    # a new package list installs again
if [ ! -f "$stamp" ]; then
  export DEBIAN_FRONTEND=noninteractive
  # deb-src is needed to get OpenFOAM's headers and wmake (Debian ships neither).
  if ! grep -rqs '^Types: deb deb-src\|^deb-src' /etc/apt/sources.list /etc/apt/sources.list.d/; then
    printf 'Types: deb-src\nURIs: http://deb.debian.org/debian\nSuites: bookworm\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
      > /etc/apt/sources.list.d/sedflow-src.sources
  fi
  apt-get update -qq
  apt-get install -y -qq $pkgs >/dev/null
  mkdir -p "$PREFIX"; touch "$stamp"
fi
bash openfoam_cases/build_solver.sh "$PREFIX"
if [ ! -x .venv/bin/python ] || [ pyproject.toml -nt .venv/.installed ]; then
  python3 -m venv .venv
  .venv/bin/pip install -q --upgrade pip
  .venv/bin/pip install -q -e '.[test,slurm]'    # slurm: the profile's executor (tests/test_slurm.py)
  touch .venv/.installed
fi
echo "sedflow setup complete"
