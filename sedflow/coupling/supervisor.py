"""The supervisor of a coupled run: `run_case` checks the case, locks the run folder,
starts the exchange loop (sedflow.coupling.loop) as a child process the way its DEM
transport launches it, watches its heartbeat, and when anything ends it stops what is
left and says which solver failed, with its log.

The loop runs in a child because libliggghts ends its host process on any LIGGGHTS
error: the parent is the one that survives to report it. The solvers live in the
child's process group.
"""
from __future__ import annotations

import fcntl
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from sedflow.config import check_machine, load_case
from sedflow.coupling.dem import DEMError, transport_class
from sedflow.coupling.exchange import SolverError
from sedflow.coupling.failure import ENV as failure_env, die_with_parent, reserve, reserve_file
from sedflow.coupling.fluid import remove_exchange_dir
from sedflow.coupling.storage import StorageError, short_of_space

__all__ = ["run_case", "check_ranks", "Heartbeat"]


class Heartbeat:
    """The coupling child's sign of life for its supervisor: output/heartbeat, touched at
    most once a second, holding how long the child may go quiet (seconds)."""

    def __init__(self, path: Path):
        self.path, self.last = path, 0.0

    def beat(self, allowance: float, force: bool = False) -> None:
        now = time.monotonic()
        if force or now - self.last >= 1.0:
            self.path.write_text(f"{allowance:.0f}\n")
            self.last = now

    @staticmethod
    def startup_allowance(timeout: float) -> float:
        """How long the child may be quiet while it starts the solvers and inserts grains."""
        return 3 * timeout + 60

    @staticmethod
    def stale(path: Path) -> float | None:
        """Seconds past the allowance if the beat is overdue, else None."""
        try:
            allowance = float(path.read_text())
            late = time.time() - path.stat().st_mtime - allowance
        except (FileNotFoundError, ValueError):
            return None
        return late if late > 0 else None


def _exit_on_sigterm(signum, frame):
    raise SystemExit(128 + signum)


def _lock(path: Path):
    """An exclusive lock on the run folder, held by whoever has the returned file open."""
    fh = open(path, "a+")
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        fh.seek(0)
        owner = fh.read().strip() or "?"
        fh.close()
        raise SolverError(f"{path.parent.parent} is in use by another sedflow run (pid {owner}); "
                          "wait for it to end or stop it first") from None
    fh.seek(0)
    fh.truncate()
    fh.write(str(os.getpid()))
    fh.flush()
    return fh


def check_ranks(cfg) -> None:
    """Before any solver starts: the ranks fit the cores this process may use (SLURM and
    taskset restrict them) and mpirun is there. The two solvers take turns, so each
    alone must fit."""
    cores = len(os.sched_getaffinity(0))
    for key, n in (("dem.ranks", cfg.dem.ranks), ("fluid.ranks", cfg.fluid.ranks)):
        if n > cores:
            raise SolverError(f"{key}: {n} ranks but this job has {cores} cores; lower {key} "
                              f"or run it where {n} cores are allocated (the SLURM profile asks for them)")
    if max(cfg.dem.ranks, cfg.fluid.ranks) > 1 and shutil.which("mpirun") is None:
        raise SolverError("mpirun not found: ranks > 1 need OpenMPI (apt-get install openmpi-bin) "
                          "or dem.ranks = fluid.ranks = 1")


def run_case(run_dir: Path, transport: str | None = None, fresh: bool = False) -> dict:
    """Run the coupled simulation of a rendered run folder; returns the timing summary."""
    run_dir = Path(run_dir).resolve()
    cfg = load_case(run_dir / "case.yaml")      # bad input stops here, before any solver
    check_ranks(cfg)
    check_machine(cfg)
    out = run_dir / "output"
    out.mkdir(exist_ok=True)
    lock = _lock(out / "run.lock")              # before anything of a live run is touched
    failure = out / "failure.json"
    failure.unlink(missing_ok=True)
    reserve_file(failure)           # room for the child's report when the disk fills
    cmd = [sys.executable, "-m", "sedflow.coupling.loop", str(run_dir)]
    cmd += (["--transport", transport] if transport else []) + (["--fresh"] if fresh else [])
    # One BLAS thread: the loop alternates with the solvers, and an idle OpenBLAS worker
    # spinning beside it (measured 30-40 % of a core) slows the solvers of this run and
    # of the run next to it. A user's own setting wins.
    env = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", **os.environ,
           failure_env: str(failure)}
    cmd, env = transport_class(transport or cfg.dem.transport).launch(cmd, env, cfg.dem.ranks)
    # the child holds the lock too: it outlives a killed parent until it is stopped
    # SIGTERM (Snakemake, SLURM, kill) ends the run through the cleanup below
    previous = signal.signal(signal.SIGTERM, _exit_on_sigterm)
    with lock:
        # the start-up allowance the child gives itself, written here: a child stopped
        # before its first beat is then ended as well, not waited for without end
        beat = out / "heartbeat"
        Heartbeat(beat).beat(Heartbeat.startup_allowance(cfg.coupling.timeout), force=True)
        child = subprocess.Popen(cmd, start_new_session=True, env=env, pass_fds=(lock.fileno(),),
                                 preexec_fn=die_with_parent)
        try:
            rc = _supervise(child, beat, failure, cfg.name)
        finally:
            try:
                os.killpg(child.pid, signal.SIGKILL)   # whatever of the run is left
            except ProcessLookupError:
                pass
            remove_exchange_dir(run_dir / "fluid" / "exchange")
            signal.signal(signal.SIGTERM, previous)
    Path(reserve(failure)).unlink(missing_ok=True)
    if rc == 0:
        return json.loads((out / "timing.json").read_text())
    f = _reported(failure) or {}
    disk = f.get("type") != "StorageError" and short_of_space(run_dir)     # a solver that died of a full disk
    if disk:
        raise StorageError(disk)
    if f:
        raise {"DEMError": DEMError, "StorageError": StorageError}.get(f["type"], SolverError)(f["message"])
    log = run_dir / "dem" / "log.liggghts"
    errors = [l for l in log.read_text(errors="replace").splitlines() if "ERROR" in l] if log.exists() else []
    if errors:
        raise DEMError(f"LIGGGHTS stopped: {errors[-1].strip()}; log: {log}")
    raise SolverError(f"the coupling process of {cfg.name} died (exit {rc}); "
                      f"logs: {log}, {run_dir / 'fluid' / 'log.sedflowFoam'}")


def _reported(failure: Path) -> dict | None:
    """The child's report, if it wrote a whole one."""
    try:
        return json.loads(failure.read_text())
    except (OSError, ValueError):
        return None


def _supervise(child: subprocess.Popen, beat: Path, failure: Path, name: str) -> int:
    """Wait for the coupling child; a child that stops beating (stopped, or stuck where no
    solver timeout reaches) is ended and reported."""
    while True:
        try:
            return child.wait(timeout=5)
        except subprocess.TimeoutExpired:
            late = Heartbeat.stale(beat)
            if late is not None:
                run = beat.parent.parent
                failure.write_text(json.dumps({"type": "SolverError", "message": (
                    f"the coupling process of {name} stopped answering (its heartbeat is {late:.0f} s "
                    f"overdue); it was ended. Logs: {run / 'dem' / 'log.liggghts'}, "
                    f"{run / 'fluid' / 'log.sedflowFoam'}")}))
                return -9
