"""A uniform suspension settling in a closed column (walls top and bottom, periodic in x
and z) settles at its drag law's hindered velocity with either fluid-drag treatment, and
grains that move with the fluid put no drag on it.

The reference, by hand. y up; grains of volume Vp settle at u_p < 0 through fluid at
u_f in a column closed at the bottom, so the mixture's flux is zero,
    eps_s u_p + eps_f u_f = 0   ->   slip w = u_f - u_p = -u_p / eps_f   (|w| = |u_p|/eps_f).
Steady and uniform, with p the pressure less its hydrostatic part and n = eps_s/Vp:
  model A (the drag K_A leaves out the pressure-gradient force, applied apart):
    fluid:  0 = -eps_f dp/dy - n K_A w
    grain:  0 = -(rho_s - rho) Vp g - Vp dp/dy + K_A w
            = -(rho_s - rho) Vp g + K_A w (eps_s/eps_f + 1)
    so      K_A(w) w = eps_f (rho_s - rho) Vp g;
  model B (K_B = K_A/eps_f carries the pressure gradient, the grain feels no -Vp dp/dy):
    grain:  0 = -(rho_s - rho) Vp g + K_B w, the same balance.
With Syamlal & O'Brien's K_A = Vp 3/4 Cd eps_f rho |w| / (Vr^2 d) (sedflow/models/drag.py)
the balance is 3/4 Cd(Re, Vr) rho w^2 / (Vr^2 d) = (rho_s - rho) g, Re = w d / nu, and
    u_p = -eps_f w.
A reference without the return flow (u_p = -w) would be 1/eps_f too fast; without -Vp grad p in
model A, K_A w = (rho_s - rho) Vp g: 1/eps_f too fast in Stokes flow.

The number checked by hand: eps_s 0.2, d 0.5 mm, rho_s 2500, rho 1000, nu 1.75e-5, g 9.81.
At w = 4.240e-3 m/s: Re = 4.240e-3 * 5e-4 / 1.75e-5 = 0.1211; A = 0.8^4.14 = 0.3970,
B = 0.8 * 0.8^1.28 = 0.6012; Vr = [A - 0.06 Re + sqrt((0.06 Re)^2 + 0.12 Re (2B - A) + A^2)]/2
= 0.4006; Cd = (0.63 + 4.8 sqrt(Vr/Re))^2 = (0.63 + 4.8 * 1.8186)^2 = 87.60; and
3/4 * 87.60 * 1000 * (4.240e-3)^2 / (0.4006^2 * 5e-4) = 14715 N/m^3 = 1500 * 9.81: the
balance holds, so u_p = -0.8 * 4.240e-3 = -3.392e-3 m/s (a single grain: 10.58 mm/s,
Re_t 0.30). In water (nu 1e-6): u_p = -29.15 mm/s, Re 18.2 (single grain: Re_t 34).

Why a lattice: a uniform suspension stays uniform. Grains placed at random carry density
fluctuations which, once the mesh resolves the box's width (cells of 2 dp across a box of
8 dp), drive a convection of the whole box: the denser columns sink, the grains in them
faster. That is the averaged equations' own physics, not the drag law's (with the fluid
and the grains exchanging at the same points, cell weights and no smoothing, explicit and
implicit fluid drag give the same +45 %, and the Stokes estimate of the box mode,
d_eps (rho_s - rho) g / (mu k^2), is 1.6 u_p against a measured spread of 1.8 u_p).
"""
import math

import h5py
import numpy as np
import pytest
from scipy.optimize import brentq

from fakes import FakeDEM, FakeFluid, case as small_case, grid as small_grid
from sedflow.case import render
from sedflow.config import SCHEMES, parse_case
from sedflow.coupling.coupler import Coupler
from sedflow.coupling.fluid import FluidState
from sedflow.coupling.loop import AdaptiveTimeout, Exchange, PartClock
from sedflow.models import drag as drag_laws

DP, RHO_S, RHO, G = 5e-4, 2500.0, 1000.0, 9.81
# the Case 1 default's keys, the fluid's drag treatment set apart (`coupling.scheme`
# would set it over the entry's own)
DEFAULT = {k: v for k, v in SCHEMES["sedifoam_confined"].items() if k != "fluid_drag"}


