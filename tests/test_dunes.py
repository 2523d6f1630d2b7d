"""Dune analysis on synthetic beds of spheres with a known surface h(x, t)."""
import json
import math

import numpy as np
import pytest

from sedflow.analysis import dunes

DP = 5e-4
LX, LY, LZ = 40 * DP, 12 * DP, 4 * DP


def sinusoidal_bed(amp, wavelength, phase):
    """Overlapping spheres on a fine lattice filling y < 5 dp + amp sin(2 pi x / wavelength - phase)
    (spacing dp/2 in x, dp/4 in y, dp in z): eps_s well above 0.1 inside."""
    xs = np.arange(DP / 4, LX, DP / 2)
    ys = np.arange(DP / 2, LY, DP / 4)
    zs = np.arange(DP / 2, LZ, DP)
    X, Y, Z = np.meshgrid(xs, ys, zs, indexing="ij")
    top = 5 * DP + amp * np.sin(2 * math.pi * X / wavelength - phase)
    keep = Y < top
    return np.stack([X[keep], Y[keep], Z[keep]], axis=1)


def records(amp, wavelength, speed, times):
    x = [sinusoidal_bed(amp, wavelength, 2 * math.pi * speed * t / wavelength) for t in times]
    # the same grain count in every record: the spare grains go deep inside the bed
    n = max(len(xi) for xi in x)
    deep = np.array([LX / 2, DP / 2, LZ / 2])
    return np.stack([np.vstack([xi, np.tile(deep, (n - len(xi), 1))]) for xi in x])


def test_sinusoidal_bed_height_wavelength_and_speed():
    amp, lam, c = 2 * DP, LX / 2, 0.01           # 2 dp, 20 dp, 1 cm/s
    t = np.linspace(0.0, 0.4, 9)
    x = records(amp, lam, c, t)
    a = dunes.analyse_dunes(x, t, np.full(x.shape[1], DP / 2), (LX, LY, LZ), DP, t_start=0.0)
    s = a["scalars"]
    assert s["amplitude_rms"] == pytest.approx(amp, rel=0.06)
    assert s["crest_to_trough"] == pytest.approx(2 * amp, rel=0.12)
    assert s["wavelength_spectrum"] == pytest.approx(lam, rel=1e-9)
    assert s["wavelength_correlation"] == pytest.approx(lam, rel=0.1)
    assert s["celerity"] == pytest.approx(c, rel=0.05)


def test_flat_bed_has_no_amplitude():
    t = np.array([0.0, 0.1, 0.2])
    x = records(0.0, LX, 0.0, t)
    s = dunes.analyse_dunes(x, t, np.full(x.shape[1], DP / 2), (LX, LY, LZ), DP, t_start=0.0)["scalars"]
    assert s["amplitude_rms"] < 0.02 * DP and s["crest_to_trough"] < 0.05 * DP


def test_peak_shift_and_amplitude_by_hand():
    nx = 32
    xb = np.arange(nx)
    a = np.sin(2 * np.pi * xb / nx)
    assert dunes.peak_shift(a, np.roll(a, 3)) == pytest.approx(3.0, abs=0.05)
    assert dunes.peak_shift(a, np.roll(a, -5)) == pytest.approx(-5.0, abs=0.05)
    rms, c2t = dunes.amplitude(a)
    assert rms == pytest.approx(1.0, rel=1e-12) and c2t == pytest.approx(2.0, rel=1e-12)


def test_metrics_of_a_reduced_run_are_report_only():
    s = {"dp": DP, "amplitude_rms": 2 * DP, "crest_to_trough": 4 * DP,
         "wavelength_spectrum": 156 * DP, "wavelength_correlation": 150 * DP, "celerity": 0.002}
    m = dunes.dune_metrics(s, 0.46, dunes.TABLE3["small_dune"], reduced=True)
    assert m["dune_height_over_dp"]["value"] == pytest.approx(2.0)
    assert m["celerity_over_ub"]["value"] == pytest.approx(0.002 / 0.46)
    assert all(v["report_only"] for v in m.values())


def test_space_time_figure(tmp_path):
    import h5py
    with h5py.File(tmp_path / "dunes.h5", "w") as f:
        f["x"] = np.linspace(0, LX, 20)
        f["time"] = np.linspace(0, 1, 5)
        f["h"] = 5 * DP + DP * np.sin(np.add.outer(np.linspace(0, 1, 5), np.linspace(0, 6, 20)))
        f.attrs["dp"] = DP
    png = dunes.space_time_figure(tmp_path / "dunes.h5", tmp_path / "fig7.png")
    assert png.stat().st_size > 1000


