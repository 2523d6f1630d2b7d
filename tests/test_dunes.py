"""Dune analysis on synthetic beds of spheres with a known surface h(x, t)."""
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
