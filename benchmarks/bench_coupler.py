"""The Python coupler's own cost per exchange, without the solvers: Coupler.to_mesh,
fluid_stepped and particle_forces (steps 2, 4, 5) on a Case 1 grid (16 x 100 x 4
cells) with a bed of n grains, for a case's averaging scheme.

    python benchmarks/bench_coupler.py [case] [n ...]

Prints ms per exchange, each part's share and the ratio to the 2 ms limit (issue 8) at
9,341 grains, and the cost per grain at each n (it should stay flat: linear in n).
One process, one BLAS thread, best of repeated exchanges (the machine is noisy).
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import sys
import time
from pathlib import Path

import numpy as np

from sedflow.config import load_case
from sedflow.coupling.coupler import Coupler
from sedflow.coupling.fluid import FluidState
from sedflow.coupling.mesh import Grid

LIMIT_MS = 2.0
ROOT = Path(__file__).resolve().parent.parent


class Grains:
    """What the coupler reads from a ParticleState."""

    def __init__(self, x, v, radius):
        self.x, self.v, self.radius = x, v, radius


def grid_of(cfg) -> Grid:
    (lx, ly, lz), (nx, ny, nz) = cfg.domain.size, cfg.domain.cells
    c = [(np.arange(n) + 0.5) * l / n for l, n in ((lx, nx), (ly, ny), (lz, nz))]
    X, Y, Z = np.meshgrid(*c, indexing="ij")
    centres = np.column_stack([X.ravel(order="F"), Y.ravel(order="F"), Z.ravel(order="F")])
    vol = np.full(len(centres), lx * ly * lz / (nx * ny * nz))
    return Grid.from_cells(centres, vol, np.zeros(3), np.array(cfg.domain.size), cfg.domain.periodic)


def timed(case: str, n: int, reps: int = 60) -> dict:
    # more grains on a longer bed and mesh (the same grains per cell), as Case 2 is
    f = max(1, round(n / 9341))
    base = load_case(ROOT / "config" / "cases.yaml", case)
    (lx, ly, lz), (nx, ny, nz) = base.domain.size, base.domain.cells
    region = list(base.particles.placement.region)
    region[1] *= f
    cfg = load_case(ROOT / "config" / "cases.yaml", case, {
        "domain": {"size": [f * lx, ly, lz], "cells": [f * nx, ny, nz]},
        "particles": {"count": n, "placement": {"region": region}}})
    grid = grid_of(cfg)
    rng = np.random.default_rng(1)
    lx, ly, lz = cfg.domain.size
    r = np.full(n, cfg.particles.diameter / 2)
    x = rng.uniform([0, 0, 0], [lx, 0.5 * ly, lz], (n, 3))
    v = rng.normal(0, 0.01, (n, 3))
    m = grid.ncells
    flow = FluidState(0.0, rng.normal(0.1, 0.01, (m, 3)), rng.normal(0, 1, (m, 3)),
                      rng.normal(0, 1, (m, 3)), rng.normal(0, 1, (m, 3)))
    cp = Coupler(cfg, grid)
    best = {}
    for _ in range(reps):
        x = x + rng.normal(0, 1e-6, x.shape)   # the grains move a little each exchange
        p = Grains(x, v, r)
        t0 = time.perf_counter()
        fields = cp.to_mesh(p, flow)
        t1 = time.perf_counter()
        cp.fluid_stepped(fields, flow)
        cp.particle_forces(p, flow, fields)
        t2 = time.perf_counter()
        for key, val in (("to_mesh", t1 - t0), ("forces", t2 - t1), ("total", t2 - t0)):
            best[key] = min(best.get(key, np.inf), val)
    return {k: 1e3 * v for k, v in best.items()}


def main(case: str = "case1b", *ns: str) -> None:
    ns = [int(s) for s in ns] or [9341, 2 * 9341, 4 * 9341]
    for n in ns:
        t = timed(case, n)
        line = (f"{case} n = {n:6d}: coupler {t['total']:.2f} ms/exchange (to_mesh {t['to_mesh']:.2f}, "
                f"balance + forces {t['forces']:.2f}), {1e3 * t['total'] / n:.3f} us/grain")
        if n == 9341:
            line += f", {t['total'] / LIMIT_MS:.2f} of the {LIMIT_MS} ms limit"
        print(line, flush=True)


if __name__ == "__main__":
    main(*sys.argv[1:])
