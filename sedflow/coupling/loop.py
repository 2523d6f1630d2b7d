"""The coupled CFD-DEM run: both solvers start once and alternate exchanges.

Each exchange k (interval dt_x = N DEM steps = M CFD steps), as in the paper's algorithm:
  0. forces to DEM: the fluid force of the last exchange handed to LIGGGHTS (drag
     coefficient K, fluid velocity and explicit forces, held over the interval);
  1. DEM advance: LIGGGHTS integrates N steps (it evaluates K (U_f - u) with each
     grain's current velocity at every step), and the new grain state is gathered;
  2. particles -> mesh: eps_s, Us, the implicit drag coefficient Ksl and the explicit
     force on the fluid, from the new particle state and the last fluid field;
  3. fluid step(s): OpenFOAM advances M steps of the locally averaged equations;
  4. fluid -> particles and 5. forces: the new fluid velocity (and grad p, ...) at each
     grain, and from it the forces of the next interval.
With `coupling.order: pipelined` (PipelinedExchange), step 3 runs alongside step 1 on
the fields of the exchange before, and step 2 follows it, so both solvers compute at once.
The momentum the fluid receives for each interval is exactly minus what the grains
receive (recorded in output/particles.h5, momentum/*). Every `output.checkpoint_interval`
exchanges and at its end the run checkpoints, and a run that finds a checkpoint resumes
from the newest intact one; asked to stop (SIGUSR1, SIGTERM) it checkpoints at the next
exchange and exits EXIT_STOPPED. This module is the child process that
sedflow.coupling.supervisor starts.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import signal
import sys
import time
from pathlib import Path

import numpy as np

from sedflow.config import load_case
from sedflow.coupling.checkpoint import Checkpoint, setup_fingerprint, supersede
from sedflow.coupling.coupler import Coupler
from sedflow.coupling.dem import DEMError, make_transport, transport_class
from sedflow.coupling.exchange import SolverError
from sedflow.coupling.failure import report
from sedflow.coupling.fluid import FluidSolver, set_start_time
from sedflow.coupling.layout import BED, FLUID, OUTPUT, PARTICLES
from sedflow.coupling.mesh import CouplingFields, Grid
from sedflow.coupling.record import BedRecorder, FluidRecorder, Recorder, VtkWriter
from sedflow.coupling.storage import ensure_room, explain, quiet_storage_faults, short_of_space
from sedflow.coupling.supervisor import STOP_FILE, Heartbeat
from sedflow.foam import run_utility

__all__ = ["couple", "EXCHANGES", "EXIT_STOPPED", "Exchange", "PipelinedExchange", "AdaptiveTimeout", "PartClock",
           "Progress", "StopRequest", "Stopped"]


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


class Exchange:
    """The steps of one exchange, in the order of the module's algorithm, and the state
    they pass on: the grains p, the fluid flow, the mesh fields and the forces."""

    # (the part's name in timing.json, the step)
    STEPS = (("set_forces", "hand_forces"), ("dem", "advance_dem"), ("dem_state", "gather_grains"),
             ("to_mesh", "deposit"), ("fluid", "step_fluid"), ("forces", "sample_forces"))

    def __init__(self, dem, fluid, coupler: Coupler, steps_per_exchange: int, p, flow, forces):
        self.dem, self.fluid, self.coupler, self.N = dem, fluid, coupler, steps_per_exchange
        self.p, self.flow, self.forces = p, flow, forces
        self.fields = self.balance = None

    def hand_forces(self, k: int) -> None:                  # 0
        f = self.forces
        self.dem.set_forces(self.p.ids, f.explicit + f.K[:, None] * f.u, f.K)

    def advance_dem(self, k: int) -> None:                  # 1
        self.dem.advance(self.N)

    def gather_grains(self, k: int) -> None:
        self.p = self.dem.state()

    def deposit(self, k: int) -> None:                      # 2
        self.fields = self.coupler.to_mesh(self.p, self.flow)

    def step_fluid(self, k: int) -> None:                   # 3
        self.flow = self.fluid.step(k, self.fields)
        self.balance = self.coupler.fluid_stepped(self.fields, self.flow)

    def sample_forces(self, k: int) -> None:                # 4, 5
        self.forces = self.coupler.particle_forces(self.p, self.flow, self.fields)

    def run(self, k: int, lap: PartClock, limits: AdaptiveTimeout) -> None:
        """The steps of exchange k, each timed; the solvers' times feed their timeouts."""
        for part, step in self.STEPS:
            getattr(self, step)(k)
            seconds = lap(part)
            if part in limits.samples:
                limits.add(part, seconds)

    @property
    def pending(self):
        """Fields deposited for a fluid step not yet taken (a checkpoint keeps them): none."""
        return None

    @staticmethod
    def coupler_seconds(loop: float, solvers: float, lap: PartClock) -> float:
        """The loop's wall time that is not the solvers computing."""
        return loop - solvers

    @staticmethod
    def resumed_fields(state: dict):
        return None             # the next exchange deposits its own


