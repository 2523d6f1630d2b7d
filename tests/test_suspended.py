"""Turbulence and suspended-load analyses on synthetic data with known answers."""
import math

import numpy as np
import pytest
from run_records import write_fluid, write_particles

from sedflow.analysis import suspended as s
from sedflow.coupling.layout import FLUID, PAIRS, SPINUP_FLUID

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
    UU = np.stack([U[:, :, i] * U[:, :, j] for i, j in PAIRS], axis=-1)
    Um, R = s.reynolds_stresses(U, UU)
    np.testing.assert_allclose(Um[:, 0], 1.0, atol=1e-12)
    np.testing.assert_allclose(R[:, 0], a * a / 2, rtol=1e-9)
    np.testing.assert_allclose(R[:, 1], (b * b + c * c) / 2, rtol=1e-9)
    np.testing.assert_allclose(R[:, 3], a * b / 2, rtol=1e-9)
    np.testing.assert_allclose(R[:, 2], 0.0, atol=1e-15)


def open_channel(u_tau=0.04, hb=0.005, top=0.04, ks=5e-4, n=200):
    """A rough-wall log profile over a bed at hb, written out by hand (kappa 0.41, B 8.5,
    not through s.log_law, which the tests check), and the linear stress of an open
    channel: tau/rho = u_tau^2 (1 - (y - hb)/h), split into viscous and turbulent parts."""
    y = np.linspace(hb + (top - hb) / (2 * n), top - (top - hb) / (2 * n), n)
    ux = u_tau * (np.log((y - hb) / ks) / 0.41 + 8.5)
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


def test_rough_law_by_hand():
    """y = 10 ks above the bed: u+ = ln(10)/0.41 + 8.5 = 14.116 (Nikuradse's fully rough
    constant 8.5); a law with another constant (the smooth one's 5.2) is 3.3 u_tau off."""
    u_tau, ks = 0.05, 5e-4
    assert s.log_law(np.array([10 * ks]), u_tau, NU, ks)[0] / u_tau == pytest.approx(14.116, abs=1e-3)
    assert s.log_law(np.array([ks]), u_tau, NU, ks)[0] == pytest.approx(8.5 * u_tau, rel=1e-12)


def test_a_profile_off_the_law_by_a_known_amount_reads_as_that():
    """The broken-on-purpose twin: the hand profile with the smooth constant (5.2 for 8.5),
    u+ lower by 3.3 everywhere; in the log band (y - hb from 3.5 to 10.5 mm, ks 0.5 mm)
    |U - law| / law = 3.3 / (ln((y - hb)/ks)/0.41 + 8.5), largest at the band's bottom."""
    y, ux, _ = open_channel()
    off = ux - 3.3 * 0.04
    sel = (y > 0.005 + 0.1 * 0.035) & (y < 0.005 + 0.3 * 0.035)
    expected = 3.3 / (math.log((y[sel][0] - 0.005) / 5e-4) / 0.41 + 8.5)
    assert s.log_law_deviation(y, off, 0.005, 0.04, 0.04, NU, ks=5e-4) == pytest.approx(expected, rel=1e-9)
    assert expected > 0.2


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


def synthetic_run(tmp_path, u_tau=0.04, hb=0.005, top=0.04, n=400, t_end=1.0):
    """A run folder by hand: the open channel above over a bed of eps_s 0.6 below hb, its
    drag_x carrying tau_b = rho u_tau^2, constant in time; 100 grains, 30 of them (above
    the bed) at 0.5 m/s, the rest at 0.01 m/s."""
    import yaml
    run = tmp_path / "run"
    (run / "output").mkdir(parents=True)
    cfg = {"domain": {"size": [0.06, top, 0.008]},
           "particles": {"diameter": 5e-4, "density": 2650.0},
           "fluid": {"rho": 1000.0, "nu": NU, "mean_velocity": 0.7}}
    (run / "case.yaml").write_text(yaml.safe_dump(cfg))
    edges = np.linspace(0, top, n + 1)
    y = 0.5 * (edges[1:] + edges[:-1])
    ux = np.where(y > hb, u_tau * (np.log(np.clip(y - hb, 1e-9, None) / 5e-4) / 0.41 + 8.5), 0.0)  # by hand
    tau = u_tau ** 2 * np.clip(1 - (y - hb) / (top - hb), 0, 1)
    uv = np.where(y > hb, NU * np.gradient(ux, y) - tau, 0.0)
    t = np.linspace(0, t_end, 11)
    U = np.zeros((t.size, n, 3))
    U[:, :, 0] = ux
    UU = np.stack([U[:, :, i] * U[:, :, j] for i, j in PAIRS], axis=-1)
    UU[:, :, 3] += uv
    eps = np.where(y < hb, 0.6, 0.0)
    drag = np.zeros(n)
    drag[y < hb] = 1000 * u_tau ** 2 / hb
    fluid = write_fluid(run, time=t, y=y, y_edges=edges, U=U, UU=UU, Ux=U[:, :, 0], eps_s=np.tile(eps, (t.size, 1)),
                        drag_x=np.tile(drag, (t.size, 1)))
    x = np.zeros((t.size, 100, 3))
    x[:, :30, 1], x[:, 30:, 1] = hb + 0.005, hb - 0.002
    v = np.zeros_like(x)
    v[:, :30, 0], v[:, 30:, 0] = 0.5, 0.01
    write_particles(run, t, x, v)
    SPINUP_FLUID.path(run).hardlink_to(fluid)
    return run


