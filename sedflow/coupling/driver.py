"""The coupled CFD-DEM run: both solvers start once and alternate exchanges.

Each exchange k (interval dt_x = N DEM steps = M CFD steps), as in the paper's algorithm:
  1. DEM advance: LIGGGHTS integrates N steps with the fluid force of the last exchange
     (drag coefficient, fluid velocity and explicit forces held; see step 5);
  2. particles -> mesh: eps_s, Us, the implicit drag coefficient Ksl and the explicit
     force on the fluid, from the new particle state and the last fluid field;
  3. fluid step(s): OpenFOAM advances M steps of the locally averaged equations;
  4. fluid -> particles: the new fluid velocity (and grad p, ...) at each particle;
  5. forces: drag K (U_f - u) with the same K the fluid used implicitly (LIGGGHTS
     evaluates it with each grain's current velocity at every DEM step), plus the
     explicit forces, handed to LIGGGHTS for the next interval.
The momentum the fluid receives for each interval is exactly minus what the grains
receive (recorded in output/particles.h5, momentum/*). The loop runs in a child process
that `run_case` supervises; every `output.checkpoint_interval` exchanges and at its end it
checkpoints, and a run that finds a checkpoint resumes from it.
"""
from __future__ import annotations

import argparse
import contextlib
import fcntl
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from sedflow.config import load_case
from sedflow.coupling.dem import DEMError, make_transport
from sedflow.coupling.exchange import SolverError
from sedflow.coupling.failure import ENV as failure_env, report
from sedflow.coupling.fluid import FluidSolver, remove_exchange_dir, set_start_time
from sedflow.coupling.checkpoint import Checkpoint, setup_fingerprint, supersede
from sedflow.coupling.coupler import Coupler
from sedflow.coupling.mesh import Grid
from sedflow.coupling.record import FluidRecorder, Recorder, VtkWriter
from sedflow.foam import run_utility
from sedflow.mpi import mpirun


class Progress:
    def __init__(self, name: str, t_end: float, interval: float):
        self.name, self.t_end, self.interval = name, t_end, interval
        self.t0 = self.last = time.monotonic()
        self.t_sim0 = None       # where this run (maybe resumed) started

    def update(self, t_sim: float, k: int, n: int, force: bool = False) -> None:
        now = time.monotonic()
        if self.t_sim0 is None:
            self.t_sim0 = t_sim
        if not force and now - self.last < self.interval:
            return
        self.last = now
        wall = now - self.t0
        speed = (t_sim - self.t_sim0) / wall if wall > 0 else 0.0
        eta = (self.t_end - t_sim) / speed if speed > 0 else float("inf")
        print(f"[{self.name}] t = {t_sim:.4f}/{self.t_end:g} s  exchange {k}/{n}  "
              f"{speed:.3g} sim-s/wall-s  wall {wall:.0f} s  ETA {eta:.0f} s", flush=True)


class PartClock:
    """Wall time of each named part of the exchange loop: a call closes the part that
    ran since the previous call."""

    def __init__(self):
        self.total: dict[str, float] = {}
        self.t = time.perf_counter()

    def __call__(self, part: str) -> float:
        now = time.perf_counter()
        lap, self.t = now - self.t, now
        self.total[part] = self.total.get(part, 0.0) + lap
        return lap

    def per(self, n: int) -> dict[str, float]:
        return {k: v / max(n, 1) for k, v in self.total.items()}


class AdaptiveTimeout:
    """The time either solver may take for one exchange: after the first 20 exchanges,
    max(30 s, 20 x the median of its last 200 exchanges), never above coupling.timeout,
    so a hung solver is found in seconds, not in the configured 10 minutes."""

    def __init__(self, configured: float):
        self.configured = configured
        self.samples: dict[str, list[float]] = {"dem": [], "fluid": []}

    def add(self, part: str, seconds: float) -> None:
        s = self.samples[part]
        s.append(seconds)
        del s[:-200]

    def current(self) -> float:
        if min(len(s) for s in self.samples.values()) < 20:
            return self.configured
        worst = max(float(np.median(s)) for s in self.samples.values())
        return min(self.configured, max(30.0, 20 * worst))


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