class PipelinedExchange(Exchange):
    """`coupling.order: pipelined`: the fluid's step k runs while LIGGGHTS integrates
    interval k, both from the state at exchange k-1, so each solver waits only for the
    slower one. The grains see the same fluid as in the sequential order (of the last
    exchange); the fluid sees the grains one exchange later (their deposit from the end
    of the interval before). The deposit follows the fluid step, with the new flow, and
    the books of an interval close with the next fluid step: `balance` at exchange k is
    interval k-1's. The explicit fluid drag only (checks.py says why)."""

    STEPS = (("set_forces", "hand_forces"), ("fluid_submit", "submit_fluid"), ("dem", "advance_dem"),
             ("dem_state", "gather_grains"), ("fluid", "collect_fluid"), ("to_mesh", "deposit"),
             ("forces", "sample_forces"))

    def submit_fluid(self, k: int) -> None:                 # 3, begun: on the last deposit
        self.fluid.submit(k, self.fields)

    def collect_fluid(self, k: int) -> None:                # 3, done
        self.flow = self.fluid.collect(k)
        self.balance = self.coupler.fluid_stepped(self.fields, self.flow)

    @property
    def pending(self):
        return self.fields

    @staticmethod
    def coupler_seconds(loop: float, solvers: float, lap: PartClock) -> float:
        """The solvers overlap: the wall time outside LIGGGHTS' interval and the wait for
        the fluid (the work neither solver hides)."""
        return loop - lap.total["dem"] - lap.total["fluid"]

    @staticmethod
    def resumed_fields(state: dict) -> CouplingFields:
        names = CouplingFields.SAVED
        missing = [n for n in names if f"fields_{n}" not in state]
        if missing:
            raise SolverError("the checkpoint lacks the pipelined loop's deposited fields "
                              f"({', '.join(missing)}); rerun with --fresh")
        return CouplingFields(**{n: state[f"fields_{n}"] for n in names})


EXCHANGES = {"sequential": Exchange, "pipelined": PipelinedExchange}


EXIT_STOPPED = 75     # sysexits' EX_TEMPFAIL: stopped on request with a checkpoint; run again to go on


class Stopped(Exception):
    """The run stopped on request (SIGUSR1, SIGTERM) at an exchange, its checkpoint written."""


class StopRequest:
    """SIGUSR1 or SIGTERM to the coupling child asks it to stop at the next exchange with
    a checkpoint (the supervisor forwards its own, and a job's time limit, as SIGUSR1).
    Taken only once both solvers run: until then the child has them ignored (the
    supervisor's preexec), and so the solvers it starts keep them ignored."""

    def __init__(self, file: Path):
        """file: the supervisor's request, made while this child had the signals ignored."""
        self.signal: str | None = "SIGUSR1" if file.exists() else None
        for sig in (signal.SIGUSR1, signal.SIGTERM):
            signal.signal(sig, self._handle)

    def _handle(self, signum, frame) -> None:
        self.signal = signal.Signals(signum).name


