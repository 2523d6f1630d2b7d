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


def di_felice_by_hand(re_slip, eps):
    # the published formula, scalar by scalar
    u = re_slip * NU / D
    re = D * eps * u / NU
    cd = (0.63 + 4.8 / math.sqrt(re)) ** 2
    chi = 3.7 - 0.65 * math.exp(-(1.5 - math.log10(re)) ** 2 / 2)
    return 0.125 * cd * RHO * math.pi * D ** 2 * eps ** (2 - chi) * u


@pytest.mark.parametrize("re, eps, k_hand", [
    (1.0, 1.0, 5.78931e-6),     # eps = 1: chi irrelevant, Cd = 29.4849 (as Syamlal-O'Brien)
    (10.0, 0.6, None),
    (100.0, 0.45, None),
])
def test_di_felice_hand_values(re, eps, k_hand):
    k = drag.make("di_felice").coefficient(np.array([slip(re)]), D, np.array([eps]), RHO, NU)[0]
    assert k == pytest.approx(k_hand or di_felice_by_hand(re, eps), rel=1e-5)


def test_di_felice_at_re10_eps06_by_hand():
    # Re = 6, Cd = (0.63 + 4.8/2.44949)^2 = 2.58959^2 = 6.70599; log10 6 = 0.77815,
    # chi = 3.7 - 0.65 exp(-0.52107/2) = 3.7 - 0.65 * 0.77070 = 3.19904;
    # eps^(2 - chi) = 0.6^-1.19904 = exp(1.19904 * 0.510826) = 1.84500
    k = drag.make("di_felice").coefficient(np.array([slip(10.0)]), D, np.array([0.6]), RHO, NU)[0]
    assert k == pytest.approx(0.125 * 6.70599 * RHO * math.pi * D ** 2 * 1.84500 * 0.02, rel=2e-4)


@pytest.mark.parametrize("re, eps, k_hand", [
    # Ergun, eps = 0.5: Vp (150 * 0.5 * rho nu / (0.5 d^2) + 1.75 rho u / d), u = 0.02 m/s
    (10.0, 0.5, 6.54498e-11 * (150 * 0.5 * 1e-3 / (0.5 * 25e-8) + 1.75 * 1000 * 0.02 / 5e-4)),
    # Wen-Yu, eps = 0.9: Re_f = 9, Cd Re_f = 24 (1 + 0.15 * 9^0.687 = 1.67876) = 40.290
    (10.0, 0.9, 6.54498e-11 * 0.75 * 40.290 * 1e-6 / (0.9 * 5e-4) * 0.9 ** -1.65 * 1000 / 5e-4),
    # eps = 1: Schiller-Naumann
    (100.0, 1.0, 2.14360e-5),
])
def test_gidaspow_hand_values(re, eps, k_hand):
    k = drag.make("gidaspow").coefficient(np.array([slip(re)]), D, np.array([eps]), RHO, NU)[0]
    assert k == pytest.approx(k_hand, rel=2e-4)


@pytest.mark.parametrize("law", ["schiller_naumann", "syamlal_obrien", "di_felice", "gidaspow"])
def test_every_law_is_positive_and_grows_with_concentration(law):
    re = np.full(3, 5.0)
    k = drag.make(law).coefficient(slip(re), D, np.array([1.0, 0.8, 0.5]), RHO, NU)
    assert (k > 0).all()
    if law != "schiller_naumann":
        assert k[2] > k[0]


def fluid_at(n=1, **kw):
    from sedflow.models.forces import FluidAtParticles
    z = np.zeros((n, 3))
    base = dict(U=z, gradP=z, vorticity=z, DUDt=z, eps_f=np.ones(n), dvdt=None)
    base.update(kw)
    return FluidAtParticles(**base)


def test_saffman_lift_hand_value_and_direction():
    from sedflow.models.forces import FluidProps, SaffmanLift
    # shear U = (gamma y, 0, 0), gamma = 100 1/s: omega = (0, 0, -100); grain 0.05 m/s slower
    props = FluidProps(RHO, NU, (0, -9.81, 0))
    f = SaffmanLift()(np.array([D]), np.zeros((1, 3)),
                      fluid_at(U=np.array([[0.05, 0, 0]]), vorticity=np.array([[0, 0, -100.0]])), props)
    # 1.6 * 1000 * 1e-3 * 25e-8 * (0.05 * 100) / 10 = 2.0e-7 N, upward
    np.testing.assert_allclose(f, [[0, 2.0e-7, 0]], rtol=1e-12, atol=1e-20)
    zero = SaffmanLift()(np.array([D]), np.zeros((1, 3)), fluid_at(U=np.array([[0.05, 0, 0]])), props)
    assert (zero == 0).all()


def test_added_mass_hand_value():
    from sedflow.models.forces import AddedMass, FluidProps
    props = FluidProps(RHO, NU, (0, -9.81, 0))
    f = AddedMass()(np.array([D]), np.zeros((1, 3)),
                    fluid_at(DUDt=np.array([[2.0, 0, 0]]), dvdt=np.array([[0.5, 0, 0]])), props)
    # 0.5 * 1000 * 6.54498e-11 * (2.0 - 0.5) = 4.90874e-8 N
    np.testing.assert_allclose(f, [[4.90874e-8, 0, 0]], rtol=1e-5)


def test_added_mass_refused_for_light_particles():
    from sedflow.config import ConfigError, load_catalogue, parse_case
    data = load_catalogue("config/cases.yaml")["settling"]
    data["particles"]["density"] = 400.0
    data["coupling"]["forces"] = ["pressure_gradient", "buoyancy", "added_mass"]
    with pytest.raises(ConfigError, match="coupling.forces"):
        parse_case(data, "light")