def test_case3_metrics_on_a_synthetic_run(tmp_path):
    run = synthetic_run(tmp_path)
    m = s.write_flow_metrics(run, tmp_path / "res", "suspended")
    assert m["log_law_deviation_abs"]["value"] < 0.02
    assert m["eps_s_bottom_abs"]["value"] == pytest.approx(0.6)
    # suspended share of the flux: 30 * 0.5 / (30 * 0.5 + 70 * 0.01) = 0.9554 (> 3 x 0.0784)
    assert m["suspended_fraction"]["value"] == pytest.approx(15 / 15.7)
    assert m["suspended_fraction"]["by_eps_0_1"] == pytest.approx(15 / 15.7)
    assert m["suspended_fraction"]["pass"] and m["suspended_fraction"]["report_only"]
    ug2 = 1.65 * 9.81 * 5e-4
    assert m["transport_rate_q_star"]["phi"] == pytest.approx(0.04 ** 2 / ug2, rel=1e-9)
    assert m["simulated_time"]["value"] == 1.0
    # Cf = u_tau^2 / <u>^2 above Nikuradse's value for this log profile? it is the same law,
    # so the ratio is near 1 (the one-sided reference)
    assert 0.7 < m["cf_over_nikuradse"]["value"] < 1.3
    import h5py
    with h5py.File(tmp_path / "res" / "profiles.h5") as f:
        assert f.attrs["u_tau"] == pytest.approx(0.04, rel=0.02)
        # the flux profile integrates to Eq. 9's qp = pi dp^3 / (6 Lx Lz) sum(vx), and its
        # suspended part to that of the 30 fast grains
        dy = 0.04 / 400
        vp = math.pi / 6 * 5e-4 ** 3 / (0.06 * 0.008)
        assert (f["flux_y"][:] * dy).sum() == pytest.approx(vp * (30 * 0.5 + 70 * 0.01), rel=1e-9)
        assert (f["flux_y_suspended"][:] * dy).sum() == pytest.approx(vp * 30 * 0.5, rel=1e-9)


def test_les_check_on_a_synthetic_spinup(tmp_path):
    run = synthetic_run(tmp_path)
    m = s.write_flow_metrics(run, tmp_path / "les", "les_check")
    assert m["log_law_deviation_abs"]["pass"] and m["u_tau_stress_over_drag"]["value"] == pytest.approx(1.0, abs=0.02)
    # a flow 20 % too fast fails the check
    import h5py
    with h5py.File(FLUID.path(run), "a") as f:
        f[FLUID.U][:, :, 0] *= 1.2
    assert not s.les_check_metrics(run)["log_law_deviation_abs"]["pass"]


def test_transport_figures_from_synthetic_case3_results(tmp_path, drawn):
    import shutil
    from sedflow.analysis.figures_transport import make_transport_figures
    run = synthetic_run(tmp_path)
    results = tmp_path / "results"
    for name in ("case3_sweep_Ubar0.7", "case3_sweep_Ubar1.05"):
        s.write_flow_metrics(run, results / name, "suspended")
    shutil.copytree("docs/validation/case1d", results / "case1d")
    figs = make_transport_figures(results, tmp_path / "figs", ["case3_sweep_Ubar0.7", "case3_sweep_Ubar1.05"])
    assert sorted(figs) == ["fig11a_transport", "fig13_reynolds_stress", "fig15_case1_transport", "fig16_bagnold",
                           "fig17_flux_split", "fig18_solid_fraction_split"]
    assert all(p.is_file() for p in figs.values())
    for name in figs:                                # labelled axes (y shared along a row) with data on them
        assert drawn[name] and drawn[name][0]["ylabel"] and all(a["xlabel"] and a["points"] > 0 for a in drawn[name]), \
            (name, drawn[name])