class Cadence:
    """What happens between exchanges, each at its own interval: the records, the
    checkpoints, the solvers' timeouts, the heartbeat and the progress line."""

    def __init__(self, cfg, heartbeat: Heartbeat, dem, fluid, coupler, ckpt, records, k0: int):
        self.cfg, self.dem, self.fluid, self.coupler, self.ckpt = cfg, dem, fluid, coupler, ckpt
        self.rec, self.frec, self.brec, self.vtk = records
        self.k0, self.n = k0, cfg.n_exchanges
        self.limits = AdaptiveTimeout(cfg.coupling.timeout)
        self.heartbeat = heartbeat
        self.progress = Progress(cfg.name, cfg.coupling.end_time, cfg.output.progress_interval)
        self.stop: StopRequest | None = None

    def record(self, k: int, x: Exchange) -> None:
        eps_s = self.coupler.eps_s
        self.rec.write(k, x.p, x.forces, x.balance if k else (np.zeros(3), np.zeros(3)))
        self.frec.write(k, x.p.time, eps_s, x.flow, x.fields)
        self.brec.write(k, x.p)
        self.vtk.write(k, x.p, x.flow, eps_s)

    def after(self, k: int, x: Exchange, lap: PartClock) -> None:
        self.record(k, x)
        every = self.cfg.output.checkpoint_interval
        stop = self.stop is not None and self.stop.signal
        if stop or (every and (k % every == 0 or k == self.n)):   # the end too: a longer run goes on from it
            self.checkpoint(k, x)
        if stop and k < self.n:
            raise Stopped(f"stopped at exchange {k} of {self.n} on {stop}, its checkpoint written; "
                          f"`sedflow run {self.ckpt.folder.parent.parent}` goes on from it")
        self.pace(k, x, lap)

    def checkpoint(self, k: int, x: Exchange) -> None:
        self.heartbeat.beat(self.cfg.coupling.timeout + 60, force=True)
        ensure_room(self.ckpt.folder.parent.parent, self.ckpt.folder)
        fluid_time = self.fluid.checkpoint(x.flow.drive)
        rows = {**self.rec.rows(), **self.frec.rows(), **self.brec.rows()}
        self.ckpt.save(k, fluid_time, self.dem, self.coupler, rows, x.pending)

    def pace(self, k: int, x: Exchange, lap: PartClock) -> None:
        """The timeouts, the heartbeat and the progress line after exchange k."""
        if k % 10 == 0 or k == self.k0 + 1:     # two medians of 200: not each exchange
            self.dem.timeout = self.fluid.timeout = self.limits.current()
        self.heartbeat.beat(2 * self.dem.timeout + 10, force=k == self.k0 + 1)
        self.progress.update(x.p.time, k, self.n)
        lap("record")       # the records and this bookkeeping (before: in the next set_forces)


def _resume_point(cfg, run_dir: Path, fresh: bool):
    """(checkpoint, its contents or None): the newest intact checkpoint (a damaged one is
    passed over, saying so); one of another setup, or any where `fresh`, is moved aside
    (else a fresh run stopped before its first checkpoint would resume the old run's)."""
    ckpt = Checkpoint(run_dir / OUTPUT / "checkpoint", setup=setup_fingerprint(run_dir), fluid=run_dir / "fluid")
    if fresh:
        if ckpt.found():
            moved = supersede(run_dir)
            print(f"[{cfg.name}] --fresh: the previous run's checkpoints and output are in {moved}", flush=True)
        return ckpt, None
    if not ckpt.choose(say=lambda line: print(f"[{cfg.name}] {line}", flush=True)):
        return ckpt, None
    if not ckpt.of_this_setup():
        moved = supersede(run_dir)
        print(f"[{cfg.name}] the checkpoint is of another setup (case.yaml or the settled bed "
              f"changed since): starting fresh; the previous run's output is in {moved}", flush=True)
        return ckpt, None
    return ckpt, ckpt.load()


