"""The OpenFOAM side: one persistent sedflowFoam process driven through exchange files."""
from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sedflow.coupling.exchange import LineChannel, SolverError, read_arrays, write_arrays
from sedflow.coupling.mesh import CouplingFields
from sedflow.foam import foam_env, solver_path
from sedflow.mpi import mpirun

__all__ = ["FluidSolver", "FluidState", "make_exchange_dir", "remove_exchange_dir", "remove_orphans",
           "set_start_time", "written_at", "written_times"]


@dataclass
class FluidState:
    time: float
    U: np.ndarray          # (n, 3)
    gradP: np.ndarray      # (n, 3) Pa/m
    vorticity: np.ndarray  # (n, 3)
    DUDt: np.ndarray       # (n, 3)
    drive: float = float("nan")   # meanVelocityForce's driving pressure gradient, m/s^2


def make_exchange_dir(xdir: Path) -> None:
    """The exchange folder, in memory (/dev/shm) where there is one: replacing a file
    there costs 0.1 ms against 0.4 ms on disk, once per exchange."""
    remove_exchange_dir(xdir)
    shm = Path("/dev/shm")
    if shm.is_dir() and os.access(shm, os.W_OK):
        remove_orphans(shm)
        d = Path(tempfile.mkdtemp(prefix="sedflow-", dir=shm))
        (d / "owner").write_text(str(os.getpid()))
        xdir.symlink_to(d)
    else:
        xdir.mkdir(parents=True)


def remove_orphans(shm: Path) -> list[Path]:
    """Exchange folders in shm whose owner process is gone (a run killed with SIGKILL
    cannot clean up after itself): removed, so memory does not fill over a week of runs."""
    gone = []
    for d in shm.glob("sedflow-*"):
        try:
            pid = int((d / "owner").read_text())
            os.kill(pid, 0)
            continue                      # its run is alive
        except ProcessLookupError:
            pass                          # the owner is dead
        except (FileNotFoundError, ValueError):
            if time.time() - d.stat().st_mtime < 86400:
                continue                  # half-made, or an older run's: a day's grace
        except PermissionError:
            continue                      # another user's
        shutil.rmtree(d, ignore_errors=True)
        gone.append(d)
    return gone


def remove_exchange_dir(xdir: Path) -> None:
    if xdir.is_symlink():
        shutil.rmtree(os.readlink(xdir), ignore_errors=True)
        xdir.unlink()
    elif xdir.exists():
        shutil.rmtree(xdir)


def written_times(case_dir: Path) -> list[Path]:
    """The time folders of an OpenFOAM case other than 0, in time order."""
    def t(p):
        try:
            return float(p.name)
        except ValueError:
            return None
    return sorted((p for p in Path(case_dir).iterdir() if p.is_dir() and t(p) not in (None, 0.0)), key=t)


def written_at(case_dir: Path, t: float) -> list[Path]:
    """The time folder of case_dir written at time t > 0 (its name may have more digits)."""
    return [d for d in written_times(case_dir) if abs(float(d.name) - t) <= 1e-9 * max(1.0, abs(t))]


def set_start_time(case_dir: Path, t: float) -> None:
    """Start OpenFOAM from the fields written at time t (a checkpoint).

    The solver reports t to 12 digits, but names its folders to as many as it needs to
    tell them apart (16 late in a run): OpenFOAM finds its start folder only by the
    name, so startTime is the name of the folder written at t."""
    import foamlib
    case_dir = Path(case_dir)
    if t:
        root = case_dir / "processor0" if (case_dir / "processor0").is_dir() else case_dir
        match = written_at(root, t)
        if not match:
            raise SolverError(f"no fields written at t = {t!r} s in {root} to start OpenFOAM from "
                              f"(the checkpoint's time folder is gone); start again with "
                              f"`sedflow run --fresh`")
        t = float(match[0].name)
    cd = foamlib.FoamFile(case_dir / "system" / "controlDict")
    cd["startFrom"] = "startTime"
    cd["startTime"] = t


