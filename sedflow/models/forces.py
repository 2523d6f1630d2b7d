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

from sedflow.models.registry import registrar

FORCES: dict[str, type["Force"]] = {}

register = registrar(FORCES)


@dataclass
class FluidAtParticles:
    """Fluid quantities sampled at particle positions (None: no chosen force needs it)."""
    U: np.ndarray          # (n, 3) m/s
    gradP: np.ndarray | None      # (n, 3) Pa/m, dynamic pressure (hydrostatic part removed)
    vorticity: np.ndarray | None  # (n, 3) 1/s
    DUDt: np.ndarray | None       # (n, 3) m/s^2
    eps_f: np.ndarray      # (n,)
    dvdt: np.ndarray | None = None   # (n, 3) the grains' own mean acceleration, last interval


@dataclass(frozen=True)
class FluidProps:
    rho: float
    nu: float
    gravity: tuple[float, float, float]


class Force:
    name = "?"
    to_fluid = True
    needs: tuple[str, ...] = ()     # what it reads of FluidAtParticles beyond U and eps_f

    def __call__(self, d: np.ndarray, v: np.ndarray, fluid: FluidAtParticles,
                 props: FluidProps, vp: np.ndarray | None = None) -> np.ndarray:
        """The force (n, 3), N, on grains of diameters d (their volumes vp, if known)."""
        raise NotImplementedError


def cross(a, b):
    """Row-wise a x b of (n, 3) arrays (np.cross is 3x slower for this shape)."""
    a0, a1, a2 = a.T
    b0, b1, b2 = b.T
    return np.column_stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def norm(a):
    """Row-wise |a| of an (n, 3) array (faster than np.linalg.norm for this shape)."""
    return np.sqrt(np.einsum("ij,ij->i", a, a))


def total(a):
    """Column sums of an (n, k) array (a.sum(axis=0) is 15x slower for this shape)."""
    return np.array([a[:, j].sum() for j in range(a.shape[1])])


def volume(d):
    """pi/6 d^3 (the coupler takes it once per exchange and hands it to each force)."""
    return math.pi / 6 * np.asarray(d) ** 3


@register("buoyancy")
class Buoyancy(Force):
    """Hydrostatic part of -Vp grad(p): -rho_f Vp g (Archimedes)."""
    to_fluid = False

    def __call__(self, d, v, fluid, props, vp=None):
        vp = volume(d) if vp is None else vp
        return -props.rho * vp[:, None] * np.asarray(props.gravity)[None, :]


@register("pressure_gradient")
class PressureGradient(Force):
    """Dynamic part of -Vp grad(p) (SediFoam's particlePressureGrad)."""
    to_fluid = False
    needs = ("gradP",)

    def __call__(self, d, v, fluid, props, vp=None):
        return -(volume(d) if vp is None else vp)[:, None] * fluid.gradP


@register("lift")
class SaffmanLift(Force):
    """Saffman lift (paper Eq. 4, Cl = 1.6) in the dimensionally consistent form SediFoam
    implements: f = Cl rho_f sqrt(nu) d^2 (ur x omega) / sqrt(|omega|), ur = U_f - u,
    omega = curl U_f. (The printed Eq. 4 lacks the 1/sqrt|omega|: its units are not N.)
    A grain slower than a shear flow that grows upward is lifted."""
    CL = 1.6
    needs = ("vorticity",)

    def __call__(self, d, v, fluid, props, vp=None):
        w = fluid.vorticity
        mag = norm(w)
        scale = np.where(mag > 0, 1.0 / np.sqrt(np.where(mag > 0, mag, 1.0)), 0.0)
        coef = self.CL * props.rho * math.sqrt(props.nu) * np.asarray(d) ** 2 * scale
        return coef[:, None] * cross(fluid.U - v, w)


@register("added_mass")
class AddedMass(Force):
    """Added mass (paper Eq. 5, Cadd = 0.5), sign as physics requires:
    f = Cadd rho_f Vp (DU_f/Dt - du/dt). du/dt is the grain's mean acceleration over the
    last interval, so the force is explicit; the lag is stable while Cadd rho_f / rho_p < 1
    (the fixed point a = (F + c DU/Dt - c a)/m converges for c/m < 1), which the case
    config checks; for sediment (rho_p/rho_f = 2.5) the factor is 0.2."""
    CADD = 0.5
    needs = ("DUDt", "dvdt")

    def __call__(self, d, v, fluid, props, vp=None):
        dvdt = np.zeros_like(v) if fluid.dvdt is None else fluid.dvdt
        vp = volume(d) if vp is None else vp
        return self.CADD * props.rho * vp[:, None] * (fluid.DUDt - dvdt)


def make(names: list[str]) -> list[Force]:
    return [FORCES[n]() for n in names]
