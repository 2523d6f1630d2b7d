"""Spin-up: the flow over the settled bed with every grain frozen, before the coupled run
(the paper's Case 2b: 20 flow-through times, so the LES is developed when the grains are
let go).

`sedflow spinup RUN` runs sedflowFoam for `fluid.spinup` simulated seconds with the
coupled run's own drag law and averaging, the grains held at rest in their settled
positions (the fluid sees their solid fraction and their drag toward zero velocity;
LIGGGHTS does not run), then makes the final fields the coupled run's initial fields
(fluid/0) and writes output/spinup.json, with the flow's layer statistics every
`output.particle_interval` exchanges in output/spinup_fluid.h5 (as fluid.h5: the clear-
water LES check reads them; the driving gradient every exchange) and, where
`output.vtk_interval` > 0, the fluid snapshots every that many exchanges in
output/spinup_vtk/ (fluid_<k>.vtu: U, grad p, eps_s, as the coupled run's output/vtk;
the flow check over the frozen dune reads them). It is all or nothing: fluid/0 changes
only when the spin-up has finished.

A spin-up longer than a session or a SLURM job goes on where it stopped, as a coupled run
does: every `output.checkpoint_interval` exchanges, and when asked to stop (SIGTERM,
SIGUSR1, or SEDFLOW_STOP_MARGIN s before its SLURM job's time limit), it checkpoints into
output/spinup_checkpoint/ (OpenFOAM's fields of that time with their old times, the
deposit's solid fraction, the driving gradient's series, the records' rows: the
Checkpoint of a coupled run, without the grains) and `sedflow spinup` again takes the
very steps the uninterrupted spin-up would have (tests/test_chained.py). Stopped, it exits
with status 75. Its duration (`fluid.spinup`, `spinup_max`) may be raised in between.

Whether the flow is developed is measured, not assumed: meanVelocityForce's driving
gradient G balances the bed's and the walls' stress, and the spin-up is steady when the
line fitted to G over its last half moves it by at most SPINUP_DRIFT (spinup.json:
`drive_drift`, `steady`). With `fluid.spinup_max` above `fluid.spinup` it goes on, half of
`spinup` at a time, until it is steady or has run `spinup_max` seconds.
"""
from __future__ import annotations

import json
import math
import shutil
import signal
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sedflow.analysis.windows import flux_trend, steady_stats
from sedflow.bed import FROZEN, read_data
from sedflow.config import check_machine, load_case
from sedflow.coupling.checkpoint import Checkpoint, setup_fingerprint
from sedflow.coupling.coupler import Coupler
from sedflow.coupling.supervisor import RunStopped, check_ranks, stop_deadline
from sedflow.coupling.fluid import FluidSolver, remove_exchange_dir, set_start_time, written_times
from sedflow.coupling.layout import SPINUP_CHECKPOINT, SPINUP_FLUID
from sedflow.coupling.mesh import Grid
from sedflow.coupling.record import FluidRecorder, VtkWriter
from sedflow.foam import run_utility


# the bed stress is steady when G's fitted line over the last half of the spin-up moves by
# at most this share of its mean (a turbulent G fluctuates by more from step to step;
# the fit averages that out)
SPINUP_DRIFT = 0.05

# what a spin-up may be extended by between its checkpoint and its resumption
EXTENDABLE = (("fluid", "spinup"), ("fluid", "spinup_max"))
STOP_SIGNALS = (signal.SIGUSR1, signal.SIGTERM)


def drive_steadiness(t, G) -> dict:
    """The driving gradient's drift over the second half of the series (t, G), and whether
    it is within SPINUP_DRIFT; None where there is no driving gradient (nan)."""
    t, G = np.asarray(t, dtype=float), np.asarray(G, dtype=float)
    keep = np.isfinite(G)
    if keep.sum() < 2:
        return {"drive_drift": None, "steady": None}
    t, G = t[keep], G[keep]
    half = t[0] + 0.5 * (t[-1] - t[0])
    drift = flux_trend(t, G, half)["drift"]
    return {"drive_mean": steady_stats(t, G, half)[0], "drive_drift": drift,
            "steady": bool(abs(drift) <= SPINUP_DRIFT)}


