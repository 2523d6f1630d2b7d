"""What the coupling benchmarks share: a case's run folder on its settled bed (settled
once, then copied: the settling is not what they measure), LIGGGHTS alone on the same
bed and ranks, and the shares of a coupled run's wall time."""
from __future__ import annotations

import math
import shutil
import time
from pathlib import Path

from sedflow.case import render
from sedflow.config import load_case
from sedflow.coupling.dem import make_transport
from sedflow.foam import mesh
from sedflow.settle import settle


def settled_run(catalogue: str, case: str, run: Path, overrides: dict | None = None,
                bed_from: Path | None = None) -> Path:
    """Render `case` (with overrides) into `run` on a settled bed: copied from
    `bed_from` (a run folder of the same case) when given, else settled here once."""
    run = Path(run)
    render(load_case(Path(catalogue), case, overrides), run)
    if bed_from is not None and Path(bed_from).resolve() != run.resolve():
        for name in ("bed.data", "bed.json"):
            shutil.copy2(Path(bed_from) / "dem" / name, run / "dem" / name)
    elif not (run / "dem" / "bed.data").exists():
        settle(run)
    mesh(run)
    return run


BASE_GRAINS = 9_341          # grains of one bench_overhead box (16 x 100 x 4 cells)


def scaled_box(catalogue: str, n: int, exchanges: int) -> dict:
    """Overrides of `bench_overhead` for about n grains: its box repeated along x (the same
    grains per cell) and the grains on a loose simple cubic lattice (spacing 1.05 d) of
    whole layers in the lower half, no settling, so the largest size starts at once."""
    f = max(1, round(n / BASE_GRAINS))
    base = load_case(Path(catalogue), "bench_overhead")
    (lx, ly, lz), (nx, ny, nz) = base.domain.size, base.domain.cells
    s = 1.05 * base.particles.diameter
    per_layer = int(f * lx / s) * int(lz / s)
    layers = math.ceil(n / per_layer)
    return {"domain": {"size": [f * lx, ly, lz], "cells": [f * nx, ny, nz]},
            "particles": {"count": per_layer * layers, "placement": {
                "kind": "lattice", "spacing": s,
                "region": [0, int(f * lx / s) * s, 0, layers * s, 0, int(lz / s) * s]}},
            "coupling": {"end_time": exchanges * base.exchange_interval}}


def lattice_run(catalogue: str, overrides: dict, run: Path) -> Path:
    """Render bench_overhead with `overrides` (a scaled_box) into `run`, its mesh built."""
    from sedflow.foam import run_utility
    render(load_case(Path(catalogue), "bench_overhead", overrides), run)
    run_utility(["blockMesh"], run / "fluid", "log.blockMesh")
    return run


def liggghts_alone(run: Path, steps: int, ranks: int) -> float:
    """Wall seconds of LIGGGHTS by itself (its own executable, the run's input and bed,
    `ranks` ranks) for `steps` steps in one run, no fluid."""
    cfg = load_case(Path(run) / "case.yaml")
    work = Path(run) / "dem_alone"
    work.mkdir(exist_ok=True)
    for name in ("bed.data", "in.liggghts"):
        shutil.copy2(Path(run) / "dem" / name, work / name)
    with make_transport("files", work / "in.liggghts", work, work / "log.liggghts",
                        cfg.coupling.timeout, steps, ranks=ranks) as dem:
        dem.start()
        t0 = time.perf_counter()
        dem.advance(steps)
        return time.perf_counter() - t0


def shares(timing: dict) -> dict:
    """Fractions of the loop's wall time: the fluid's and LIGGGHTS' own compute, and the
    rest (the coupler: gathers, deposits, forces, records, the file exchange)."""
    loop = timing["loop_wall_seconds"]
    fluid, dem = timing["fluid_compute_seconds"], timing["dem_compute_seconds"]
    # the coupler's own time (timing.json: what the solvers do not hide, also when they overlap)
    coupler = timing["coupler_seconds_per_exchange"] * timing["exchanges"]
    return {"fluid": fluid / loop, "dem": dem / loop, "coupler": coupler / loop}


def summary(timing: dict, alone: float, steps: int) -> dict:
    """The figures each benchmark prints: shares, the overhead ratio (loop wall over the
    solvers' own compute) and the coupled run's wall over LIGGGHTS alone."""
    return {"exchanges": timing["exchanges"], "loop_wall_seconds": timing["loop_wall_seconds"],
            "liggghts_alone_seconds": alone, "liggghts_alone_steps": steps,
            "shares": shares(timing), "overhead_ratio": timing["overhead_ratio"],
            "wall_over_liggghts_alone": timing["loop_wall_seconds"] / alone,
            "coupler_ms_per_exchange": 1e3 * timing["coupler_seconds_per_exchange"],
            "parts_ms_per_exchange": {k: 1e3 * v for k, v in timing["parts_seconds_per_exchange"].items()}}


def line(label: str, s: dict, limit: float) -> str:
    sh = s["shares"]
    return (f"{label}: {s['exchanges']} exchanges, loop {s['loop_wall_seconds']:.2f} s "
            f"(fluid {100 * sh['fluid']:.0f} %, DEM {100 * sh['dem']:.0f} %, coupler {100 * sh['coupler']:.0f} %), "
            f"overhead ratio {s['overhead_ratio']:.3f} ({s['overhead_ratio'] / limit:.3f} of the {limit} limit), "
            f"{s['wall_over_liggghts_alone']:.2f}x LIGGGHTS alone ({s['liggghts_alone_seconds']:.2f} s), "
            f"coupler {s['coupler_ms_per_exchange']:.2f} ms/exchange")


COLUMNS = ("arrangement", "exchanges", "loop wall s", "LIGGGHTS s", "OpenFOAM s", "fluid / DEM / coupler %",
           "ratio", "LIGGGHTS alone s", "wall / LIGGGHTS alone", "coupler ms/exchange")


def table_head(*extra: str) -> str:
    """The markdown head of table_row's table, with `extra` columns after its own."""
    cols = (*COLUMNS, *extra)
    return "| " + " | ".join(cols) + " |\n" + "|---" * len(cols) + "|\n"


def table_row(label: str, timing: dict, s: dict) -> str:
    """One arrangement's row of table_head's table, from its timing.json and summary."""
    sh = s["shares"]
    return (f"| {label} | {timing['exchanges']} | {timing['loop_wall_seconds']:.2f} | "
            f"{timing['dem_compute_seconds']:.2f} | {timing['fluid_compute_seconds']:.2f} | "
            f"{100 * sh['fluid']:.0f} / {100 * sh['dem']:.0f} / {100 * sh['coupler']:.0f} | "
            f"{timing['overhead_ratio']:.3f} | {s['liggghts_alone_seconds']:.2f} | "
            f"{s['wall_over_liggghts_alone']:.2f} | {s['coupler_ms_per_exchange']:.2f} |")
