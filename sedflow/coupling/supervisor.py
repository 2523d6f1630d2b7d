"""The supervisor of a coupled run: `run_case` checks the case, locks the run folder,
starts the exchange loop (sedflow.coupling.loop) as a child process the way its DEM
transport launches it, watches its heartbeat, and when anything ends it stops what is
left and says which solver failed, with its log (or that the disk is full). Asked to
stop (SIGUSR1, SIGTERM, or its SLURM job's time limit near: StopOnRequest) it has the
child checkpoint at its next exchange and raises RunStopped (exit status 75).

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

__all__ = ["run_case", "check_ranks", "lock_run", "Heartbeat", "RunStopped", "StopOnRequest", "EXIT_STOPPED",
           "stop_deadline"]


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


EXIT_STOPPED = 75          # the loop's: stopped on request at an exchange, its checkpoint written
STOP_GRACE = 300.0        # s a stop request may take (the exchange under way, then its checkpoint)
STOP_FILE = "stop.request"  # in output/: a stop asked before the child's loop took signals


class RunStopped(SolverError):
    """The run stopped on request (a signal, the job's time limit) with a checkpoint:
    `sedflow run` again goes on from it (Snakemake's retries do, on SLURM)."""
    exit_status = EXIT_STOPPED


def slurm_seconds(text: str) -> float | None:
    """squeue's time ([D-]HH:MM:SS, MM:SS) in seconds; None for UNLIMITED, NOT_SET, ..."""
    days, _, hms = text.strip().rpartition("-")
    try:
        parts = [int(x) for x in hms.split(":")]
        return float(int(days or 0) * 86400 + sum(v * 60 ** i for i, v in enumerate(reversed(parts))))
    except ValueError:
        return None


def job_time_left(env=os.environ) -> float | None:
    """Seconds to the SLURM job's time limit, None outside a job or without a limit."""
    job = env.get("SLURM_JOB_ID")
    if not job:
        return None
    try:
        out = subprocess.run(["squeue", "-h", "-j", job, "-o", "%L"], capture_output=True, text=True, timeout=30,
                             env=dict(env))
    except (OSError, subprocess.TimeoutExpired):
        return None
    return slurm_seconds(out.stdout) if out.returncode == 0 and out.stdout.strip() else None


def stop_deadline(env=os.environ) -> float | None:
    """When (time.monotonic) a run inside a SLURM job stops to checkpoint: the job's time
    limit less SEDFLOW_STOP_MARGIN s (default 600 s, or a quarter of the time left if that
    is less); None outside a job or without a limit."""
    left = job_time_left(env)
    if left is None:
        return None
    margin = float(env.get("SEDFLOW_STOP_MARGIN", min(600.0, 0.25 * left) if left else 600.0))
    return time.monotonic() + max(0.0, left - margin)


class StopOnRequest:
    """SIGUSR1 or SIGTERM to `sedflow run`, or the SLURM job's time limit near (the
    margin SEDFLOW_STOP_MARGIN s before it, default 600 s or a quarter of the job's time
    if that is less): the coupling child is asked (SIGUSR1) to stop at its next exchange
    with a checkpoint, and exits EXIT_STOPPED. The time limit is read from SLURM, not
    waited for as a signal: a job's signals reach every process of its step, Snakemake
    and the shell around `sedflow run` too, which they end. A second SIGTERM, or a child
    that has not stopped STOP_GRACE s after it was asked, ends the run at once."""

    def __init__(self, file: Path | None = None, env=os.environ):
        """file: the stop request the child looks for when its loop begins."""
        self.file = file
        self.deadline = stop_deadline(env)
        self.child, self.asked, self.why = None, None, None

    def handle(self, signum, frame) -> None:
        if self.asked is not None and signum == signal.SIGTERM:
            raise SystemExit(128 + signum)     # asked twice: now
        self.ask(signal.Signals(signum).name)

    def ask(self, why: str) -> None:
        """Once: the file first (a child still starting, with the signal ignored, finds
        it when its loop begins), then the signal."""
        if self.asked is None and self.child is not None:
            self.asked, self.why = time.monotonic(), why
            try:
                self.file.touch()
            except OSError:
                pass                # a full disk: the signal alone
            try:
                os.kill(self.child.pid, signal.SIGUSR1)
            except ProcessLookupError:
                pass
        elif self.child is None:
            self.why = why          # asked before the child is there: at its start

    def poll(self) -> bool:
        """Ask when the deadline is past; True once the child overran its grace."""
        if self.deadline is not None and time.monotonic() >= self.deadline:
            self.ask("the SLURM job's time limit")
        return self.asked is not None and time.monotonic() - self.asked > STOP_GRACE


def _child_setup() -> None:
    """In the coupling child before it starts: dies with its parent; SIGUSR1 and SIGTERM
    ignored until its loop takes them (the solvers it starts inherit them ignored, so a
    stop request sent to the whole job does not end them before their checkpoint)."""
    die_with_parent()
    for sig in (signal.SIGUSR1, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)


def lock_run(path: Path):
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
    lock = lock_run(out / "run.lock")              # before anything of a live run is touched
    failure = out / "failure.json"
    failure.unlink(missing_ok=True)
    reserve_file(failure)           # room for the child's report when the disk fills
    cmd = [sys.executable, "-m", "sedflow.coupling.loop", str(run_dir)]
    cmd += (["--transport", transport] if transport else []) + (["--fresh"] if fresh else [])
    # the child inherits one BLAS thread from sedflow/__init__.py (a user's setting wins)
    env = {**os.environ, failure_env: str(failure)}
    cmd, env = transport_class(transport or cfg.dem.transport).launch(cmd, env, cfg.dem.ranks)
    # the child holds the lock too: it outlives a killed parent until it is stopped.
    # SIGTERM (Snakemake, SLURM, kill) or SIGUSR1 stops the run at its next exchange with
    # a checkpoint; a second SIGTERM ends it through the cleanup below
    stop = StopOnRequest(out / STOP_FILE)
    (out / STOP_FILE).unlink(missing_ok=True)
    previous = {sig: signal.signal(sig, stop.handle) for sig in (signal.SIGTERM, signal.SIGUSR1)}
    with lock:
        # the start-up allowance the child gives itself, written here: a child stopped
        # before its first beat is then ended as well, not waited for without end
        beat = out / "heartbeat"
        Heartbeat(beat).beat(Heartbeat.startup_allowance(cfg.coupling.timeout), force=True)
        child = subprocess.Popen(cmd, start_new_session=True, env=env, pass_fds=(lock.fileno(),),
                                 preexec_fn=_child_setup)
        stop.child = child
        if stop.why is not None:                # a signal before the child was there
            stop.ask(stop.why)
        try:
            rc = _supervise(child, beat, failure, cfg.name, stop)
        finally:
            _end_group(child)                          # whatever of the run is left
            remove_exchange_dir(run_dir / "fluid" / "exchange")
            for sig, handler in previous.items():
                signal.signal(sig, handler)
    Path(reserve(failure)).unlink(missing_ok=True)
    (out / STOP_FILE).unlink(missing_ok=True)
    if rc == 0:
        return json.loads((out / "timing.json").read_text())
    f = _reported(failure) or {}
    if rc == EXIT_STOPPED and f.get("type") == "Stopped":
        failure.unlink()                        # not a failure: the run goes on when run again
        raise RunStopped(f"{f['message']} (asked by {stop.why})")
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


def _end_group(child: subprocess.Popen, grace: float = 30.0) -> None:
    """SIGKILL the run's process group (the child and its solvers) and wait, up to grace
    seconds, until none of it is left: a SIGKILLed process goes when the kernel next runs
    it, which on a loaded machine is not at once, and a run that has returned should leave
    no solver behind holding its files."""
    try:
        os.killpg(child.pid, signal.SIGKILL)
    except ProcessLookupError:
        return
    deadline = time.monotonic() + grace
    try:
        child.wait(timeout=grace)                  # reaped, so the group can empty
    except subprocess.TimeoutExpired:
        return
    while time.monotonic() < deadline:
        try:
            os.killpg(child.pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)


def _supervise(child: subprocess.Popen, beat: Path, failure: Path, name: str, stop: StopOnRequest) -> int:
    """Wait for the coupling child; a child that stops beating (stopped, or stuck where no
    solver timeout reaches), or that was asked to stop and has not, is ended and reported."""
    while True:
        try:
            return child.wait(timeout=5)
        except subprocess.TimeoutExpired:
            if stop.poll():
                failure.write_text(json.dumps({"type": "SolverError", "message": (
                    f"the coupling process of {name} did not stop within {STOP_GRACE:.0f} s of being asked "
                    f"({stop.why}); it was ended: `sedflow run` goes on from its last checkpoint")}))
                return -9
            late = Heartbeat.stale(beat)
            if late is not None:
                run = beat.parent.parent
                failure.write_text(json.dumps({"type": "SolverError", "message": (
                    f"the coupling process of {name} stopped answering (its heartbeat is {late:.0f} s "
                    f"overdue); it was ended. Logs: {run / 'dem' / 'log.liggghts'}, "
                    f"{run / 'fluid' / 'log.sedflowFoam'}")}))
                return -9
