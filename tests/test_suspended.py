"""Turbulence and suspended-load analyses on synthetic data with known answers."""
import math

import numpy as np
import pytest

from sedflow.analysis import suspended as s

NU = 1e-6


def test_reynolds_stresses_of_a_known_signal():
    """u = 1 + a sin(wt), v = b sin(wt) + c cos(wt) at every layer: <u'u'> = a^2/2,
    <v'v'> = (b^2 + c^2)/2, <u'v'> = a b / 2 over whole periods."""
    a, b, c = 0.2, -0.1, 0.05
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    ny = 3
    U = np.zeros((t.size, ny, 3))
    U[:, :, 0] = 1 + a * np.sin(t)[:, None]
    U[:, :, 1] = (b * np.sin(t) + c * np.cos(t))[:, None]
    from sedflow.coupling.record import PAIRS
    UU = np.stack([U[:, :, i] * U[:, :, j] for i, j in PAIRS], axis=-1)
    Um, R = s.reynolds_stresses(U, UU)
    np.testing.assert_allclose(Um[:, 0], 1.0, atol=1e-12)
    np.testing.assert_allclose(R[:, 0], a * a / 2, rtol=1e-9)
    np.testing.assert_allclose(R[:, 1], (b * b + c * c) / 2, rtol=1e-9)
    np.testing.assert_allclose(R[:, 3], a * b / 2, rtol=1e-9)
    np.testing.assert_allclose(R[:, 2], 0.0, atol=1e-15)


def open_channel(u_tau=0.04, hb=0.005, top=0.04, ks=5e-4, n=200):
    """A rough-wall log profile over a bed at hb, and the linear stress of an open channel:
    tau/rho = u_tau^2 (1 - (y - hb)/h), split into viscous and turbulent parts."""
    y = np.linspace(hb + (top - hb) / (2 * n), top - (top - hb) / (2 * n), n)
    ux = s.log_law(y - hb, u_tau, NU, ks)
    tau = u_tau ** 2 * (1 - (y - hb) / (top - hb))
    uv = NU * np.gradient(ux, y) - tau
    return y, ux, uv


def test_u_tau_from_the_extrapolated_stress_and_the_log_law():
    y, ux, uv = open_channel()
    tau = s.total_shear_stress(y, ux, uv, NU)
    assert s.u_tau_from_stress(y, tau, 0.005, 0.04) == pytest.approx(0.04, rel=1e-6)
    assert s.log_law_deviation(y, ux, 0.005, 0.04, 0.04, NU, ks=5e-4) < 1e-12
    # 10 % too fast in the log region reads as 10 %
    assert s.log_law_deviation(y, 1.1 * ux, 0.005, 0.04, 0.04, NU, ks=5e-4) == pytest.approx(0.1, rel=1e-9)


def test_smooth_law_by_hand():
    """y+ = 100: u+ = ln(100)/0.41 + 5.2 = 16.432."""
    u_tau = 0.05
    y = 100 * NU / u_tau
    assert s.log_law(np.array([y]), u_tau, NU)[0] / u_tau == pytest.approx(math.log(100) / 0.41 + 5.2)
    assert math.log(100) / 0.41 + 5.2 == pytest.approx(16.432, abs=1e-3)


def test_friction_coefficient_and_nikuradse_by_hand():
    """Cf = 0.04^2 / 0.8^2 = 2.5e-3 for a uniform 0.8 m/s; Nikuradse h = 35 mm, ks = 0.5 mm:
    (0.41 / ln(770))^2 = 3.805e-3."""
    dy = np.full(10, 1e-3)
    assert s.friction_coefficient(0.04, np.full(10, 0.8), np.ones(10), dy) == pytest.approx(2.5e-3)
    # the eps_f weighting: a layer with no fluid does not count
    ux = np.r_[np.zeros(2), np.full(8, 0.8)]
    eps_f = np.r_[np.zeros(2), np.ones(8)]
    assert s.friction_coefficient(0.04, ux, eps_f, dy) == pytest.approx(2.5e-3)
    assert s.nikuradse_cf(0.035, 5e-4) == pytest.approx((0.41 / math.log(770)) ** 2)
    assert s.nikuradse_cf(0.035, 5e-4) == pytest.approx(3.805e-3, rel=1e-3)


def test_suspended_fraction():
    vx = np.array([0.1, 0.2, 0.3, 0.4])
    assert s.suspended_fraction(vx, vx > 0.25) == pytest.approx(0.7)
    assert s.suspended_fraction(np.zeros(3), np.ones(3, bool)) == 0.0
