"""`sedflow keep RUN DEST`: a run folder reduced to what continues it on any machine.

A long run (a dune forming over 1000 H/ub) outlives a working session and the machine it
started on. DEST gets the run's latest intact checkpoint and nothing it can do without:
case.yaml and metadata.json, the settled bed and LIGGGHTS' inputs (dem/, not its logs),
the OpenFOAM case (system/, constant/, the initial fields and the checkpoint's time
folder), and the small records a long run's analysis reads (bed.h5, fluid.h5 and the
spin-up's). The grains' record particles.h5 is left out (0.7 MB a record at 7,500 grains;
the bed record holds the bed's history): a run continued from DEST starts a new one at
its checkpoint. `sedflow run DEST` (or a copy of it) goes on exactly where RUN's
checkpoint was (tests/test_resume_elsewhere.py); `sedflow run RUN --from-kept DEST` takes
DEST's checkpoint into a run folder rendered on another machine (`adopt`). A live run is
not kept (its records are being written): keep it once it has stopped (SIGTERM to its
`sedflow run`, which checkpoints first, or its end). DEST is written beside itself and
renamed into place, so an interrupted keep leaves the previous one whole.

A run still in its spin-up (the flow over the frozen bed before the grains are let go) is
kept the same way from the spin-up's checkpoint, or, once the spin-up has ended, with the
spun-up flow in fluid/0 and no checkpoint: a copy of DEST goes on with `sedflow spinup`
(where it had not ended) and then `sedflow run`. A run folder rendered elsewhere takes each
stage in with `--from-kept DEST`: `sedflow settle` the kept bed (`adopt_bed`: no settling),
`sedflow spinup` the kept spin-up (`adopt_spinup`), `sedflow run` the coupled checkpoint
(`adopt`); the Snakemake rules pass it where docs/validation/<case>/run exists.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

from sedflow.coupling.checkpoint import Checkpoint, setup_fingerprint, supersede
from sedflow.coupling.exchange import SolverError
from sedflow.coupling.fluid import written_at
from sedflow.coupling.layout import BED, FLUID, OUTPUT, SPINUP_CHECKPOINT, SPINUP_FLUID
from sedflow.coupling.supervisor import lock_run

__all__ = ["KEPT_RECORDS", "adopt", "adopt_bed", "adopt_spinup", "keep"]

# the records a kept folder carries (small); particles.h5 is not among them
KEPT_RECORDS = (BED.file, FLUID.file, SPINUP_FLUID.file, "spinup.json")   # not timing.json: it marks a run ended


def _size(folder: Path) -> int:
    return sum(f.stat().st_size for f in folder.rglob("*") if f.is_file() and not f.is_symlink())


def keep(run_dir: Path, dest: Path) -> dict:
    """Copy what continues run_dir from its latest intact checkpoint into dest (replaced);
    returns the checkpoint's exchange and simulated time, and dest's size in bytes."""
    run_dir, dest = Path(run_dir), Path(dest)
    with lock_run(run_dir / OUTPUT / "run.lock"):   # not while a run writes its records
        return _copy(run_dir, dest)


def _stage(run_dir: Path) -> tuple[str, Path | None]:
    """How far run_dir has got: ("coupled", its latest intact checkpoint), ("spin-up", the
    spin-up's), or ("spun up", None: the spin-up has ended, fluid/0 holds its flow, and the
    coupled run has no checkpoint yet)."""
    say = lambda line: print(f"[keep] {line}", flush=True)     # noqa: E731
    for stage, folder in (("coupled", "checkpoint"), ("spin-up", SPINUP_CHECKPOINT)):
        ckpt = Checkpoint(run_dir / OUTPUT / folder, fluid=run_dir / "fluid")
        if ckpt.found() and ckpt.choose(say=say):
            return stage, ckpt.latest.resolve()
    if (run_dir / OUTPUT / "spinup.json").exists():
        return "spun up", None
    raise SolverError(f"{run_dir} has no checkpoint to keep (output.checkpoint_interval is 0, or the run "
                      "has not reached its first one)")


def _copy(run_dir: Path, dest: Path) -> dict:
    stage, chosen = _stage(run_dir)
    meta = json.loads((chosen / "manifest.json").read_text()) if chosen else {"k": 0, "fluid_time": 0}
    fluid = run_dir / "fluid"
    if any(fluid.glob("processor*")):
        raise SolverError(f"{run_dir}: keep copies a run whose fluid runs on one rank; this one is decomposed "
                          "(fluid.ranks > 1): copy the whole run folder instead")
    tmp = dest.with_name(dest.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    (tmp / OUTPUT).mkdir(parents=True)
    for name in ("case.yaml", "metadata.json"):
        shutil.copy2(run_dir / name, tmp / name)
    # not the carved bed before it settled again (reshape.in's input, 6 MB at 70,000 grains)
    shutil.copytree(run_dir / "dem", tmp / "dem", ignore=shutil.ignore_patterns("log.*", "*.dump", "carved.data"))
    (tmp / "fluid").mkdir()
    for item in ("system", "constant", "0", "fluid.foam"):
        src = fluid / item
        if src.is_dir():
            shutil.copytree(src, tmp / "fluid" / item)
        elif src.exists():
            shutil.copy2(src, tmp / "fluid" / item)
    for folder in written_at(fluid, meta["fluid_time"]) if meta["fluid_time"] else ():
        shutil.copytree(folder, tmp / "fluid" / folder.name)
    if chosen:
        shutil.copytree(chosen, tmp / OUTPUT / chosen.parent.name / chosen.name)
        (tmp / OUTPUT / chosen.parent.name / "latest").symlink_to(chosen.name)
    for name in KEPT_RECORDS:
        if (run_dir / OUTPUT / name).exists():
            shutil.copy2(run_dir / OUTPUT / name, tmp / OUTPUT / name)
    shutil.rmtree(dest, ignore_errors=True)
    tmp.rename(dest)
    return {"stage": stage, "exchange": meta["k"], "fluid_time": meta["fluid_time"], "bytes": _size(dest)}


def _exchange(folder: Path, checkpoints: str = "checkpoint") -> int:
    """The exchange of the latest intact checkpoint of a run folder (of its coupled run, or
    in output/<checkpoints>), -1 where it has none."""
    ckpt = Checkpoint(folder / OUTPUT / checkpoints, fluid=folder / "fluid")
    try:
        found = ckpt.choose(say=lambda line: print(f"[keep] {folder}: {line}", flush=True))
    except SolverError:
        return -1
    return json.loads((ckpt.latest / "manifest.json").read_text())["k"] if found else -1


def adopt(kept: Path, run_dir: Path) -> int | None:
    """Continue the rendered run folder run_dir from the kept folder `kept` (`keep`'s
    DEST) where that has got further than run_dir's own checkpoints: run_dir's output
    is set aside (output/superseded/), the kept bed, checkpoint, fluid fields and records
    are copied in, and the next `sedflow run` resumes from them. Returns the exchange
    taken, or None (nothing kept, or run_dir is as far). The kept bed replaces run_dir's
    (it is the run's); a kept run of another setup (case.yaml apart from its duration and
    output) is refused: its grains would continue under other settings."""
    kept, run_dir = Path(kept), Path(run_dir)
    k = _exchange(kept) if kept.is_dir() else -1
    if k < 0 or _exchange(run_dir) >= k:
        return None
    _same_setup(kept, run_dir)
    (run_dir / OUTPUT).mkdir(parents=True, exist_ok=True)
    with lock_run(run_dir / OUTPUT / "run.lock"):
        if any(p.name not in ("run.lock", "superseded") for p in (run_dir / OUTPUT).iterdir()):
            supersede(run_dir)
    _copy_bed(kept, run_dir)
    _copy_fields(kept, run_dir)
    shutil.copytree(kept / OUTPUT, run_dir / OUTPUT, symlinks=True, dirs_exist_ok=True)
    return k


def _same_setup(kept: Path, run_dir: Path) -> None:
    """Refuse a kept run of another setup than run_dir's: its grains or its flow would go on
    under other settings."""
    if _case_fingerprint(kept, run_dir) != setup_fingerprint(kept):
        raise SolverError(f"{kept} is a run of another setup than {run_dir} (their case.yaml differ beyond "
                          "the duration and output): render the run folder from the same catalogue entry, or "
                          "leave --from-kept out to start this one afresh")


def _copy_bed(kept: Path, run_dir: Path) -> None:
    (run_dir / "dem").mkdir(exist_ok=True)
    for name in ("bed.data", "bed.json"):
        if (kept / "dem" / name).exists():
            shutil.copy2(kept / "dem" / name, run_dir / "dem" / name)


def _copy_fields(kept: Path, run_dir: Path) -> None:
    """The kept checkpoint's OpenFOAM time folder (the only one a kept folder has)."""
    for folder in (p for p in (kept / "fluid").iterdir() if p.is_dir() and p.name not in ("0", "system", "constant")):
        shutil.rmtree(run_dir / "fluid" / folder.name, ignore_errors=True)
        shutil.copytree(folder, run_dir / "fluid" / folder.name)