@dataclass
class FrozenBed:
    """The settled grains as the coupler reads them (a ParticleState's fields), at rest
    and all held fixed: type FROZEN."""
    ids: np.ndarray
    x: np.ndarray
    v: np.ndarray
    radius: np.ndarray
    type: np.ndarray


def _resume_point(run_dir: Path, name: str, fresh: bool) -> tuple[Checkpoint, dict | None]:
    """The spin-up's checkpoint and its newest intact state (None: start from fluid/0).
    One of another setup (case.yaml or the bed changed since), or any where `fresh`, is
    dropped: its fields are of a flow this spin-up does not continue."""
    ckpt = Checkpoint(run_dir / "output" / SPINUP_CHECKPOINT, setup=setup_fingerprint(run_dir, EXTENDABLE),
                      fluid=run_dir / "fluid")
    if not fresh and ckpt.choose(say=lambda line: print(f"[{name} spin-up] {line}", flush=True)):
        if ckpt.of_this_setup():
            return ckpt, ckpt.load()
        print(f"[{name} spin-up] its checkpoint is of another setup (case.yaml or the settled bed changed "
              "since): starting from fluid/0", flush=True)
    shutil.rmtree(ckpt.folder, ignore_errors=True)
    return ckpt, None


def spin_up(run_dir: Path, fresh: bool = False) -> dict:
    run_dir = Path(run_dir).resolve()
    cfg = load_case(run_dir / "case.yaml")
    if cfg.fluid.spinup <= 0:
        raise ValueError(f"{run_dir}: fluid.spinup is 0; set the seconds of spin-up in the case")
    check_ranks(cfg)
    check_machine(cfg)
    fluid_dir, out = run_dir / "fluid", run_dir / "output"
    out.mkdir(exist_ok=True)
    ids, x, d = read_data(run_dir / "dem" / "bed.data")
    bed = FrozenBed(ids, x, np.zeros_like(x), d / 2, np.full(ids.size, FROZEN))
    n = math.ceil(cfg.fluid.spinup / cfg.exchange_interval - 1e-9)
    ckpt, resume = _resume_point(run_dir, cfg.name, fresh)
    meta = resume["meta"] if resume else {"k": 0, "fluid_time": 0, "stop_at": n, "records": None, "wall_seconds": 0.0}
    set_start_time(fluid_dir, meta["fluid_time"])
    if cfg.fluid.ranks > 1 and not resume:
        run_utility(["decomposePar", "-force"], fluid_dir, "log.decomposePar")
    if resume:
        print(f"[{cfg.name} spin-up] resuming from its checkpoint at exchange {meta['k']} "
              f"(t = {meta['fluid_time']:.6g} s)", flush=True)
    wall0 = time.monotonic()
    deadline = stop_deadline()
    fluid = FluidSolver(fluid_dir, fluid_dir / "log.spinup", cfg.coupling.timeout, cfg.fluid.ranks)
    ckpt.on_prune = lambda t: fluid.remove_fields(t, cfg.fluid.write_interval)
    asked = []          # the stop request taken (a signal's name)
    # the solver starts with the stop signals ignored, so that a job's SIGTERM to every
    # process leaves it to write its checkpoint; this process takes them once it runs
    previous = {sig: signal.signal(sig, signal.SIG_IGN) for sig in STOP_SIGNALS}
    try:
        with fluid:
            flow = fluid.start()
            for sig in STOP_SIGNALS:
                signal.signal(sig, lambda signum, frame: asked.append(signal.Signals(signum).name))
            grid = Grid.from_cells(fluid.centres, fluid.volumes, np.zeros(3), np.array(cfg.domain.size),
                                   cfg.domain.periodic)
            coupler = Coupler(cfg, grid)
            if resume:              # the deposit and the drive the next step's fields are made from
                coupler.eps_s, flow.drive = resume["eps_s"], float(resume["gradients"][-1])
            elif (out / "spinup_vtk").exists():
                shutil.rmtree(out / "spinup_vtk")     # a repeated spin-up's snapshots only
            snaps = VtkWriter(out / "spinup_vtk", cfg.output.vtk_interval, grid)
            times = list(resume["times"]) if resume else []
            gradients = list(resume["gradients"]) if resume else []
            # past `spinup`: half of it more at a time until G is steady or spinup_max is run
            n_max = max(n, math.ceil(cfg.fluid.spinup_max / cfg.exchange_interval - 1e-9))
            more = max(1, n // 2)
            every = cfg.output.checkpoint_interval
            with FluidRecorder(out / SPINUP_FLUID.file, cfg.output.particle_interval, grid, meta["records"]) as rec:
                k, stop_at = meta["k"], max(meta["stop_at"], n)
                while k < stop_at:
                    k += 1
                    fields = coupler.to_mesh(bed, flow)
                    flow = fluid.step(k, fields)
                    rec.write(k, flow.time, coupler.eps_s, flow, fields)
                    snaps.write_fluid(k, flow.time, flow, coupler.eps_s)
                    times.append(flow.time)
                    gradients.append(flow.drive)
                    if k == stop_at and stop_at < n_max and not drive_steadiness(times, gradients)["steady"]:
                        stop_at = min(n_max, stop_at + more)
                    if k == stop_at:
                        break
                    if deadline is not None and time.monotonic() >= deadline:
                        asked.append("the SLURM job's time limit")
                    if asked or every and k % every == 0:
                        ckpt.save_state(k, fluid.checkpoint(flow.drive),
                                        {"stop_at": stop_at, "records": rec.rows(),
                                         "wall_seconds": meta["wall_seconds"] + time.monotonic() - wall0},
                                        eps_s=coupler.eps_s, times=np.array(times), gradients=np.array(gradients))
                    if asked:
                        raise RunStopped(f"spin-up stopped at exchange {k} of {stop_at} (t = {flow.time:.6g} s) "
                                         f"on {asked[0]}, its checkpoint written; `sedflow spinup {run_dir}` "
                                         "goes on from it")
            t_end = fluid.checkpoint(flow.drive)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        remove_exchange_dir(fluid_dir / "exchange")
    if cfg.fluid.ranks > 1:
        run_utility(["reconstructPar", "-latestTime"], fluid_dir, "log.reconstructPar")
        for p in fluid_dir.glob("processor*"):
            shutil.rmtree(p)
    # the last fields become the initial ones; every later folder goes (the coupled run
    # starts at 0 and a stale time folder would shadow its own writes)
    dirs = written_times(fluid_dir)
    last = dirs[-1]
    for f in last.iterdir():
        if f.is_file():
            shutil.copy2(f, fluid_dir / "0" / f.name)
    drive = last / "uniform" / "momentumSourceProperties"    # the driving gradient reached
    if drive.exists():
        (fluid_dir / "0" / "uniform").mkdir(exist_ok=True)
        shutil.copy2(drive, fluid_dir / "0" / "uniform" / drive.name)
    umax = float(np.abs(flow.U[:, 0]).max())
    info = {"spinup_seconds": t_end, "exchanges": k, "resumed_at": meta["k"],
            "wall_seconds": meta["wall_seconds"] + time.monotonic() - wall0,
            "flow_through_times": t_end * float(np.mean(flow.U[:, 0])) / cfg.domain.size[0],
            "max_Ux": umax, "fields_from": last.name, **drive_steadiness(times, gradients),
            "steady_limit": SPINUP_DRIFT}
    (out / "spinup.json").write_text(json.dumps(info, indent=2) + "\n")
    shutil.rmtree(ckpt.folder, ignore_errors=True)      # done: nothing to go on from
    for p in dirs:
        shutil.rmtree(p)
    return info