class FluidSolver:
    """Starts sedflowFoam once; `step` hands it the coupling fields and returns its new state."""

    def __init__(self, case_dir: Path, log_path: Path, timeout: float = 600.0, ranks: int = 1):
        self.case_dir, self.ranks = Path(case_dir), ranks
        self.log_path = Path(log_path)
        self.timeout = self.configured_timeout = timeout
        self.xdir = self.case_dir / "exchange"
        self.compute_seconds = 0.0
        self.proc: subprocess.Popen | None = None

    def start(self) -> FluidState:
        make_exchange_dir(self.xdir)
        fifos = {}
        for name in ("py2foam", "foam2py"):
            p = self.xdir / f"{name}.fifo"
            if p.exists():
                p.unlink()
            os.mkfifo(p)
            # O_RDWR never blocks on a FIFO, so neither side depends on who opens first.
            fifos[name] = os.open(p, os.O_RDWR)
        self._to, self._from_fd = fifos["py2foam"], fifos["foam2py"]
        self._log = open(self.log_path, "w")
        self._log_tail = open(self.log_path, "rb")    # reads what the solver logged since
        self._drive = float("nan")                     # no driving gradient logged yet
        cmd = [str(solver_path()), "-case", str(self.case_dir)]
        if self.ranks > 1:
            # the master rank alone talks to the coupler; cell arrays are gathered in the
            # undecomposed order (cellProcAddressing), so nothing else changes here
            cmd = [*mpirun(self.ranks), *cmd, "-parallel"]
        self.proc = subprocess.Popen(cmd,
                                     stdin=subprocess.DEVNULL, stdout=self._log,
                                     stderr=subprocess.STDOUT, env=foam_env())
        self._from = LineChannel(self._from_fd, self.proc, "OpenFOAM (sedflowFoam)", self.log_path)
        words = self._expect("ready")
        C, V = read_arrays(self.xdir / "mesh.bin", [3, 1])
        self.centres, self.volumes = C, V
        return self._read_state(float(words[1]))

    @property
    def ncells(self) -> int:
        return self.volumes.size

    def step(self, k: int, f: CouplingFields) -> FluidState:
        self.submit(k, f)
        return self.collect(k)

    def submit(self, k: int, f: CouplingFields) -> None:
        """Hand the solver step k's fields and return at once: it computes meanwhile."""
        write_arrays(self.xdir / "to_fluid.bin", self.ncells, [f.eps_s, f.Us, f.Ksl, f.Fexp])
        self._send(f"step {k}")

    def collect(self, k: int) -> FluidState:
        """Wait for step k (submitted) to finish; its new state."""
        words = self._expect("done")
        if int(words[1]) != k:
            raise SolverError(f"OpenFOAM answered exchange {words[1]} to step {k}; log: {self.log_path}")
        self.compute_seconds = float(words[3])
        return self._read_state(float(words[2]))

    def checkpoint(self, drive: float = float("nan")) -> float:
        """Have the solver write its fields now, with the driving pressure gradient
        `drive` for meanVelocityForce to start from; returns their time."""
        self._send("write")     # a field write may take longer than a step: the set timeout
        t = float(self._expect("written", self.configured_timeout)[1])
        if drive == drive:      # not nan: there is a meanVelocityForce
            for d in self.time_dirs(t):
                (d / "uniform").mkdir(exist_ok=True)
                (d / "uniform" / "momentumSourceProperties").write_text(
                    "FoamFile { version 2.0; format ascii; class dictionary; "
                    "object momentumSourceProperties; }\n"
                    f"gradient {drive!r};\n")
        return t

    def time_dirs(self, t: float) -> list[Path]:
        """The folders of the fields written at time t (one per processor when parallel)."""
        roots = sorted(self.case_dir.glob("processor*")) if self.ranks > 1 else [self.case_dir]
        return [d for root in roots for d in written_at(root, t)]

    def remove_fields(self, t: float, write_interval: float) -> None:
        """Drop the fields of a pruned checkpoint at time t, unless t is a regular write."""
        if abs(t / write_interval - round(t / write_interval)) < 1e-6:
            return
        for d in self.time_dirs(t):
            shutil.rmtree(d, ignore_errors=True)

    def _send(self, line: str) -> None:
        os.write(self._to, (line + "\n").encode())

    def _expect(self, word: str, timeout: float | None = None) -> list[str]:
        while True:
            words = self._from.readline(timeout or self.timeout).split()
            if words and words[0] == word:
                return words

    def _read_state(self, t: float) -> FluidState:
        U, gradP, vort, dudt = read_arrays(self.xdir / "from_fluid.bin", [3, 3, 3, 3])
        if not (np.isfinite(U).all() and np.isfinite(gradP).all()):
            raise SolverError(f"OpenFOAM produced NaN/inf in U or grad(p) at t = {t:g}; "
                              f"log: {self.log_path}")
        return FluidState(t, U, gradP, vort, dudt, self._driving_gradient())

    def _driving_gradient(self) -> float:
        """The last "pressure gradient = G" meanVelocityForce logged (nan if none yet): the
        log is the only place Debian's fvOption states it."""
        text = self._log_tail.read()
        i = text.rfind(b"pressure gradient = ")
        if i >= 0:
            self._drive = float(text[i + 20:].split(None, 1)[0])
        return self._drive

    def close(self, graceful: bool = True) -> None:
        if self.proc is None:
            return
        try:
            if graceful and self.proc.poll() is None:
                self._send("stop")
                self._expect("bye")
                self.proc.wait(timeout=60)
        except (SolverError, subprocess.TimeoutExpired, OSError):
            pass
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()
            for fd in (self._to, self._from_fd):
                os.close(fd)
            self._log.close()
            self._log_tail.close()
            self.proc = None
            remove_exchange_dir(self.xdir)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, *_):
        self.close(graceful=exc_type is None)