def adopt_bed(kept: Path, run_dir: Path) -> dict | None:
    """The kept run's settled bed for run_dir (`sedflow settle --from-kept`): the bed the
    kept run goes on with, so settling again would only be replaced; its bed.json, or None
    where nothing is kept."""
    kept, run_dir = Path(kept), Path(run_dir)
    if not (kept / "dem" / "bed.data").exists():
        return None
    _same_setup(kept, run_dir)
    _copy_bed(kept, run_dir)
    return json.loads((run_dir / "dem" / "bed.json").read_text())


def adopt_spinup(kept: Path, run_dir: Path) -> str | None:
    """Continue run_dir's spin-up from a kept run (`sedflow spinup --from-kept`): from the
    kept spin-up's checkpoint where it is further than run_dir's own ("spin-up": the
    spin-up goes on from it), or, where the kept run's spin-up has ended ("spun up"; a
    kept coupled run has too), its spun-up flow fluid/0 and spinup.json (nothing is left to
    spin up). Returns the stage taken, or None (nothing kept, or run_dir is as far)."""
    kept, run_dir = Path(kept), Path(run_dir)
    try:
        stage = _stage(kept)[0] if kept.is_dir() else None
    except SolverError:
        return None
    if stage is None or (run_dir / OUTPUT / "spinup.json").exists():
        return None
    stage = "spun up" if stage == "coupled" else stage
    if stage == "spin-up" and _exchange(run_dir, SPINUP_CHECKPOINT) >= _exchange(kept, SPINUP_CHECKPOINT):
        return None
    _same_setup(kept, run_dir)
    _copy_bed(kept, run_dir)
    (run_dir / OUTPUT).mkdir(parents=True, exist_ok=True)
    if stage == "spin-up":
        shutil.rmtree(run_dir / OUTPUT / SPINUP_CHECKPOINT, ignore_errors=True)
        shutil.copytree(kept / OUTPUT / SPINUP_CHECKPOINT, run_dir / OUTPUT / SPINUP_CHECKPOINT, symlinks=True)
        _copy_fields(kept, run_dir)
    else:
        shutil.copytree(kept / "fluid" / "0", run_dir / "fluid" / "0", dirs_exist_ok=True)
    for name in ("spinup.json", SPINUP_FLUID.file) if stage == "spun up" else (SPINUP_FLUID.file,):
        if (kept / OUTPUT / name).exists():
            shutil.copy2(kept / OUTPUT / name, run_dir / OUTPUT / name)
    return stage


def _case_fingerprint(kept: Path, run_dir: Path) -> str:
    """The setup fingerprint of run_dir's case.yaml on the kept run's bed."""
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy2(run_dir / "case.yaml", Path(tmp) / "case.yaml")
        (Path(tmp) / "dem").mkdir()
        shutil.copy2(kept / "dem" / "bed.data", Path(tmp) / "dem" / "bed.data")
        return setup_fingerprint(Path(tmp))
