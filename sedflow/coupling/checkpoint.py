"""Checkpoints of a coupled run, so that a killed run resumes from the last one.

A checkpoint at exchange k is one folder, output/checkpoint/k<k>/: LIGGGHTS' restart
file (dem.restart: grains, velocities, contact history), the coupler's state (state.npz:
the forces of the interval that follows, the momentum books, the number of rows of every
record, LIGGGHTS' force and torque arrays, which a restart file lacks, and in a pipelined
run the fields already deposited for the fluid's next step) and
manifest.json (exchange, DEM step, OpenFOAM time, the files, their sizes and sha256).
A spin-up's checkpoint (`save_state`) is the same folder without the grains.
OpenFOAM's fields of that time are its own time folder, written on request, with the
driving pressure gradient meanVelocityForce had (uniform/momentumSourceProperties, which
it reads when it starts there: without it a resumed run restarts the gradient from 0). The folder
is made as k<k>.tmp, its files flushed to the disk (fsync), and renamed when complete,
then the link `latest` is replaced atomically: a run killed at any moment, or a machine
that loses power, leaves the previous checkpoint whole. The last `keep` checkpoints are kept.

A checkpoint proves itself before it is resumed (`damage`): every file of its manifest
there, of its size and checksum, and OpenFOAM's time folder there. A damaged latest one
(flipped bytes, a truncated or missing file, a manifest of another checkpoint) is passed
over for the newest intact one, said in one line; where none is intact the run stops,
saying so in one line, and nothing is deleted.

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
from sedflow.coupling.fluid import written_at, written_times

__all__ = ["Checkpoint", "NoIntactCheckpoint", "setup_fingerprint", "supersede"]


class NoIntactCheckpoint(SolverError):
    """Checkpoints are there and none of them is whole."""


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _fsync(path: Path) -> None:
    """Flush a file or a folder (its entries: a rename in it) to the disk."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)

# Settings added to the schema after runs were kept, with their defaults: at the default
# such a setting is what the older run did, so it leaves the fingerprint as it was (an
# older case.yaml lacks the key; the same case rendered today writes it).
ADDED_SETTINGS = {("fluid", "les_model"): "kEqn", ("fluid", "precursor"): None,
                  ("particles.placement", "settle_quantile"): 1.0}


def _section(case: dict, dotted: str) -> dict:
    """The mapping at a dotted section of a case ({} where it is not there)."""
    for part in dotted.split("."):
        case = case.get(part) or {}
    return case


