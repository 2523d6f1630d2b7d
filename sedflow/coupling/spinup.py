"""Spin-up: the flow over the settled bed with every grain frozen, before the coupled run
(the paper's Case 2b: 20 flow-through times, so the LES is developed when the grains are
let go).

`sedflow spinup RUN` runs sedflowFoam for `fluid.spinup` simulated seconds with the
coupled run's own drag law and averaging, the grains held at rest in their settled
positions (the fluid sees their solid fraction and their drag toward zero velocity;
LIGGGHTS does not run), then makes the final fields the coupled run's initial fields
(fluid/0) and writes output/spinup.json, with the flow's layer statistics every
`output.particle_interval` exchanges in output/spinup_fluid.h5 (as fluid.h5: the clear-
water LES check reads them; the driving gradient every exchange) and, where `output.vtk_interval` > 0, the fluid snapshots
every that many exchanges in output/spinup_vtk/ (fluid_<k>.vtu: U, grad p, eps_s, as the
coupled run's output/vtk; the flow check over the frozen dune reads them). It is all or
nothing: fluid/0 changes only when the spin-up has finished.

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
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sedflow.analysis.windows import flux_trend, steady_stats
from sedflow.bed import FROZEN, read_data
from sedflow.config import check_machine, load_case
from sedflow.coupling.coupler import Coupler
from sedflow.coupling.supervisor import check_ranks
from sedflow.coupling.fluid import FluidSolver, remove_exchange_dir, set_start_time, written_times
from sedflow.coupling.layout import SPINUP_FLUID
from sedflow.coupling.mesh import Grid
from sedflow.coupling.record import FluidRecorder, VtkWriter
from sedflow.foam import run_utility


# the bed stress is steady when G's fitted line over the last half of the spin-up moves by
# at most this share of its mean (a turbulent G fluctuates by more from step to step;
# the fit averages that out)
SPINUP_DRIFT = 0.05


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


def spin_up(run_dir: Path) -> dict:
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
    set_start_time(fluid_dir, 0)
    if cfg.fluid.ranks > 1:
        run_utility(["decomposePar", "-force"], fluid_dir, "log.decomposePar")
    wall0 = time.monotonic()
    fluid = FluidSolver(fluid_dir, fluid_dir / "log.spinup", cfg.coupling.timeout, cfg.fluid.ranks)
    try:
        with fluid:
            flow = fluid.start()
            grid = Grid.from_cells(fluid.centres, fluid.volumes, np.zeros(3), np.array(cfg.domain.size),
                                   cfg.domain.periodic)
            coupler = Coupler(cfg, grid)
            if (out / "spinup_vtk").exists():
                shutil.rmtree(out / "spinup_vtk")     # a repeated spin-up's snapshots only
            snaps = VtkWriter(out / "spinup_vtk", cfg.output.vtk_interval, grid)
            times, gradients = [], []
            # past `spinup`: half of it more at a time until G is steady or spinup_max is run
            n_max = max(n, math.ceil(cfg.fluid.spinup_max / cfg.exchange_interval - 1e-9))
            more = max(1, n // 2)
            with FluidRecorder(out / SPINUP_FLUID.file, cfg.output.particle_interval, grid) as rec:
                k, stop_at = 0, n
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
            t_end = fluid.checkpoint(flow.drive)
    finally:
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
    for p in dirs:
        shutil.rmtree(p)
    umax = float(np.abs(flow.U[:, 0]).max())
    info = {"spinup_seconds": t_end, "exchanges": k, "wall_seconds": time.monotonic() - wall0,
            "flow_through_times": t_end * float(np.mean(flow.U[:, 0])) / cfg.domain.size[0],
            "max_Ux": umax, "fields_from": last.name, **drive_steadiness(times, gradients),
            "steady_limit": SPINUP_DRIFT}
    (out / "spinup.json").write_text(json.dumps(info, indent=2) + "\n")
    return info