def _die_with_parent():
    """In the coupling child: SIGKILL when the supervisor dies, however it dies (Linux
    PR_SET_PDEATHSIG); its solvers then see EOF on their pipes and exit."""
    import ctypes
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)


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
    """Run the coupled simulation of a rendered run folder; returns the timing summary.

    The exchange loop runs in a child process: libliggghts ends its host process on any
    LIGGGHTS error, so this parent is the one that survives to stop everything (the
    solvers live in the child's process group) and to say which solver failed.
    """
    run_dir = Path(run_dir).resolve()
    cfg = load_case(run_dir / "case.yaml")      # bad input stops here, before any solver
    check_ranks(cfg)
    out = run_dir / "output"
    out.mkdir(exist_ok=True)
    lock = _lock(out / "run.lock")              # before anything of a live run is touched
    failure = out / "failure.json"
    failure.unlink(missing_ok=True)
    cmd = [sys.executable, "-m", "sedflow.coupling.driver", str(run_dir)]
    cmd += (["--transport", transport] if transport else []) + (["--fresh"] if fresh else [])
    if (transport or cfg.dem.transport) == "library" and cfg.dem.ranks > 1:
        # the coupling process itself on the DEM's ranks: rank 0 runs the loop (libliggghts
        # on the communicator); the ranks die with mpirun, mpirun with this supervisor
        cmd = [*mpirun(cfg.dem.ranks, "--bind-to", "none"), *cmd, "--mpi"]
    # One BLAS thread: the loop alternates with the solvers, and an idle OpenBLAS worker
    # spinning beside it (measured 30-40 % of a core) slows the solvers of this run and
    # of the run next to it. A user's own setting wins.
    env = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", **os.environ,
           failure_env: str(failure)}
    env[OWN_MPI_VARS] = ",".join(k for k in env if k.startswith(MPI_PREFIXES))
    # the child holds the lock too: it outlives a killed parent until it is stopped
    # SIGTERM (Snakemake, SLURM, kill) ends the run through the cleanup below
    previous = signal.signal(signal.SIGTERM, _exit_on_sigterm)
    with lock:
        beat = out / "heartbeat"
        beat.unlink(missing_ok=True)
        child = subprocess.Popen(cmd, start_new_session=True, env=env, pass_fds=(lock.fileno(),),
                                 preexec_fn=_die_with_parent)
        try:
            rc = _supervise(child, beat, failure, cfg.name)
        finally:
            try:
                os.killpg(child.pid, signal.SIGKILL)   # whatever of the run is left
            except ProcessLookupError:
                pass
            remove_exchange_dir(run_dir / "fluid" / "exchange")
            signal.signal(signal.SIGTERM, previous)
    if rc == 0:
        return json.loads((out / "timing.json").read_text())
    if failure.exists():
        f = json.loads(failure.read_text())
        raise (DEMError if f["type"] == "DEMError" else SolverError)(f["message"])
    log = run_dir / "dem" / "log.liggghts"
    errors = [l for l in log.read_text(errors="replace").splitlines() if "ERROR" in l] if log.exists() else []
    if errors:
        raise DEMError(f"LIGGGHTS stopped: {errors[-1].strip()}; log: {log}")
    raise SolverError(f"the coupling process of {cfg.name} died (exit {rc}); "
                      f"logs: {log}, {run_dir / 'fluid' / 'log.sedflowFoam'}")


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