def hindered_velocity(eps_s: float, nu: float, law: str = "syamlal_obrien") -> float:
    """u_p (m/s, < 0) of a uniform suspension in a closed column: K_A(w) w =
    eps_f (rho_s - rho) Vp g with the slip w = -u_p/eps_f (the module's derivation)."""
    eps_f, vp = 1.0 - eps_s, math.pi / 6 * DP ** 3
    drag = drag_laws.make(law)

    def excess(w):
        return drag.coefficient(np.array([w]), DP, np.array([eps_f]), RHO, nu)[0] * w \
            - eps_f * (RHO_S - RHO) * vp * G
    return -eps_f * brentq(excess, 1e-9, 10.0, xtol=1e-14)


def test_the_reference_velocity_by_hand():
    assert hindered_velocity(0.2, 1.75e-5) == pytest.approx(-3.392e-3, rel=2e-4)
    # the hand numbers of the docstring satisfy the balance
    re, a, b = 4.240e-3 * DP / 1.75e-5, 0.8 ** 4.14, 0.8 * 0.8 ** 1.28
    vr = 0.5 * (a - 0.06 * re + math.sqrt((0.06 * re) ** 2 + 0.12 * re * (2 * b - a) + a * a))
    cd = (0.63 + 4.8 * math.sqrt(vr / re)) ** 2
    assert (re, a, b, vr, cd) == pytest.approx((0.1211, 0.3970, 0.6012, 0.4006, 87.60), rel=5e-4)
    assert 0.75 * cd * RHO * 4.240e-3 ** 2 / (vr ** 2 * DP) == pytest.approx((RHO_S - RHO) * G, rel=1e-3)
    assert hindered_velocity(0.2, 1e-6) == pytest.approx(-29.15e-3, rel=1e-3)
    # the single grain (eps_s -> 0): Re_t 0.30 and 34
    assert -hindered_velocity(1e-12, 1.75e-5) * DP / 1.75e-5 == pytest.approx(0.302, abs=1e-3)
    assert -hindered_velocity(1e-12, 1e-6) * DP / 1e-6 == pytest.approx(34.1, abs=0.1)


class SteadyFlow(FakeFluid):
    """A fluid that keeps one flow whatever it receives."""

    def __init__(self, grid, flow):
        super().__init__(grid)
        self.flow = flow

    def state(self, k):
        return self.flow


@pytest.mark.parametrize("fluid_drag", ["explicit", "implicit"])
def test_grains_that_move_with_the_fluid_put_no_drag_on_it(fluid_drag):
    """A steady box-wide fluid mode U_y = A cos(2 pi x / Lx), the default keys, and every
    grain moving at the velocity its drag sees (its cell's U): no slip, so after the
    first exchange the fluid must receive no drag. The implicit drag once paired a
    cell-local Ksl U with the smoothed velocity the grains see: it put 0.76 K A on this
    mode (K the box's mean drag coefficient per volume; -0.73 K A in a 720-grain column),
    a fluid dragged where the grains move with it, which held a random suspension's
    convection back (grain velocity spread 0.09 u_p against 1.1 u_p explicit)."""
    # no buoyancy: the fake DEM has no gravity to balance it
    cfg = small_case(**{**DEFAULT, "forces": ["pressure_gradient", "lift"]}, fluid_drag=fluid_drag)
    g = small_grid(cfg)
    xc = np.empty(g.ncells)
    xc[g.cell_id] = (0.5 * (g.edges[0][1:] + g.edges[0][:-1]))[:, None, None]
    amp, mode = 1e-3, np.cos(2 * np.pi * xc / cfg.domain.size[0])
    U = np.zeros((g.ncells, 3))
    U[:, 1] = amp * mode
    flow = FluidState(0.0, U, np.zeros_like(U), np.zeros_like(U), np.zeros_like(U))
    dem, fluid, coupler = FakeDEM(cfg), SteadyFlow(g, flow), Coupler(cfg, g)
    dem.v = U[g.locate(dem.x)]
    p = dem.state()
    fields = coupler.to_mesh(p, flow)
    x = Exchange(dem, fluid, coupler, cfg.coupling.dem_steps_per_exchange, p, flow,
                 coupler.particle_forces(p, flow, fields))
    for k in (1, 2, 3):
        x.run(k, PartClock(), AdaptiveTimeout(600.0))
        np.testing.assert_allclose(x.forces.u, x.p.v, rtol=0, atol=1e-12 * amp)   # no slip
    kbar = x.forces.K.sum() / g.volume.sum()
    for f in fluid.received[1:]:
        F = f.Ksl[:, None] * (f.Us - U) + f.Fexp
        on_mode = (g.volume * F[:, 1] * mode).sum() / (g.volume * mode ** 2).sum()
        assert abs(on_mode) < 1e-6 * kbar * amp
        assert np.abs(F).max() < 1e-6 * kbar * amp


