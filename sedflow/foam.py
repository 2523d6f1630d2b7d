"""Running Debian's OpenFOAM v1912 and the project's solver."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

PREFIX = Path(os.environ.get("SEDFLOW_PREFIX", "/opt/sedflow"))


def solver_path() -> Path:
    p = PREFIX / "bin" / "sedflowFoam"
    if not p.exists():
        raise FileNotFoundError(f"{p} not found: run `make setup` (scripts/setup.sh) to build the solver")
    return p


def foam_env() -> dict:
    # Debian's binaries stop with "Could not find mandatory etc entry" without it.
    env = dict(os.environ)
    env.setdefault("WM_PROJECT_DIR", "/usr/share/openfoam")
    env.setdefault("FOAM_SIGFPE", "1")    # trap floating-point errors: a NaN stops the run
    return env


def run_utility(args: list[str], case_dir: Path, log_name: str) -> None:
    """Run an OpenFOAM utility (blockMesh, ...) in case_dir; raise with the log path on failure."""
    log = Path(case_dir) / log_name
    with open(log, "w") as fh:
        rc = subprocess.call(args + ["-case", str(case_dir)], stdout=fh, stderr=subprocess.STDOUT,
                             env=foam_env())
    if rc != 0:
        raise RuntimeError(f"{args[0]} failed (exit {rc}); log: {log}")
