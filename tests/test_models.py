"""Model tests against values computed by hand from the published formulas."""
import math

import numpy as np
import pytest

from sedflow.contact import ContactModel
from sedflow.models import drag

D, RHO, NU = 5e-4, 1000.0, 1e-6


def slip(re):
    return re * NU / D


@pytest.mark.parametrize("re, k_hand", [
    (1.0, 5.41925e-6),     # 3 pi mu d (1 + 0.15)
    (100.0, 2.14360e-5),   # 3 pi mu d (1 + 0.15 * 100^0.687 = 4.54889)
    (2000.0, 1.72788e-4),  # Cd = 0.44: 1/2 rho Cd (pi/4 d^2) |u|, |u| = 4 m/s
])
def test_schiller_naumann_hand_values(re, k_hand):
    k = drag.make("schiller_naumann").coefficient(np.array([slip(re)]), D, np.array([1.0]), RHO, NU)
    assert k[0] == pytest.approx(k_hand, rel=2e-5)


@pytest.mark.parametrize("re, eps, k_hand", [
    (1.0, 1.0, 5.78931e-6),    # Vr = 1, Cd = (0.63 + 4.8)^2 = 29.4849
    (10.0, 0.6, 2.61375e-5),   # A = 0.12066, B = 0.41604, Vr = 0.314465, Cd = 2.193936; x eps_f
])
def test_syamlal_obrien_hand_values(re, eps, k_hand):
    k = drag.make("syamlal_obrien").coefficient(np.array([slip(re)]), D, np.array([eps]), RHO, NU)
    assert k[0] == pytest.approx(k_hand, rel=2e-4)


def test_syamlal_obrien_dilute_limit_is_dallavalle():
    re = np.array([0.5, 5.0, 50.0])
    k = drag.make("syamlal_obrien").coefficient(slip(re), D, np.ones(3), RHO, NU)
    cd = (0.63 + 4.8 / np.sqrt(re)) ** 2
    np.testing.assert_allclose(k, 0.5 * RHO * cd * math.pi / 4 * D ** 2 * slip(re), rtol=1e-12)


def test_low_reynolds_limits_are_stokes():
    stokes = 3 * math.pi * RHO * NU * D
    sn = drag.make("schiller_naumann").coefficient(np.array([slip(1e-8)]), D, np.ones(1), RHO, NU)
    so = drag.make("syamlal_obrien").coefficient(np.array([slip(1e-8)]), D, np.ones(1), RHO, NU)
    assert sn[0] == pytest.approx(stokes, rel=1e-6)
    assert so[0] == pytest.approx(stokes * 4.8 ** 2 / 24, rel=1e-3)   # Dallavalle: 23.04/Re


def test_contact_damping_and_time_match_reference():
    # REFERENCE.md §6: e = 0.3, kn = 20 N/m, d = 0.5 mm glass: 11190 / 7913 1/s, tc = 2.15e-4 s
    c = ContactModel(20.0, 0.3, 0.4, 5e-4, 2500.0)
    assert c.mass == pytest.approx(1.636e-7, rel=1e-3)
    assert c.gamman_pp == pytest.approx(11190, rel=1e-3)
    assert c.gamman_pw == pytest.approx(7913, rel=1e-3)
    assert c.contact_time == pytest.approx(2.15e-4, rel=2e-3)


def test_contact_restitution_from_damped_oscillator():
    # integrate m_eff x'' = -kn x - m_eff gamman x' through one contact; e = v_out / v_in
    c = ContactModel(20.0, 0.3, 0.4, 5e-4, 2500.0)
    m, g = c.mass / 2, c.gamman_pp
    x, v, dt = 0.0, 1.0, c.contact_time / 20000
    while True:
        a = -c.stiffness / m * x - g * v
        v += a * dt
        x += v * dt
        if x < 0:
            break
    assert -v == pytest.approx(0.3, rel=2e-3)
