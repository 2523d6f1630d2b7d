"""A full disk or a folder that cannot be written, said in one line: the path, the space
the run needs, and that `sedflow run` goes on from the last checkpoint once it is fixed.

Every writer of a run (h5py, numpy, json, LIGGGHTS, OpenFOAM) fails its own way on a full
disk; the loop turns an OSError of the kinds below into StorageError's one line
(`explain`), and the supervisor says the same when a solver ended on a disk with less free
space than the run needs (`short_of_space`). Before a checkpoint is written the room for
it is checked (`ensure_room`): OpenFOAM may leave a truncated field on a full disk and go
on, a checkpoint holding it would not resume.
"""
from __future__ import annotations

import errno
import json
import math
import os
import shutil
import sys
from pathlib import Path

import yaml

from sedflow.coupling.exchange import SolverError

__all__ = ["StorageError", "ensure_room", "explain", "fault_errno", "quiet_storage_faults", "short_of_space",
           "space_needed"]

DISK_FULL = (errno.ENOSPC, errno.EDQUOT)
UNWRITABLE = (errno.EACCES, errno.EPERM, errno.EROFS)
MB = 1 << 20


class StorageError(SolverError):
    """The disk is full or a folder cannot be written."""


def fault_errno(e: OSError) -> int | None:
    """The errno of a storage fault, or None: h5py's OSErrors carry it in their text
    ("... errno = 28, error message = 'No space left on device' ...")."""
    if e.errno in DISK_FULL + UNWRITABLE:
        return e.errno
    text = str(e)
    for code in DISK_FULL + UNWRITABLE:
        if f"errno = {code}," in text or os.strerror(code) in text:
            return code
    return None


def files_bytes(paths) -> int:
    return sum(f.stat().st_size for p in paths for f in ([p] if p.is_file() else p.rglob("*")) if f.is_file())


def _existing(path: Path) -> Path:
    path = Path(path)
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def free_bytes(path: Path) -> int:
    return shutil.disk_usage(_existing(path)).free


def checkpoint_bytes(run_dir: Path) -> int:
    """The size of the run's latest checkpoint with its OpenFOAM fields; before the first,
    twice the initial fields (fluid/0, or each processor's), which a checkpoint writes again."""
    from sedflow.coupling.fluid import written_at
    run_dir = Path(run_dir)
    fluid, latest = run_dir / "fluid", run_dir / "output" / "checkpoint" / "latest"
    roots = [fluid, *sorted(fluid.glob("processor*"))]
    try:
        t = json.loads((latest / "manifest.json").read_text())["fluid_time"]
        return files_bytes([latest.resolve()]) + files_bytes(d for r in roots for d in written_at(r, t))
    except (OSError, ValueError, KeyError):     # the grains' files: about as large again
        return 2 * files_bytes(r / "0" for r in roots if (r / "0").is_dir())


def space_needed(run_dir: Path) -> int:
    """Bytes a run needs to reach its next checkpoint, about (at least 1 MB): one
    checkpoint and the records of one checkpoint interval, at the rate written so far."""
    run_dir = Path(run_dir)
    records = files_bytes(p for p in (run_dir / "output").glob("*.h5"))
    try:
        k = json.loads((run_dir / "output" / "checkpoint" / "latest" / "manifest.json").read_text())["k"]
        every = yaml.safe_load((run_dir / "case.yaml").read_text())["output"]["checkpoint_interval"]
        interval = records * every // max(k, 1)
    except (OSError, ValueError, KeyError, TypeError, yaml.YAMLError):
        interval = records            # before the first checkpoint: as much again
    return max(MB, checkpoint_bytes(run_dir) + interval)


def ensure_room(run_dir: Path, folder: Path) -> None:
    """Raise ENOSPC before a checkpoint is written where the disk has less room than one."""
    need = checkpoint_bytes(run_dir) * 5 // 4 + MB // 4      # a margin for what else is written
    free = free_bytes(folder)
    if free < need:
        raise OSError(errno.ENOSPC, f"{free / MB:.1f} MB free, a checkpoint needs {need / MB:.1f} MB", str(folder))


def _mb(n: int) -> int:
    return max(1, math.ceil(n / MB))


def explain(e: OSError, run_dir: Path) -> str | None:
    """The one line for a storage fault (None if `e` is not one)."""
    code = fault_errno(e)
    if code is None:
        return None
    run_dir = Path(run_dir)
    path = Path(e.filename) if e.filename else run_dir / "output"
    again = f"then run `sedflow run {run_dir}` again: it goes on from its last checkpoint"
    if code in DISK_FULL:
        need, free = space_needed(run_dir), free_bytes(path)
        where = f"; writing {path}" if e.filename else ""
        return (f"the disk at {_existing(path)} is full ({free / MB:.0f} MB free{where}): free at least "
                f"{_mb(need - free)} MB (a checkpoint and the records up to the next), {again}")
    return f"cannot write {path} ({os.strerror(code)}): make {_existing(path.parent)} writable, {again}"


def short_of_space(run_dir: Path) -> str | None:
    """The disk-full line if the run folder's disk has less free space than the run needs
    (a solver that died of a full disk says so its own way, or not at all)."""
    run_dir = Path(run_dir)
    need, free = space_needed(run_dir), free_bytes(run_dir / "output")
    if free >= need:
        return None
    return explain(OSError(errno.ENOSPC, os.strerror(errno.ENOSPC)), run_dir)


def quiet_storage_faults() -> None:
    """Drop the errors h5py can only print (freeing a dataset whose write failed on a full
    disk: "Exception ignored in ... __dealloc__" and its traceback, one per dataset,
    through both of Python's hooks): the run ends with its one line instead. Any other
    error goes to the hooks as before."""
    def quiet(exc) -> bool:
        return isinstance(exc, (OSError, RuntimeError)) and fault_errno(OSError(str(exc))) is not None
    unraisable, excepthook = sys.unraisablehook, sys.excepthook
    sys.unraisablehook = lambda u: None if quiet(u.exc_value) else unraisable(u)
    sys.excepthook = lambda kind, exc, tb: None if quiet(exc) else excepthook(kind, exc, tb)