def closed_column(fluid_drag: str, nu: float, steps: int, end: float, eps_s: float = 0.2) -> dict:
    """A simple cubic lattice of solid fraction eps_s (spacing s), 6 x 20 x 6 grains in a
    box of 6 x 24 x 6 s, two clear rows below and above; cells 3 s wide and one row
    high, the grains at the cell centres in y, so every cell's deposit is the same.
    fluid_drag "implicit_b": the implicit_b scheme (model B) with the fluid 5x as seldom."""
    keys = DEFAULT
    if fluid_drag == "implicit_b":
        keys, fluid_drag, steps = SCHEMES["implicit_b"], "implicit", 5 * steps
    s = (math.pi / 6 * DP ** 3 / eps_s) ** (1 / 3)
    L = [6 * s, 24 * s, 6 * s]
    return {
        "domain": {"size": L, "cells": [2, 24, 2]},
        "fluid": {"rho": RHO, "nu": nu, "timestep": "auto", "write_interval": end},
        "particles": {"diameter": DP, "density": RHO_S, "count": 720,
                      "placement": {"kind": "lattice", "region": [0, L[0], 2 * s, 22 * s, 0, L[2]],
                                    "spacing": s}},
        "contact": {"stiffness": 20.0, "restitution": 0.3, "friction": 0.4},
        "dem": {"timestep": "auto"},
        "coupling": {**keys, "drag": "syamlal_obrien", "fluid_drag": fluid_drag,
                     "dem_steps_per_exchange": steps, "end_time": end},
        "output": {"particle_interval": 10, "progress_interval": 60},
    }


@pytest.mark.solvers
@pytest.mark.parametrize("fluid_drag, nu, steps, end", [
    ("explicit", 1.75e-5, 4, 0.012), ("implicit", 1.75e-5, 4, 0.012), ("implicit_b", 1.75e-5, 4, 0.012),
    ("explicit", 1e-6, 20, 0.06), ("implicit", 1e-6, 20, 0.06)],
    ids=["explicit-Re_t0.3", "implicit-Re_t0.3", "implicit_b-Re_t0.3", "explicit-Re_t34", "implicit-Re_t34"])
def test_a_uniform_suspension_settles_at_the_hindered_velocity(tmp_path, fluid_drag, nu, steps, end):
    """The grains of the middle rows (away from the clear fluid above and the wall below),
    averaged over the last third of the run (from 9 relaxation times of the grain at
    Re_t 0.3, 5.8 at Re_t 34), settle at the reference within 3 %; model B's drag
    K_A/eps_f carries the pressure gradient that model A applies apart, so implicit_b
    with the fluid every 20 DEM steps settles at the same velocity at Re_t 0.3 (+0.5 %).
    At Re_t 34 it does not: +4.0 % at 20 steps, +3.7 % at 100 (a difference of model B's,
    not of the step; docs/validation/numerics.md), so it is not asserted there."""
    from sedflow.coupling.supervisor import run_case
    from sedflow.foam import run_utility
    cfg = parse_case(closed_column(fluid_drag, nu, steps, end), f"column_{fluid_drag}")
    run = render(cfg, tmp_path / "column")
    run_utility(["blockMesh"], run / "fluid", "log.blockMesh")
    run_case(run)
    with h5py.File(run / "output/particles.h5") as h5:
        t, x, v = h5["time"][:], h5["x"][:], h5["v"][:]
    Ly = cfg.domain.size[1]
    middle = (x[0, :, 1] > 0.3 * Ly) & (x[0, :, 1] < 0.7 * Ly)
    late = t > 2 / 3 * end
    assert middle.sum() == 360 and late.sum() >= 3
    u_p = v[late][:, middle, 1].mean()
    ref = hindered_velocity(0.2, nu)
    print(f"{fluid_drag} nu {nu:g}: u_p {u_p:.5g} m/s, reference {ref:.5g} ({u_p / ref - 1:+.2%})")
    assert u_p == pytest.approx(ref, rel=0.03)