def test_write_dunes_on_a_synthetic_run(tmp_path):
    """A run folder by hand: a sinusoidal bed (2 dp) of 1 s, every grain moving at
    vx = 0.01 m/s, and a fluid record whose drag_x integrates to tau_b = 0.05 Pa.
    q* = qp / (ug dp), qp = pi dp^3 n vx / (6 Lx Lz), ug = sqrt(1.5 g dp);
    Phi = tau_b / (rho ug^2); ub = Ubar Ly / (Ly - mean height)."""
    import h5py
    import yaml
    run = tmp_path / "run"
    (run / "output").mkdir(parents=True)
    t = np.linspace(0.0, 1.0, 11)
    x = records(2 * DP, LX / 2, 0.0, t)
    n = x.shape[1]
    cfg = {"domain": {"size": [LX, LY, LZ]}, "particles": {"diameter": DP, "density": 2500.0},
           "fluid": {"rho": 1000.0, "nu": 1e-6, "mean_velocity": 0.2}}
    (run / "case.yaml").write_text(yaml.safe_dump(cfg))
    with h5py.File(run / "output" / "particles.h5", "w") as f:
        f["time"], f["x"], f["radius"] = t, x, np.full(n, DP / 2)
        v = np.zeros_like(x)
        v[:, :, 0] = 0.01
        f["v"] = v
    edges = np.linspace(0, LY, 13)
    with h5py.File(run / "output" / "fluid.h5", "w") as f:
        f["time"], f["y_edges"] = t, edges
        drag = np.zeros((len(t), 12))
        drag[:, 2] = 0.05 / np.diff(edges)[2]          # all of tau_b in one layer
        f["drag_x"] = drag
    m = dunes.write_dunes(run, tmp_path / "res", "small_dune")
    ug = math.sqrt(1.5 * 9.81 * DP)
    qp = math.pi * DP ** 3 * n * 0.01 / (6 * LX * LZ)
    q = m["transport_rate_q_star"]
    assert q["value"] == pytest.approx(qp / (ug * DP), rel=1e-12)
    assert q["phi"] == pytest.approx(0.05 / (1000 * ug ** 2), rel=1e-12)
    assert m["simulated_time"]["value"] == 1.0 and m["dune_height_over_dp"]["report_only"]
    assert m["dune_height_over_dp"]["value"] == pytest.approx(2.0, rel=0.06)
    with h5py.File(tmp_path / "res" / "dunes.h5") as f:
        h = float(f.attrs["mean_height"])
        assert f.attrs["ub"] == pytest.approx(0.2 * LY / (LY - h), rel=1e-12)
    assert json.loads((tmp_path / "res" / "metrics.json").read_text()) == m


def test_dune_figures_and_report(tmp_path):
    """Fig. 7, Fig. 10, Table 3 and the regime map from synthetic results, in the report,
    the reduced run labelled so."""
    from sedflow.analysis.figures_dunes import make_dune_figures, table3_comparison, load_dune_results
    from sedflow.analysis.regime import write_regime_map
    from sedflow.analysis.report import make_report
    test_write_dunes_on_a_synthetic_run(tmp_path)
    results = tmp_path / "results"
    results.mkdir(exist_ok=True)
    (tmp_path / "res").rename(results / "case2a_laptop")
    write_regime_map("config/cases.yaml", results, results / "regime_map")
    figs = make_dune_figures(results, tmp_path / "figs")
    assert sorted(figs) == ["fig10_transport", "fig2_regime_map", "fig7_space_time", "fig8_side_view", "table3"]
    assert all(p.stat().st_size > 1000 for p in figs.values())
    t = table3_comparison(load_dune_results(results))
    assert list(t["case"].unique()) == ["case2a_laptop (reduced)"] and len(t) == 3
    assert t.loc[t.quantity == "height/dp", "DNS"].item() == "2"
    regime = json.loads((results / "regime_map" / "regime.json").read_text())
    assert regime["case2a_laptop"]["regime"] == "small dune" and regime["case2b"]["regime"] is None
    html = make_report(results, tmp_path / "report.html", tmp_path / "runs", tmp_path / "figs").read_text()
    for name in figs:
        assert f'id="{name}"' in html
    assert "case2a_laptop" in html


def test_side_view_and_q_criterion_figures(tmp_path):
    """Fig. 8 from a run's last record and Fig. 9 from a fluid snapshot written by the
    run's own VtkWriter: a Taylor-Green vortex field, which has Q > 0 in its cores."""
    import types
    from sedflow.coupling.fluid import FluidState
    from sedflow.coupling.mesh import Grid
    from sedflow.coupling.record import VtkWriter
    n = (12, 12, 4)
    c = [(np.arange(k) + 0.5) / k * L for k, L in zip(n, (1.0, 1.0, 0.3))]
    X, Y, Z = np.meshgrid(*c, indexing="ij")
    C = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    grid = Grid.from_cells(C, np.full(len(C), 1.0 / C.shape[0]), (0, 0, 0), (1.0, 1.0, 0.3), (True, False, True))
    k = 2 * np.pi
    U = np.column_stack([np.sin(k * C[:, 0]) * np.cos(k * C[:, 1]), -np.cos(k * C[:, 0]) * np.sin(k * C[:, 1]),
                         np.zeros(len(C))])
    flow = FluidState(0.0, U, np.zeros_like(U), np.zeros_like(U), np.zeros_like(U))
    x = np.random.default_rng(0).uniform(0, 0.3, (50, 3))
    p = types.SimpleNamespace(ids=np.arange(50), x=x, v=np.zeros_like(x), omega=np.zeros_like(x),
                              radius=np.full(50, 0.01), type=np.ones(50, int), time=0.0)
    VtkWriter(tmp_path / "vtk", 1, grid).write(1, p, flow, np.zeros(len(C)))
    png = dunes.q_criterion_figure(tmp_path / "vtk" / "fluid_0000001.vtu", tmp_path / "q.png")
    assert png is not None and png.stat().st_size > 5000
    side = dunes.side_view_figure(x, x[:, 0], 0.01, 0.5, tmp_path / "side.png")
    assert side.stat().st_size > 5000
