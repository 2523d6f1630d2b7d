"""Stand-ins for the two solvers, to drive the real Coupler (and Checkpoint) without
LIGGGHTS or OpenFOAM: a DEM of free grains integrated as LIGGGHTS' nve/sphere with the
fluid-force fix does (velocity Verlet, F = a - K v at every step with the current, half-
step velocity, the last step's force carried into the next run as `run N pre no`), and a
fluid whose U, grad p, ... are made up each step (the coupler's books must hold whatever
the fluid does)."""
from __future__ import annotations

import numpy as np

from sedflow.bed import MOBILE
from sedflow.config import parse_case
from sedflow.coupling.dem.base import ParticleState
from sedflow.coupling.fluid import FluidState
from sedflow.coupling.mesh import CouplingFields, Grid

DP = 5e-4
BOX = (0.004, 0.004, 0.002)
CELLS = (4, 8, 2)


def case(**coupling):
    """A small closed box (periodic x, z) of free grains, coupling settings as given."""
    return parse_case({
        "domain": {"size": list(BOX), "cells": list(CELLS)},
        "fluid": {"rho": 1000.0, "nu": 1e-6, "timestep": 1e-4},
        "particles": {"diameter": DP, "density": 2500.0, "count": 40,
                      "placement": {"kind": "random", "region": [0, BOX[0], 0, BOX[1], 0, BOX[2]]}},
        "contact": {"stiffness": 20.0, "restitution": 0.3, "friction": 0.4},
        "dem": {"timestep": 5e-6},
        "coupling": {"dem_steps_per_exchange": 20, "end_time": 0.01, "drag": "schiller_naumann",
                     "forces": ["pressure_gradient", "buoyancy"], **coupling},
    }, "fake")


def grid(cfg) -> Grid:
    (lx, ly, lz), (nx, ny, nz) = cfg.domain.size, cfg.domain.cells
    c = [(np.arange(n) + 0.5) * l / n for l, n in zip((lx, ly, lz), (nx, ny, nz))]
    Z, Y, X = np.meshgrid(c[2], c[1], c[0], indexing="ij")          # x fastest, as blockMesh
    centres = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    return Grid.from_cells(centres, np.full(len(centres), lx * ly * lz / (nx * ny * nz)),
                           (0, 0, 0), (lx, ly, lz), cfg.domain.periodic)


class FakeDEM:
    """Free grains (no contacts, no walls: they stay well inside over a short run)."""

    def __init__(self, cfg, seed: int = 1):
        rng = np.random.default_rng(seed)
        n, d = cfg.particles.count, cfg.particles.diameter
        lo, hi = np.array([0, 1.5 * d, 0]), np.array(cfg.domain.size) - np.array([0, 1.5 * d, 0])
        self.dt = cfg.dem_dt
        self.m = cfg.particles.density * np.pi / 6 * d ** 3
        self.ids = np.arange(1, n + 1)
        self.x = lo + rng.uniform(size=(n, 3)) * (hi - lo)
        self.v = rng.normal(scale=1e-3, size=(n, 3))
        self.radius = np.full(n, d / 2)
        self.a, self.K = np.zeros((n, 3)), np.zeros(n)
        self.F = np.zeros((n, 3))            # the force of the last step
        self.step = 0
        self.commands: list[str] = []

    def set_forces(self, ids, forces, drag=None) -> None:
        assert np.array_equal(ids, self.ids)
        self.a, self.K = np.array(forces), np.zeros(len(ids)) if drag is None else np.array(drag)

    def advance(self, nsteps: int) -> None:
        for _ in range(nsteps):
            self.v += 0.5 * self.dt / self.m * self.F
            self.x += self.dt * self.v
            self.F = self.a - self.K[:, None] * self.v
            self.v += 0.5 * self.dt / self.m * self.F
            self.step += 1

    def state(self) -> ParticleState:
        n = self.ids.size
        return ParticleState(self.ids.copy(), np.full(n, MOBILE, dtype=np.int32), self.x.copy(),
                             self.v.copy(), np.zeros((n, 3)), self.radius.copy(), self.step * self.dt,
                             self.step)

    def command(self, cmd: str) -> None:
        self.commands.append(cmd)
        if cmd.startswith("write_restart "):
            with open(cmd.split(None, 1)[1], "wb") as fh:     # the restart file, as named
                np.savez(fh, x=self.x, v=self.v, F=self.F, step=self.step)

    def force_arrays(self):
        return None


class FakeFluid:
    """A flow made up each step: smooth random fields, the same for the same step."""

    def __init__(self, grid: Grid, seed: int = 2):
        self.grid, self.seed, self.time = grid, seed, 0.0
        self.received: list[CouplingFields] = []

    def state(self, k: int) -> FluidState:
        rng = np.random.default_rng((self.seed, k))
        n = self.grid.ncells
        U = np.array([0.02, 0.0, 0.0]) + rng.normal(scale=5e-3, size=(n, 3))
        return FluidState(k * 1e-4, U, rng.normal(scale=10.0, size=(n, 3)), rng.normal(size=(n, 3)),
                          rng.normal(scale=1e-2, size=(n, 3)))

    def start(self) -> FluidState:
        return self.state(0)

    def step(self, k: int, fields: CouplingFields) -> FluidState:
        self.submit(k, fields)
        return self.collect(k)

    def submit(self, k: int, fields: CouplingFields) -> None:
        self.received.append(fields)

    def collect(self, k: int) -> FluidState:
        return self.state(k)