def _couple(run_dir: Path, transport: str | None = None, fresh: bool = False, comm=None) -> dict:
    run_dir = Path(run_dir).resolve()
    cfg = load_case(run_dir / "case.yaml")
    transport = transport or cfg.dem.transport
    out = run_dir / "output"
    out.mkdir(exist_ok=True)
    n_x = cfg.n_exchanges
    N = cfg.coupling.dem_steps_per_exchange
    every = cfg.output.checkpoint_interval
    ckpt = Checkpoint(out / "checkpoint", setup=setup_fingerprint(run_dir))
    if ckpt.exists() and not fresh and not ckpt.of_this_setup():
        moved = supersede(run_dir)
        print(f"[{cfg.name}] the checkpoint is of another setup (case.yaml or the settled bed "
              f"changed since): starting fresh; the previous run's output is in {moved}", flush=True)
    resume = ckpt.load() if ckpt.exists() and not fresh else None
    # OpenFOAM from the checkpoint's fields (LIGGGHTS from its restart file), or from 0
    set_start_time(run_dir / "fluid", resume["meta"]["fluid_time"] if resume else 0)
    if cfg.fluid.ranks > 1 and not resume:      # a fresh start decomposes the initial fields
        run_utility(["decomposePar", "-force"], run_dir / "fluid", "log.decomposePar")
    if resume:
        print(f"[{cfg.name}] resuming from the checkpoint at exchange {resume['meta']['k']}", flush=True)
    progress = Progress(cfg.name, cfg.coupling.end_time, cfg.output.progress_interval)
    wall0 = time.monotonic()
    fluid = FluidSolver(run_dir / "fluid", run_dir / "fluid" / "log.sedflowFoam", cfg.coupling.timeout,
                        cfg.fluid.ranks)
    ckpt.on_prune = lambda t: fluid.remove_fields(t, cfg.fluid.write_interval)
    script = run_dir / "dem" / ("restart.in" if resume else "in.liggghts")
    extra = {"ranks": cfg.dem.ranks} if transport == "files" else {"comm": comm}
    dem = make_transport(transport, script, run_dir / "dem", run_dir / "dem" / "log.liggghts",
                         cfg.coupling.timeout, N, **extra)
    rows = resume["meta"]["records"] if resume else None
    heartbeat = Heartbeat(out / "heartbeat")
    heartbeat.beat(3 * cfg.coupling.timeout + 60, force=True)     # start-up, insertion
    limits = AdaptiveTimeout(cfg.coupling.timeout)
    with fluid, dem, Recorder(out / "particles.h5", cfg.output.particle_interval, rows) as rec, \
            contextlib.ExitStack() as stack:
        flow = fluid.start()
        dem.start()
        lo, hi = np.zeros(3), np.array(cfg.domain.size)
        grid = Grid.from_cells(fluid.centres, fluid.volumes, lo, hi, cfg.domain.periodic)
        coupler = Coupler(cfg, grid, dem.log_path)
        frec = stack.enter_context(FluidRecorder(out / "fluid.h5", cfg.output.particle_interval,
                                                 grid, rows))
        vtk = VtkWriter(out / "vtk", cfg.output.vtk_interval, grid)
        p = dem.state()
        if resume:
            k0 = coupler.restore(resume, p)
            forces = coupler.last
            if "dem_f" in resume:                   # the force arrays `run 0` recomputed
                dem.restore_force_arrays({k: resume["dem_" + k] for k in ("ids", "f", "torque")})
        else:
            k0 = 0
            fields = coupler.to_mesh(p, flow)           # forces for the first interval
            forces = coupler.particle_forces(p, flow)
            rec.write(0, p, forces, (np.zeros(3), np.zeros(3)))
            frec.write(0, p.time, coupler.eps_s, flow, fields)
            vtk.write(0, p, flow, coupler.eps_s)
        progress.t_sim0 = p.time
        loop0, dem0, fluid0 = time.monotonic(), dem.compute_seconds, fluid.compute_seconds
        lap = PartClock()         # wall of each step: lap(name) closes the step just run
        for k in range(k0 + 1, n_x + 1):
            dem.set_forces(p.ids, forces.explicit + forces.K[:, None] * forces.u, forces.K)
            lap("set_forces")
            dem.advance(N)                                      # 1
            limits.add("dem", lap("dem"))
            p = dem.state()
            lap("dem_state")
            fields = coupler.to_mesh(p, flow)                   # 2
            lap("to_mesh")
            flow = fluid.step(k, fields)                        # 3
            limits.add("fluid", lap("fluid"))
            balance = coupler.momentum_balance(fields, flow)
            forces = coupler.particle_forces(p, flow)           # 4, 5
            lap("forces")
            rec.write(k, p, forces, balance)
            frec.write(k, p.time, coupler.eps_s, flow, fields)
            vtk.write(k, p, flow, coupler.eps_s)
            if every and (k % every == 0 or k == n_x):    # the end too: a longer run goes on from it
                heartbeat.beat(cfg.coupling.timeout + 60, force=True)
                fluid_time = fluid.checkpoint(flow.drive)
                ckpt.save(k, fluid_time, dem, coupler, {**rec.rows(), **frec.rows()})
            lap("record")
            dem.timeout = fluid.timeout = limits.current()
            heartbeat.beat(2 * dem.timeout + 10, force=k == k0 + 1)
            progress.update(p.time, k, n_x)
        progress.update(p.time, n_x, n_x, force=True)
        # The overhead ratio compares the exchange loop's wall time with the time the two
        # solvers spent computing in it (start-up and insertion are reported apart).
        loop = time.monotonic() - loop0
        solvers = (dem.compute_seconds - dem0) + (fluid.compute_seconds - fluid0)
        timing = {"transport": transport, "exchanges": n_x - k0, "resumed_at": k0,
                  "loop_wall_seconds": loop,
                  "dem_compute_seconds": dem.compute_seconds - dem0,
                  "fluid_compute_seconds": fluid.compute_seconds - fluid0,
                  "solvers_seconds": solvers, "overhead_ratio": loop / solvers,
                  "seconds_per_exchange": loop / (n_x - k0),
                  "coupler_seconds_per_exchange": (loop - solvers) / (n_x - k0),
                  # wall per exchange of each part of the loop; dem and fluid include
                  # the solvers' own compute (and, for fluid, the file exchange)
                  "parts_seconds_per_exchange": lap.per(n_x - k0)}
    timing["total_wall_seconds"] = time.monotonic() - wall0
    (out / "timing.json").write_text(json.dumps(timing, indent=2))
    return timing


