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


def write_initial_profile(case_dir: Path, profile, perturbation: float = 0.0, seed: int = 1) -> None:
    """Set 0/U to U_x = profile(y) at the cell centres (OpenFOAM's writeCellCentres gives
    them), plus, where the profile is non-zero, random velocities of rms `perturbation`
    times its peak in each component (the first pressure solve makes them divergence-free)."""
    import foamlib
    import numpy as np

    case_dir = Path(case_dir)
    run_utility(["postProcess", "-func", "writeCellCentres", "-time", "0"], case_dir, "log.writeCellCentres")
    C = np.asarray(foamlib.FoamFieldFile(case_dir / "0" / "C").internal_field)
    for name in ("C", "Cx", "Cy", "Cz", "V"):
        (case_dir / "0" / name).unlink(missing_ok=True)
    U = np.zeros_like(C)
    U[:, 0] = profile(C[:, 1])
    if perturbation > 0:
        rng = np.random.default_rng(seed)
        U += (perturbation * U[:, 0].max() * (U[:, 0] > 0))[:, None] * rng.normal(size=U.shape)
    foamlib.FoamFieldFile(case_dir / "0" / "U").internal_field = U


def poiseuille(cfg, hb: float):
    """U_x(y) of plane Poiseuille flow between the bed top hb and the top wall, with the
    bulk velocity meanVelocityForce holds (a domain average, so ub hf = Ubar Ly)."""
    import numpy as np
    ly = cfg.domain.size[1]
    hf = ly - hb
    ub = cfg.fluid.mean_velocity * ly / hf

    def profile(y):
        eta = np.clip((y - hb) / hf, 0.0, 1.0)
        return 6 * ub * eta * (1 - eta)
    return profile


def mesh(run_dir: Path) -> None:
    """`sedflow mesh`: blockMesh, and the initial flow (Poiseuille over the settled bed)."""
    import json
    from sedflow.config import load_case
    run = Path(run_dir)
    run_utility(["blockMesh"], run / "fluid", "log.blockMesh")
    cfg = load_case(run / "case.yaml")
    if cfg.fluid.initial == "poiseuille":
        bed = run / "dem" / "bed.json"
        hb = json.loads(bed.read_text())["bed_top"] if bed.exists() else 0.0
        write_initial_profile(run / "fluid", poiseuille(cfg, hb), cfg.fluid.perturbation)