def setup_fingerprint(run_dir: Path, extendable=()) -> str:
    """sha256 of what a resumed run must share with its checkpoint: case.yaml without
    coupling.end_time and output (a run may be extended, its records thinned), nor the
    name of its coupling scheme (the keys it set are there, and they are the physics),
    nor the later settings of ADDED_SETTINGS at their defaults, nor the (section, key)
    settings `extendable` (the spin-up's durations), and the settled bed dem/bed.data."""
    run_dir = Path(run_dir)
    case = yaml.safe_load((run_dir / "case.yaml").read_text())
    case.pop("output", None)
    for section, key in (("coupling", "end_time"), ("coupling", "scheme"), *extendable):
        case.get(section, {}).pop(key, None)
    for (section, key), default in ADDED_SETTINGS.items():
        if _section(case, section).get(key, default) == default:
            _section(case, section).pop(key, None)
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
    def __init__(self, folder: Path, keep: int = 2, on_prune=None, setup: str | None = None,
                 fluid: Path | None = None):
        """on_prune(fluid_time): called for each checkpoint dropped (its fluid fields go);
        setup: the run's setup fingerprint, recorded in each checkpoint; fluid: the
        OpenFOAM case whose time folders are part of each checkpoint."""
        self.folder, self.keep, self.on_prune, self.setup = Path(folder), keep, on_prune, setup
        self.fluid = None if fluid is None else Path(fluid)
        self._intact = None              # the folder `choose` found whole
        self.latest = self.folder / "latest"
        self.dem_file = self.latest / "dem.restart"   # what dem/restart.in reads

    def exists(self) -> bool:
        return (self.latest / "manifest.json").exists()

    def save(self, k: int, fluid_time: float, dem, coupler, records: dict, pending=None) -> None:
        """pending: the fields deposited for the fluid's next step, when the loop has
        them already (the pipelined one), kept as fields_*."""
        tmp = self._begin(k)
        # write_restart wraps atoms into the box and rebuilds the ghost atoms, but not the
        # neighbour lists that index them: the next `run N pre no` would pair wrong atoms
        # (measured on a Case 1 bed: 4e-3 m/s in the next interval). `run 0` rebuilds
        # them (and recomputes the forces); the force arrays of the last step, which the
        # next advance's first half-kick uses, are then put back, as a resume puts them
        # back. What remains is the neighbour order's round-off (1e-4 m/s in a frictional
        # bed, where it flips stick and slip; 0 in a dilute cloud).
        arrays = dem.force_arrays()
        dem.command(f"write_restart {tmp / 'dem.restart'}")
        dem.command("run 0 post no")
        if arrays is not None:
            dem.restore_force_arrays(arrays)
        meta = {"k": k, "fluid_time": fluid_time, "dem_step": int(dem.state().step), "records": records,
                **coupler.books.saved()}
        kept = {f"fields_{name}": np.asarray(getattr(pending, name))
                for name in pending.SAVED} if pending is not None else {}
        np.savez(tmp / "state.npz", eps_s=coupler.eps_s, meta=json.dumps(meta), **coupler.last.saved(),
                 **({} if arrays is None else {f"dem_{k}": v for k, v in arrays.items()}), **kept)
        self._commit(tmp, meta)

    def save_state(self, k: int, fluid_time: float, meta: dict, **arrays) -> None:
        """A checkpoint of the fluid alone (the spin-up's): OpenFOAM's fields of
        fluid_time, written already, and state.npz with `meta` and `arrays`; load()
        returns them as a coupled checkpoint's."""
        tmp = self._begin(k)
        meta = {"k": k, "fluid_time": fluid_time, **meta}
        np.savez(tmp / "state.npz", meta=json.dumps(meta), **arrays)
        self._commit(tmp, meta)

    def _begin(self, k: int) -> Path:
        """The empty folder checkpoint k is written in before it is complete."""
        self.folder.mkdir(parents=True, exist_ok=True)
        tmp = self.folder / f"k{k}.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir()
        return tmp

    def _commit(self, tmp: Path, meta: dict) -> None:
        """Make the written folder tmp checkpoint meta["k"]: flushed to the disk with its
        manifest, renamed into place, `latest` pointed at it, the oldest pruned."""
        final = self.folder / f"k{meta['k']}"
        files = sorted(tmp.iterdir())
        for f in files + self._fluid_files(meta["fluid_time"]):
            _fsync(f)
        manifest = {**{x: meta[x] for x in ("k", "dem_step", "fluid_time") if x in meta},
                    "files": {f.name: f.stat().st_size for f in files},
                    "sha256": {f.name: _sha256(f) for f in files}, "setup": self.setup}
        with open(tmp / "manifest.json", "w") as fh:
            json.dump(manifest, fh)
            fh.flush()
            os.fsync(fh.fileno())
        _fsync(tmp)
        shutil.rmtree(final, ignore_errors=True)
        os.replace(tmp, final)
        self._point_latest_at(final)
        for old in self.saved()[self.keep:]:
            if self.on_prune and self.damage(old, check_sums=False) is None:   # a damaged one's may be gone
                self.on_prune(json.loads((old / "manifest.json").read_text())["fluid_time"])
            shutil.rmtree(old, ignore_errors=True)

    def _fluid_files(self, t: float) -> list[Path]:
        """The files of OpenFOAM's time folders of t (one per processor when parallel)."""
        if self.fluid is None or not t:
            return []
        roots = [self.fluid, *sorted(self.fluid.glob("processor*"))]
        return [f for root in roots for d in written_at(root, t) for f in d.rglob("*") if f.is_file()]

    def _point_latest_at(self, folder: Path) -> None:
        link = self.folder / "latest.tmp"
        link.unlink(missing_ok=True)
        link.symlink_to(folder.name)
        os.replace(link, self.latest)          # the one atomic step that makes it current
        _fsync(self.folder)

    def found(self) -> bool:
        """Whether any checkpoint is here, whole or not (`exists` asks for a readable latest)."""
        return self.latest.is_symlink() or bool(self.saved())

    def saved(self) -> list[Path]:
        """The checkpoint folders, newest first."""
        return sorted(self.folder.glob("k*[0-9]"), key=lambda d: -int(d.name[1:])) if self.folder.is_dir() else []

    def damage(self, folder: Path, check_sums: bool = True) -> str | None:
        """What is wrong with checkpoint `folder` (None: it is whole). Checkpoints from
        before checksums were kept are checked by size and state.npz's own CRCs;
        check_sums=False: by size alone (the files are not read)."""
        try:
            manifest = json.loads((folder / "manifest.json").read_text())
            k, files, sums = manifest["k"], manifest["files"], manifest.get("sha256")
        except FileNotFoundError:
            return "manifest.json is missing"
        except (ValueError, KeyError, TypeError):
            return "manifest.json is not a checkpoint's manifest"
        if folder.name != f"k{k}":
            return f"its manifest is of exchange {k}'s checkpoint"
        for name, size in files.items():
            f = folder / name
            if not f.is_file():
                return f"{name} is missing"
            if f.stat().st_size != size:
                return f"{name} has {f.stat().st_size} bytes, its manifest {size}"
            if check_sums and sums is not None and _sha256(f) != sums.get(name):
                return f"{name} does not match its checksum"
        if check_sums and sums is None and "state.npz" in files:
            import zipfile
            try:
                with zipfile.ZipFile(folder / "state.npz") as z:
                    bad = z.testzip()
            except zipfile.BadZipFile:
                bad = "state.npz"
            if bad:
                return f"state.npz is damaged ({bad})"
        if self.fluid is not None and manifest["fluid_time"]:
            root = self.fluid / "processor0" if (self.fluid / "processor0").is_dir() else self.fluid
            if not written_at(root, manifest["fluid_time"]):
                return f"OpenFOAM's fields of t = {manifest['fluid_time']!r} s are gone from {root}"
        return None

    def choose(self, say=print) -> bool:
        """Make `latest` the newest intact checkpoint, saying in one line which damaged
        ones it passes over; False if there is none at all, NoIntactCheckpoint if none is
        whole (nothing is deleted either way)."""
        saved = self.saved()
        if not saved:
            return False
        current = self.latest.resolve() if self.latest.is_symlink() else None
        faults = []
        for folder in saved:
            fault = self.damage(folder)
            if fault is None:
                break
            faults.append(f"exchange {folder.name[1:]}: {fault}")
        else:
            raise NoIntactCheckpoint(f"no intact checkpoint in {self.folder} ({'; '.join(faults)}); nothing was "
                                     "deleted: rerun with --fresh to start over (it keeps none of them)")
        if faults:
            say(f"checkpoint damaged ({'; '.join(faults)}): resuming from the one at exchange "
                f"{folder.name[1:]} instead (the damaged one is left in {self.folder})")
        if current != folder.resolve():
            self._point_latest_at(folder)
        self._intact = folder.resolve()
        return True

    def of_this_setup(self) -> bool:
        """Whether the latest checkpoint continues this setup (one that records none, from
        before setups were recorded, is not taken for it: it is set aside, not lost)."""
        recorded = json.loads((self.latest / "manifest.json").read_text()).get("setup")
        return self.setup is None or recorded == self.setup

    def load(self) -> dict:
        fault = None if self._intact == self.latest.resolve() else self.damage(self.latest.resolve())
        if fault:
            raise SolverError(f"checkpoint {self.latest.resolve()} is damaged ({fault}); "
                              "rerun to resume from the one before, or with --fresh to start over")
        with np.load(self.latest / "state.npz") as z:
            state = {key: z[key] for key in z.files if key != "meta"}
            state["meta"] = json.loads(str(z["meta"]))
        return state
