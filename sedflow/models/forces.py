"""Explicit fluid-particle forces other than drag, chosen by name (`coupling.forces`).

Each force returns an (n, 3) array in N. `to_fluid` says whether the fluid must receive
its reaction through the explicit source Fexp: the pressure-gradient and hydrostatic
buoyancy forces must not, because the fluid momentum equation already carries
eps_f grad(p) with the hydrostatic part removed from p ("model A"); adding their
reaction again would count them twice.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FORCES: dict[str, type["Force"]] = {}


def register(name: str):
    def deco(cls):
        cls.name = name
        FORCES[name] = cls
        return cls
    return deco


@dataclass
class FluidAtParticles:
    """Fluid quantities sampled at particle positions."""
    U: np.ndarray          # (n, 3) m/s
    gradP: np.ndarray      # (n, 3) Pa/m, dynamic pressure (hydrostatic part removed)
    vorticity: np.ndarray  # (n, 3) 1/s
    DUDt: np.ndarray       # (n, 3) m/s^2
    eps_f: np.ndarray      # (n,)


@dataclass(frozen=True)
class FluidProps:
    rho: float
    nu: float
    gravity: tuple[float, float, float]


class Force:
    name = "?"
    to_fluid = True

    def __call__(self, d: np.ndarray, v: np.ndarray, fluid: FluidAtParticles,
                 props: FluidProps) -> np.ndarray:
        raise NotImplementedError


def volume(d):
    return math.pi / 6 * np.asarray(d) ** 3


@register("buoyancy")
class Buoyancy(Force):
    """Hydrostatic part of -Vp grad(p): -rho_f Vp g (Archimedes)."""
    to_fluid = False

    def __call__(self, d, v, fluid, props):
        return -props.rho * volume(d)[:, None] * np.asarray(props.gravity)[None, :]


@register("pressure_gradient")
class PressureGradient(Force):
    """Dynamic part of -Vp grad(p) (SediFoam's particlePressureGrad)."""
    to_fluid = False

    def __call__(self, d, v, fluid, props):
        return -volume(d)[:, None] * fluid.gradP


def make(names: list[str]) -> list[Force]:
    return [FORCES[n]() for n in names]