# What mpirun sets for its ranks; rank 0 drops it (but what the user set) before it starts
# the fluid solver, which would otherwise take itself for a rank of the coupling job.
MPI_PREFIXES = ("OMPI_", "PMIX_", "OPAL_", "PRTE_")
OWN_MPI_VARS = "SEDFLOW_OWN_MPI_VARS"


def _leave_mpi_job(env=os.environ) -> None:
    own = set(env.get(OWN_MPI_VARS, "").split(","))
    for k in [k for k in env if k.startswith(MPI_PREFIXES) and k not in own]:
        del env[k]


def _child(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("run_dir")
    ap.add_argument("--transport")
    ap.add_argument("--fresh", action="store_true")
    ap.add_argument("--mpi", action="store_true", help="started by mpirun on the DEM's ranks")
    a = ap.parse_args(argv)
    comm = None
    if a.mpi:
        from mpi4py import MPI
        comm = MPI.COMM_WORLD
        _die_with_parent()                          # with mpirun, whatever kills it
        if comm.rank > 0:
            from sedflow.coupling.dem.library import serve
            serve(comm)
            return 0
        _leave_mpi_job()
    try:
        _couple(Path(a.run_dir), a.transport, a.fresh, comm)
    except (SolverError, DEMError) as e:
        report(type(e).__name__, str(e))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(_child())