def couple(run_dir: Path, transport: str, fresh: bool = False, transport_args: dict | None = None) -> dict:
    """The exchange loop of a rendered run folder; writes and returns output/timing.json."""
    run_dir = Path(run_dir).resolve()
    cfg = load_case(run_dir / "case.yaml")
    out = run_dir / OUTPUT
    out.mkdir(exist_ok=True)
    n_x = cfg.n_exchanges
    ckpt, resume = _resume_point(cfg, run_dir, fresh)
    # OpenFOAM from the checkpoint's fields (LIGGGHTS from its restart file), or from 0
    set_start_time(run_dir / "fluid", resume["meta"]["fluid_time"] if resume else 0)
    if cfg.fluid.ranks > 1 and not resume:      # a fresh start decomposes the initial fields
        run_utility(["decomposePar", "-force"], run_dir / "fluid", "log.decomposePar")
    if resume:
        print(f"[{cfg.name}] resuming from the checkpoint at exchange {resume['meta']['k']}", flush=True)
    wall0 = time.monotonic()
    fluid = FluidSolver(run_dir / "fluid", run_dir / "fluid" / "log.sedflowFoam", cfg.coupling.timeout,
                        cfg.fluid.ranks)
    ckpt.on_prune = lambda t: fluid.remove_fields(t, cfg.fluid.write_interval)
    script = run_dir / "dem" / ("restart.in" if resume else "in.liggghts")
    dem = make_transport(transport, script, run_dir / "dem", run_dir / "dem" / "log.liggghts",
                         cfg.coupling.timeout, cfg.coupling.dem_steps_per_exchange, **(transport_args or {}))
    rows = resume["meta"]["records"] if resume else None
    heartbeat = Heartbeat(out / "heartbeat")
    heartbeat.beat(Heartbeat.startup_allowance(cfg.coupling.timeout), force=True)
    with fluid, dem, Recorder(out / PARTICLES.file, cfg.output.particle_interval, rows) as rec, \
            contextlib.ExitStack() as stack:
        flow = fluid.start()
        dem.start()
        grid = Grid.from_cells(fluid.centres, fluid.volumes, np.zeros(3), np.array(cfg.domain.size),
                               cfg.domain.periodic)
        coupler = Coupler(cfg, grid, dem.log_path)
        # the fluid's plane means go with the bed record where there is one (a few kB each)
        every = cfg.output.bed_interval or cfg.output.particle_interval
        frec = stack.enter_context(FluidRecorder(out / FLUID.file, every, grid, rows))
        brec = stack.enter_context(BedRecorder(BED.path(run_dir), cfg.output.bed_interval, cfg, rows))
        records = (rec, frec, brec, VtkWriter(out / "vtk", cfg.output.vtk_interval, grid))
        p = dem.state()
        order = EXCHANGES[cfg.coupling.order]
        if resume:
            k0, fields = coupler.restore(resume, p), order.resumed_fields(resume)
            forces = coupler.last
            if "dem_f" in resume:                   # the force arrays `run 0` recomputed
                dem.restore_force_arrays({k: resume["dem_" + k] for k in ("ids", "f", "torque")})
        else:
            k0 = 0
            fields = coupler.to_mesh(p, flow)           # forces for the first interval
            forces = coupler.particle_forces(p, flow, fields)
        x = order(dem, fluid, coupler, cfg.coupling.dem_steps_per_exchange, p, flow, forces)
        x.fields = fields
        cadence = Cadence(cfg, heartbeat, dem, fluid, coupler, ckpt, records, k0)
        cadence.stop = StopRequest(out / STOP_FILE)    # both solvers run: a stop request is taken from here
        if not resume:
            cadence.record(0, x)
        cadence.progress.t_sim0 = p.time
        loop0, dem0, fluid0 = time.monotonic(), dem.compute_seconds, fluid.compute_seconds
        lap = PartClock()         # wall of each step: lap(name) closes the step just run
        for k in range(k0 + 1, n_x + 1):
            x.run(k, lap, cadence.limits)
            cadence.after(k, x, lap)
        cadence.progress.update(x.p.time, n_x, n_x, force=True)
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
                  "coupler_seconds_per_exchange": x.coupler_seconds(loop, solvers, lap) / (n_x - k0),
                  # wall per exchange of each part of the loop; dem and fluid include
                  # the solvers' own compute (and, for fluid, the file exchange)
                  "parts_seconds_per_exchange": lap.per(n_x - k0)}
    timing["total_wall_seconds"] = time.monotonic() - wall0
    (out / "timing.json").write_text(json.dumps(timing, indent=2))
    return timing


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("run_dir")
    ap.add_argument("--transport")
    ap.add_argument("--fresh", action="store_true")
    a = ap.parse_args(argv)
    cfg = load_case(Path(a.run_dir) / "case.yaml")
    transport = a.transport or cfg.dem.transport
    args = transport_class(transport).bootstrap(cfg.dem.ranks)
    if args is None:                                # a rank that served its transport
        return 0
    run_dir = Path(a.run_dir).resolve()
    quiet_storage_faults()
    try:
        couple(run_dir, transport, a.fresh, args)
    except Stopped as e:
        report("Stopped", str(e))
        return EXIT_STOPPED
    except Exception as e:      # noqa: BLE001 - told in one line where it is understood
        # a full disk or an unwritable folder, whichever writer met it first (a solver
        # may die of it its own way): one line, not h5py's stack
        line = (explain(e, run_dir) if isinstance(e, OSError) else None) or short_of_space(run_dir)
        if line:
            report("StorageError", line)
            sys.stdout.flush()
            os._exit(1)         # HDF5's exit handlers crash on the files they could not flush
        if not isinstance(e, (SolverError, DEMError)):
            raise
        report(type(e).__name__, str(e))
        return 1
    finally:
        # the loop is over: a stop request from now on (the job's time limit reached while
        # this child exits) has nothing left to stop, and Python's exit would put the
        # default action (death) back in place of the handler
        for sig in (signal.SIGUSR1, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)
    return 0


if __name__ == "__main__":
    sys.exit(main())
