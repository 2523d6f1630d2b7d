"""Render a run folder from a case config and the templates.

runs/<case>/
  case.yaml        resolved config (what `sedflow run` reads)
  metadata.json    derived quantities (Ga, contact time, damping, ...) and versions
  fluid/           OpenFOAM case (templates/openfoam)
  dem/in.liggghts  LIGGGHTS input (liggghts_inputs/<template>.in.j2)
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

import jinja2
import yaml

from sedflow.config import DEM_TEMPLATES, CaseConfig
from sedflow.coupling.checkpoint import Checkpoint

ROOT = Path(__file__).resolve().parent.parent
TEMPLATES = ROOT / "templates"


def _next_prime(n: int) -> int:
    # LIGGGHTS wants its random seeds prime and > 10000.
    n = max(n, 10007)
    while any(n % p == 0 for p in range(2, int(math.isqrt(n)) + 1)):
        n += 1
    return n


def context(cfg: CaseConfig) -> dict:
    g = cfg.gravity
    g_mag = math.sqrt(sum(c * c for c in g))
    cyclic = []
    for ax, (a, b) in ((0, ("left", "right")), (1, ("bottom", "top")), (2, ("front", "back"))):
        if cfg.domain.periodic[ax]:
            cyclic += [a, b]
    ctx = cfg.model_dump()
    ctx.update(
        c={**cfg.contact.model_dump(), **cfg.contact_model.summary()},
        cfd_steps_per_exchange=cfg.cfd_steps_per_exchange,
        cfd_dt=cfg.cfd_dt, dem_dt=cfg.dem_dt,
        g_mag=g_mag, g_dir=[c / g_mag for c in g],
        cyclic_patches=cyclic,
        seed=_next_prime(cfg.particles.placement.seed),
        thermo_every=max(1, cfg.coupling.dem_steps_per_exchange * 1000),
        bed_file=None,
        box_height=cfg.domain.size[1],
        all_frozen=False,
        restart_file=None,
    )
    return ctx


def _env(folder: Path) -> jinja2.Environment:
    return jinja2.Environment(loader=jinja2.FileSystemLoader(str(folder)),
                              undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                              trim_blocks=True, lstrip_blocks=True)


def foreign_output(run_dir: Path, name: str) -> str | None:
    """The case whose records or checkpoints run_dir holds, if not case `name` (a folder
    rendered for one case and run holds that case's output; the same case rendered again
    with other settings is its own: `sedflow run` sets the old setup's checkpoint aside)."""
    run_dir = Path(run_dir)
    out = run_dir / "output"
    held = out.is_dir() and any((out / f).exists() for f in ("particles.h5", "fluid.h5", "checkpoint", "timing.json"))
    if not held:
        return None
    try:
        other = json.loads((run_dir / "metadata.json").read_text())["case"]
    except (OSError, ValueError, KeyError):
        other = "unknown (no metadata.json)"
    return None if other == name else other


def render(cfg: CaseConfig, run_dir: Path) -> Path:
    run_dir = Path(run_dir)
    ctx = context(cfg)
    foam = TEMPLATES / "openfoam"
    env = _env(foam)
    for src in sorted(p for p in foam.rglob("*") if p.is_file()):
        rel = src.relative_to(foam)
        out = run_dir / "fluid" / rel
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(env.get_template(rel.as_posix()).render(ctx))
    (run_dir / "fluid" / "fluid.foam").touch()   # what ParaView opens
    (run_dir / "dem").mkdir(parents=True, exist_ok=True)
    dem = _env(DEM_TEMPLATES).get_template(f"{cfg.template}.in.j2")
    if cfg.particles.placement.kind == "lattice":
        import numpy as np
        from sedflow.bed import FROZEN, MOBILE, frozen_types, write_data
        p = cfg.particles
        x = p.placement.lattice()
        types = frozen_types(x[:, 1], p.diameter, p.frozen_layers)
        if (types == FROZEN).all():
            # LIGGGHTS wants atom type 1 present: a fully fixed bed keeps type 1, frozen as a whole
            types[:], ctx["all_frozen"] = MOBILE, True
        write_data(run_dir / "dem" / "bed.data", cfg.domain.size, x, np.full(len(x), p.diameter),
                   np.full(len(x), p.density), types)
        ctx["bed_file"] = "bed.data"
    if cfg.particles.placement.kind == "bed":
        # the settling box may be taller than the channel, to insert loosely
        region = cfg.particles.placement.region
        (run_dir / "dem" / "settle.in").write_text(
            dem.render({**ctx, "box_height": max(cfg.domain.size[1], region[3])}))
        if cfg.particles.placement.bed_shape is not None:
            # the flat bed, carved to the shape, settles again from its data file
            (run_dir / "dem" / "reshape.in").write_text(dem.render({**ctx, "bed_file": "carved.data"}))
        ctx["bed_file"] = "bed.data"
    (run_dir / "dem" / "in.liggghts").write_text(dem.render(ctx))
    # the same set-up from a checkpoint's LIGGGHTS restart file (grains, history), named
    # relative to dem/ (LIGGGHTS' working folder) so that a run folder copied elsewhere resumes
    restart = Checkpoint(run_dir.absolute() / "output" / "checkpoint").dem_file
    (run_dir / "dem" / "restart.in").write_text(
        dem.render({**ctx, "restart_file": os.path.relpath(restart, (run_dir / "dem").absolute())}))
    (run_dir / "case.yaml").write_text(yaml.safe_dump(json.loads(cfg.model_dump_json()), sort_keys=False))
    (run_dir / "metadata.json").write_text(json.dumps({"case": cfg.name, **cfg.derived()}, indent=2))
    return run_dir
