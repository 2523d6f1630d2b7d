"""Checkpoints of a coupled run, so that a killed run resumes from the last one.

A checkpoint at exchange k is one folder, output/checkpoint/k<k>/: LIGGGHTS' restart
file (dem.restart: grains, velocities, contact history), the coupler's state (state.npz:
the forces of the interval that follows, the momentum books, the number of rows of every
record, LIGGGHTS' force and torque arrays, which a restart file lacks, and in a pipelined
run the fields already deposited for the fluid's next step) and
manifest.json (exchange, DEM step, OpenFOAM time, the files and their sizes).
OpenFOAM's fields of that time are its own time folder, written on request, with the
driving pressure gradient meanVelocityForce had (uniform/momentumSourceProperties, which
it reads when it starts there: without it a resumed run restarts the gradient from 0). The folder
is made as k<k>.tmp and renamed when complete, then the link `latest` is replaced
atomically: a run killed at any moment leaves the previous checkpoint whole. The last
`keep` checkpoints are kept.

Each checkpoint records the fingerprint of the setup it continues (`setup_fingerprint`:
the case without its duration and output settings, and the settled bed). A run folder
rendered again for a changed case has checkpoints of another setup: resuming one would
put the old grains and flow under the new settings, so the run sets them aside
(`supersede`) and starts fresh.
"""
from __future__ import annotations

import datetime
import hashlib
import json
import os
import shutil
from pathlib import Path

import numpy as np
import yaml

from sedflow.coupling.exchange import SolverError
from sedflow.coupling.fluid import written_times

__all__ = ["Checkpoint", "setup_fingerprint", "supersede"]

def setup_fingerprint(run_dir: Path) -> str:
    """sha256 of what a resumed run must share with its checkpoint: case.yaml without
    coupling.end_time and output (a run may be extended, its records thinned), nor the
    name of its coupling scheme (the keys it set are there, and they are the physics),
    and the settled bed dem/bed.data."""
    run_dir = Path(run_dir)
    case = yaml.safe_load((run_dir / "case.yaml").read_text())
    case.pop("output", None)
    for key in ("end_time", "scheme"):
        case.get("coupling", {}).pop(key, None)
    h = hashlib.sha256(json.dumps(case, sort_keys=True).encode())
    bed = run_dir / "dem" / "bed.data"
    if bed.exists():
        h.update(bed.read_bytes())
    return h.hexdigest()


def supersede(run_dir: Path) -> Path:
    """Move a previous setup's records and checkpoints (output/*) and its fluid time
    folders into output/superseded/<UTC time>/: the new run starts from nothing of
    them, and nothing computed is lost."""
    run_dir = Path(run_dir)
    out = run_dir / "output"
    dest = out / "superseded" / datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    dest.mkdir(parents=True)
    for item in out.iterdir():
        if item.name not in ("superseded", "run.lock", "heartbeat"):
            shutil.move(str(item), dest / item.name)
    fluid = run_dir / "fluid"
    for t in written_times(fluid) if fluid.is_dir() else ():
        (dest / "fluid").mkdir(exist_ok=True)
        shutil.move(str(t), dest / "fluid" / t.name)
    return dest


class Checkpoint:
    def __init__(self, folder: Path, keep: int = 2, on_prune=None, setup: str | None = None):
        """on_prune(fluid_time): called for each checkpoint dropped (its fluid fields go);
        setup: the run's setup fingerprint, recorded in each checkpoint."""
        self.folder, self.keep, self.on_prune, self.setup = Path(folder), keep, on_prune, setup
        self.latest = self.folder / "latest"
        self.dem_file = self.latest / "dem.restart"   # what dem/restart.in reads

    def exists(self) -> bool:
        return (self.latest / "manifest.json").exists()

    def save(self, k: int, fluid_time: float, dem, coupler, records: dict, pending=None) -> None:
        """pending: the fields deposited for the fluid's next step, when the loop has
        them already (the pipelined one), kept as fields_*."""
        self.folder.mkdir(parents=True, exist_ok=True)
        final = self.folder / f"k{k}"
        tmp = self.folder / f"k{k}.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir()
        dem.command(f"write_restart {tmp / 'dem.restart'}")
        meta = {"k": k, "fluid_time": fluid_time, "dem_step": int(dem.state().step), "records": records,
                **coupler.books.saved()}
        arrays = dem.force_arrays()          # what the next advance's first half-kick uses
        kept = {f"fields_{name}": np.asarray(getattr(pending, name))
                for name in pending.SAVED} if pending is not None else {}
        np.savez(tmp / "state.npz", eps_s=coupler.eps_s, meta=json.dumps(meta), **coupler.last.saved(),
                 **({} if arrays is None else {f"dem_{k}": v for k, v in arrays.items()}), **kept)
        files = {f.name: f.stat().st_size for f in tmp.iterdir()}
        (tmp / "manifest.json").write_text(json.dumps({**{x: meta[x] for x in ("k", "dem_step", "fluid_time")},
                                                       "files": files, "setup": self.setup}))
        shutil.rmtree(final, ignore_errors=True)
        os.replace(tmp, final)
        link = self.folder / "latest.tmp"
        link.unlink(missing_ok=True)
        link.symlink_to(final.name)
        os.replace(link, self.latest)          # the one atomic step that makes it current
        for old in sorted(self.folder.glob("k*[0-9]"), key=lambda d: int(d.name[1:]))[:-self.keep]:
            if self.on_prune:
                self.on_prune(json.loads((old / "manifest.json").read_text())["fluid_time"])
            shutil.rmtree(old, ignore_errors=True)

    def of_this_setup(self) -> bool:
        """Whether the latest checkpoint continues this setup (one that records none, from
        before setups were recorded, is not taken for it: it is set aside, not lost)."""
        recorded = json.loads((self.latest / "manifest.json").read_text()).get("setup")
        return self.setup is None or recorded == self.setup

    def load(self) -> dict:
        manifest = json.loads((self.latest / "manifest.json").read_text())
        for name, size in manifest["files"].items():
            f = self.latest / name
            if not f.exists() or f.stat().st_size != size:
                raise SolverError(f"checkpoint {self.latest.resolve()} is incomplete ({name}); "
                                  "remove it to resume from the one before, or rerun with --fresh")
        with np.load(self.latest / "state.npz") as z:
            state = {key: z[key] for key in z.files if key != "meta"}
            state["meta"] = json.loads(str(z["meta"]))
        return state
