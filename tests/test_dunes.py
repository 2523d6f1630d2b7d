"""Dune analysis on synthetic beds of spheres with a known surface h(x, t): the profile
measures, a whole run folder through `write_dunes` (metrics, dunes.h5, Fig. 7-9), the
flow behind the crest from VTK snapshots, and the figures' content."""
import json
import math
import types

import h5py
import numpy as np
import pytest
import yaml
from dune_beds import DP, RADIUS_06, dune, exner_flux, moving, records, sinusoid
from run_records import write_fluid, write_particles

from sedflow.analysis import dune_metrics as dm
from sedflow.analysis import dunes
from sedflow.analysis.dune_run import write_dunes

LX, LY, LZ = 40 * DP, 14 * DP, 4 * DP
SIZE = (LX, LY, LZ)
H, C = 4 * DP, 4 * DP
L_R = 5 * H                     # the synthetic flow's reattachment length behind the crest


def test_sinusoidal_bed_height_wavelength_and_speed():
    amp, lam, c = 2 * DP, LX / 2, 0.01           # 2 dp, 20 dp, 1 cm/s
    t = np.linspace(0.0, 0.4, 9)
    x, _ = records(moving(sinusoid(lam), 6 * DP, 2 * amp, c), t, SIZE, RADIUS_06)
    s = dunes.analyse_dunes(x, t, np.full(x.shape[1], RADIUS_06), SIZE, DP, t_start=0.0)["scalars"]
    assert s["amplitude_rms"] == pytest.approx(amp, rel=0.06)
    assert s["crest_to_trough"] == pytest.approx(2 * amp, rel=0.12)
    assert s["wavelength_spectrum"] == pytest.approx(lam, rel=1e-9)
    assert s["wavelength_correlation"] == pytest.approx(lam, rel=0.1)
    assert s["migration_speed"] == pytest.approx(c, rel=0.02)


def test_flat_bed_has_no_amplitude():
    t = np.array([0.0, 0.1, 0.2])
    x, _ = records(moving(sinusoid(LX), 6 * DP, 0.0, 0.0), t, SIZE, RADIUS_06)
    s = dunes.analyse_dunes(x, t, np.full(x.shape[1], RADIUS_06), SIZE, DP, t_start=0.0)["scalars"]
    assert s["amplitude_rms"] < 0.02 * DP and s["crest_to_trough"] < 0.05 * DP


def test_peak_shift_and_amplitude_by_hand():
    nx = 32
    a = np.sin(2 * np.pi * np.arange(nx) / nx)
    assert dm.peak_shift(a, np.roll(a, 3)) == pytest.approx(3.0, abs=0.05)
    assert dm.peak_shift(a, np.roll(a, -5)) == pytest.approx(-5.0, abs=0.05)
    rms, c2t = dunes.amplitude(a)
    assert rms == pytest.approx(1.0, rel=1e-12) and c2t == pytest.approx(2.0, rel=1e-12)


# ---------------------------------------------------------------- a synthetic seeded run
def synthetic_flow(grid, t):
    """U_x, eps_s on the cells at time t: the dune bed (eps_s 0.6 below h), still inside
    it; above it 0.2 m/s, except reversed (-0.05 m/s) within 2 dp of the bed over L_R
    downstream of the crest."""
    xc, yc = (0.5 * (e[1:] + e[:-1]) for e in grid.edges[:2])
    crest = LX / 2 + C * t
    h = 6 * DP + H * dune(LX, H, crest=LX / 2)(xc - C * t)
    behind = np.mod(xc - crest, LX) < L_R
    above = yc[None, :] - h[:, None]
    ux = np.where(above < 0, 0.0, np.where(behind[:, None] & (above < 2 * DP), -0.05, 0.2))
    eps = np.where(above < 0, 0.6, 0.0)
    ids = grid.cell_id
    U, E = np.zeros((grid.volume.size, 3)), np.zeros(grid.volume.size)
    U[ids, 0] = ux[:, :, None]
    E[ids] = eps[:, :, None]
    return U, E


TIMES = np.linspace(0.0, 1.05, 22)     # the window: 10 % of the record on, 0.15-1.05 s
WINDOW = TIMES >= 0.1 * TIMES[-1]


def synthetic_run(tmp_path, kind="vortex_dune", times=TIMES):
    """A seeded run folder by hand: a 4 dp dune (lee 30 deg) moving at 4 dp/s with the
    flux that keeps its shape, a fluid record whose drag integrates to tau_b = 0.05 Pa,
    and fluid snapshots of `synthetic_flow` at every record."""
    from sedflow.coupling.fluid import FluidState
    from sedflow.coupling.mesh import Grid
    from sedflow.coupling.record import VtkWriter
    run = tmp_path / "run"
    (run / "output").mkdir(parents=True)
    profile = dune(LX, H, crest=LX / 2)
    x, v = records(moving(profile, 6 * DP, H, C), times, SIZE, RADIUS_06,
                   exner_flux(profile, H, C, 0.6, 0.3 * C * 0.6 * H))
    cfg = {"domain": {"size": list(SIZE)},
           "particles": {"diameter": DP, "density": 2500.0, "count": x.shape[1],
                         "placement": {"kind": "bed", "bed_shape": {"kind": "dune", "height": H, "wavelength": LX,
                                                                    "lee_angle": 30.0, "crest": LX / 2}}},
           "fluid": {"rho": 1000.0, "nu": 1.5e-6, "mean_velocity": 0.2, "top": "slip" if kind == "vortex_dune" else "wall"}}
    (run / "case.yaml").write_text(yaml.safe_dump(cfg))
    # records at exchanges 1, 2, ..., the exchanges of the fluid snapshots below
    write_particles(run, times, x, v, np.full(x.shape[1], RADIUS_06), exchange=np.arange(1, len(times) + 1))
    edges = np.linspace(0, LY, 15)
    drag = np.zeros((len(times), 14))
    drag[:, 2] = 0.05 / np.diff(edges)[2]
    write_fluid(run, time=times, y_edges=edges, drag_x=drag)
    n = (40, 28, 2)
    c = [(np.arange(k) + 0.5) / k * L for k, L in zip(n, SIZE)]
    centres = np.stack([a.ravel() for a in np.meshgrid(*c, indexing="ij")], axis=1)
    grid = Grid.from_cells(centres, np.full(len(centres), np.prod(SIZE) / len(centres)), (0, 0, 0), SIZE,
                           (True, False, True))
    vtk = VtkWriter(run / "output" / "vtk", 1, grid)
    for k, t in enumerate(times):
        U, E = synthetic_flow(grid, t)
        p = types.SimpleNamespace(ids=np.arange(3), x=x[k, :3], v=v[k, :3], omega=np.zeros((3, 3)),
                                  radius=np.full(3, RADIUS_06), type=np.ones(3, int), time=float(t))
        vtk.write(k + 1, p, FluidState(float(t), U, np.zeros_like(U), np.zeros_like(U), np.zeros_like(U)), E)
    return run, x.shape[1]


@pytest.fixture(scope="module")
def seeded(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("seeded")
    run, n = synthetic_run(tmp)
    return run, n, write_dunes(run, tmp / "res", "vortex_dune"), tmp / "res"


def test_write_dunes_measures_a_seeded_dune(seeded):
    """ub = Ubar Ly / hf, H = hf (free-slip top); the speed over ub, the travel over the
    window (10 % of the record on), a steady amplitude, the lee, Exner 1, the reattachment
    5 dune heights; all report-only (the box is smaller than Table 1's)."""
    run, n, m, res = seeded
    with h5py.File(res / "dunes.h5") as f:
        a = dict(f.attrs)
    hf = LY - a["mean_height"]
    assert a["ub"] == pytest.approx(0.2 * LY / hf, rel=1e-12) and a["H"] == pytest.approx(hf, rel=1e-12)
    assert a["t_start"] == pytest.approx(TIMES[WINDOW][0], abs=1e-12)
    mig = m["migration_speed_over_ub"]
    assert mig["value"] == pytest.approx(C / a["ub"], rel=0.01) and mig["uncertainty"] < 0.01 * mig["value"]
    assert mig["reference"] == 0.016 and mig["tolerance"] == 0.5 and mig["dns"] == 0.035
    travel = C * (TIMES[-1] - TIMES[WINDOW][0]) / DP
    assert m["crest_travel_dp"]["value"] == pytest.approx(travel, rel=0.03) and m["crest_travel_dp"]["pass"]
    g = m["amplitude_growth_rate"]
    assert abs(g["value"]) < 0.01 and g["unit"] == "ub/H" and g["report_only"]
    assert m["lee_slope_deg"]["value"] == pytest.approx(30.0, abs=2.0)
    assert m["exner_ratio"]["value"] == pytest.approx(1.0, abs=0.05)
    assert m["exner_ratio"]["solid_fraction"] == pytest.approx(0.6, rel=0.01)
    assert m["suspended_fraction"]["value"] == 0.0            # every grain moves inside the bed
    r = m["reattachment_over_height"]
    assert r["separated"] and r["reattached"] and r["snapshots"] == WINDOW.sum()
    assert r["value"] == pytest.approx(L_R / (m["exner_ratio"]["height_dp"] * DP), abs=0.3)
    assert (r["range"], r["cfd_range"]) == ([4.0, 6.0], [3.0, 15.0]) and "Parsons" in r["reference_source"]
    assert m["simulated_time"]["start"] == "seeded" and m["simulated_time"]["reduced"]
    assert all(v.get("report_only") for k, v in m.items() if k != "simulated_time")
    assert "celerity_over_ub" not in m
    ug = math.sqrt(1.5 * 9.81 * DP)
    assert m["transport_rate_q_star"]["phi"] == pytest.approx(0.05 / (1000 * ug ** 2), rel=1e-12)
    assert json.loads((res / "metrics.json").read_text()) == m
    for fig in ("fig7_space_time", "fig8_side_view"):
        assert (res / f"{fig}.png").exists()


def test_a_small_dune_run_has_no_reattachment_and_a_closed_channel_scale(tmp_path):
    run, _ = synthetic_run(tmp_path, "small_dune", np.linspace(0.0, 1.1, 12))
    m = write_dunes(run, tmp_path / "res", "small_dune")
    with h5py.File(tmp_path / "res" / "dunes.h5") as f:
        assert f.attrs["H"] == pytest.approx((LY - f.attrs["mean_height"]) / 2, rel=1e-12)
        h_over_ub = f.attrs["H"] / f.attrs["ub"]
    assert "reattachment_over_height" not in m and m["migration_speed_over_ub"]["reference"] == 0.004
    # the run's time in its own flow's units, H/ub of its channel
    t = m["simulated_time"]
    assert t["H_over_ub"] == pytest.approx(h_over_ub) and t["in_H_over_ub"] == pytest.approx(1.1 / h_over_ub)


def test_reattachment_length_by_hand():
    """u < 0 from 2 to 6 bins behind a crest at bin 10 (1 m bins): separation 1.5 m, zero
    crossing between bins 16 and 17 (u -1 then +3) at 6.25 m from the crest."""
    from sedflow.analysis.dune_flow import reattachment_length
    xi = np.arange(40) + 0.5
    u = np.full(40, 1.0)
    u[12:17] = -1.0
    u[17] = 3.0
    r = reattachment_length(xi, u, 10.5, 40.0)
    assert r["separated"] and r["reattached"]
    assert r["separation"] == pytest.approx(1.5) and r["length"] == pytest.approx(6.25)
    assert not reattachment_length(xi, np.ones(40), 10.5, 40.0)["separated"]


# ---------------------------------------------------------------- figures: what they show
def test_space_time_plot_draws_the_measured_migration_line():
    from sedflow.analysis.dune_plots import space_time_plot
    t = np.linspace(0.0, 2.0, 41)
    x = (np.arange(64) + 0.5) * LX / 64
    h = 6 * DP + DP * np.sin(2 * np.pi * (x[None, :] - 0.004 * t[:, None]) / LX)
    fig = space_time_plot(x, t, h, DP, LX, t_start=0.0, ub=0.5)
    ax = fig.axes[0]
    assert ax.get_xlabel() == r"$x/d_p$" and ax.get_ylabel() == "t (s)"
    assert fig.axes[1].get_ylabel() == r"$h'/d_p$"                 # the colour bar
    line = ax.get_lines()[0]
    xl, tl = (np.asarray(a, float) for a in line.get_data())
    ok = np.isfinite(xl)
    slope = np.polyfit(tl[ok], xl[ok], 1)[0] * DP                   # m/s
    assert slope == pytest.approx(0.004, rel=0.01)
    assert "0.008 $u_b$" in ax.get_legend().get_texts()[0].get_text()
    # starts on the crest of the first record: sin peaks at LX/4
    assert xl[0] * DP == pytest.approx(LX / 4, abs=LX / 64)


def test_growth_record_plot_by_hand():
    """A mode of the box's length growing as e^(s t) over a fixed half-box mode: the plot's
    lines are the amplitudes and the flux computed by hand."""
    from sedflow.analysis.dune_plots import growth_record_plot
    t = np.linspace(0.0, 2.0, 21)
    x = (np.arange(64) + 0.5) * LX / 64
    a1 = 0.1 * DP * np.exp(0.5 * t)                                 # the 40 dp mode grows
    h = 6 * DP + a1[:, None] * np.sin(2 * np.pi * x / LX)[None, :] + 0.2 * DP * np.cos(4 * np.pi * x / LX)[None, :]
    qp = np.full(t.size, 3e-7)
    fig = growth_record_plot(t, h, qp, DP, LX, h_over_ub=0.04, ug=0.1, modes=2)
    amp, modes, flux = fig.axes
    tau, rms = (np.asarray(a) for a in amp.get_lines()[0].get_data())
    assert tau == pytest.approx(t / 0.04)
    assert rms == pytest.approx(np.sqrt(a1 ** 2 + (0.2 * DP) ** 2) / DP, rel=1e-9)   # sqrt2 rms of two modes
    m1, m2 = (np.asarray(line.get_data()[1]) for line in modes.get_lines())
    assert m1 == pytest.approx(a1 / DP, rel=1e-9) and m2 == pytest.approx(0.2, rel=1e-9)
    assert [tx.get_text() for tx in modes.get_legend().get_texts()] == ["40 $d_p$", "20 $d_p$"]
    assert modes.get_yscale() == "log"
    assert np.asarray(flux.get_lines()[0].get_data()[1]) == pytest.approx(3e-7 / (0.1 * DP))


def test_side_view_plot_shows_one_wavelength_zoomed_and_exaggerated():
    from sedflow.analysis.dune_plots import side_view_plot
    x, v = records(moving(dune(LX, H, crest=LX / 2), 6 * DP, H, 0.0), [0.0], SIZE, RADIUS_06,
                   exner_flux(dune(LX, H, crest=LX / 2), H, C, 0.6, 0.0))
    r = np.full(x.shape[1], RADIUS_06)
    xc, h = dunes.bed_profile(x[0], r, SIZE, DP)
    fig = side_view_plot(x[0], v[0, :, 0], r, xc, h, DP, LX, 0.5, wavelength=LX / 2, exaggeration=3)
    ax = fig.axes[0]
    assert ax.get_xlim() == pytest.approx((-10.0, 10.0))          # one wavelength, 20 dp, crest in the middle
    lo, hi = ax.get_ylim()
    assert lo == pytest.approx(h.min() / DP - 4) and hi == pytest.approx(h.max() / DP + 4)
    assert ax.get_aspect() == 3 and "vertical scale x3" in ax.get_title()
    coll = ax.collections[0]
    shown = np.asarray(coll.get_array())
    assert 0 < shown.size < x.shape[1] and shown.max() > 0          # grains of the window, coloured by u_x
    assert fig.axes[1].get_ylabel() == r"$u_{p,x}$ (m/s)"
    assert ax.get_xlabel() == r"$(x - x_{crest})/d_p$" and ax.get_ylabel() == r"$y/d_p$"
    assert len(ax.get_lines()) == 1                                  # the interface
    # by default the exaggeration makes the window ~3.5 times as wide as high: 156 dp over 15 dp -> x3
    wide = np.column_stack([np.linspace(0, 0.078, 50), np.full(50, 5e-3), np.zeros(50)])
    xw = np.linspace(0, 0.078, 156)
    hw = 4e-3 + 3.5e-3 * (xw > 0.039)
    assert side_view_plot(wide, np.ones(50), np.full(50, DP / 2), xw, hw, DP, 0.078, 0.0).axes[0].get_aspect() == 3


def test_q_criterion_figure_renders_vortices_and_the_bed(tmp_path):
    """Fig. 9 from a snapshot written by the run's own VtkWriter: a Taylor-Green vortex
    field (Q > 0 in its cores) over a bed (eps_s 0.6 in the lowest quarter). The image
    holds the shaded surfaces, not a blank frame."""
    import matplotlib.image as mpimg
    from sedflow.analysis.dune_plots import q_criterion_figure
    from sedflow.coupling.fluid import FluidState
    from sedflow.coupling.mesh import Grid
    from sedflow.coupling.record import VtkWriter
    n = (12, 12, 4)
    c = [(np.arange(k) + 0.5) / k * L for k, L in zip(n, (1.0, 1.0, 0.3))]
    C3 = np.stack([a.ravel() for a in np.meshgrid(*c, indexing="ij")], axis=1)
    grid = Grid.from_cells(C3, np.full(len(C3), 0.3 / len(C3)), (0, 0, 0), (1.0, 1.0, 0.3), (True, False, True))
    k = 2 * np.pi
    U = np.column_stack([np.sin(k * C3[:, 0]) * np.cos(k * C3[:, 1]), -np.cos(k * C3[:, 0]) * np.sin(k * C3[:, 1]),
                         np.zeros(len(C3))])
    p = types.SimpleNamespace(ids=np.arange(2), x=np.zeros((2, 3)), v=np.zeros((2, 3)), omega=np.zeros((2, 3)),
                              radius=np.full(2, 0.01), type=np.ones(2, int), time=0.0)
    eps_s = np.where(C3[:, 1] < 0.25, 0.6, 0.0)
    VtkWriter(tmp_path / "vtk", 1, grid).write(1, p, FluidState(0.0, U, U * 0, U * 0, U * 0), eps_s)
    png = q_criterion_figure(tmp_path / "vtk" / "fluid_0000001.vtu", tmp_path / "q.png")
    img = mpimg.imread(png)[:, :, :3]
    colours = np.unique((img.reshape(-1, 3) * 255).astype(int), axis=0)
    assert len(colours) > 50
    tan = np.all(np.abs(img - np.array([210, 180, 140]) / 255) < 0.12, axis=2)
    assert tan.mean() > 0.005                     # the bed surface is drawn
    # the vortex cores: surfaces in coolwarm's blues and reds, which neither the bed (tan)
    # nor the frame (black on white) has
    vivid = (img.max(axis=2) - img.min(axis=2) > 0.3) & ~tan
    assert vivid.mean() > 0.01, vivid.mean()
    # the twin without a vortex: a simple shear of the same speeds over the same bed has
    # Q = (|Omega|^2 - |S|^2)/2 = 0 everywhere, and no figure is drawn
    shear = np.column_stack([np.cos(k * C3[:, 1]), np.zeros(len(C3)), np.zeros(len(C3))])
    VtkWriter(tmp_path / "shear", 1, grid).write(1, p, FluidState(0.0, shear, U * 0, U * 0, U * 0), eps_s)
    assert q_criterion_figure(tmp_path / "shear" / "fluid_0000001.vtu", tmp_path / "shear.png") is None


def test_dune_figures_table3_and_report(seeded, tmp_path):
    """Fig. 7 panels, Fig. 10, Table 3 with the seeded run labelled so and the regime
    map, in the report."""
    from sedflow.analysis.figures_dunes import make_dune_figures, table3_comparison
    from sedflow.analysis.regime import write_regime_map
    from sedflow.analysis.report import make_report
    import shutil
    _, _, _, res = seeded
    results = tmp_path / "results"
    shutil.copytree(res, results / "case2b_seeded_laptop")
    write_regime_map("config/cases.yaml", results, results / "regime_map")
    figs = make_dune_figures(results, tmp_path / "figs")
    assert {"fig10_transport", "fig2_regime_map", "fig7_space_time", "fig8_side_view", "table3"} <= set(figs)
    t = table3_comparison(results)
    assert list(t["case"].unique()) == ["case2b_seeded_laptop (seeded, reduced)"] and len(t) == 3
    assert t.loc[t.quantity == "migration speed (ub)", "DNS"].item() == "0.035"
    html = make_report(results, tmp_path / "report.html", tmp_path / "runs", tmp_path / "figs").read_text()
    for name in figs:
        assert f'id="{name}"' in html
    assert "case2b_seeded_laptop" in html and "seeded, reduced" in html


def test_refresh_from_profiles_drops_the_celerity_check(seeded, tmp_path):
    """A result folder of a run whose grains are gone (an old metrics.json with the
    tolerance-1.0 celerity check): its profile metrics remade from dunes.h5 alone, the
    speed as write_dunes measured it, the check gone, the simulated time kept."""
    import shutil
    from sedflow.analysis.dune_run import refresh_from_profiles
    run, _, m, res = seeded
    old = tmp_path / "old"
    shutil.copytree(res, old)
    stale = {"celerity_over_ub": {"value": 0.001, "reference": 0.016, "tolerance": 1.0, "unit": "-", "pass": True},
             "simulated_time": {"value": 1.05, "reference": 50.0, "tolerance": 0.01, "unit": "s", "pass": False},
             "transport_rate_q_star": m["transport_rate_q_star"]}
    (old / "metrics.json").write_text(json.dumps(stale))
    new = refresh_from_profiles(old, "vortex_dune", yaml.safe_load((run / "case.yaml").read_text()))
    assert "celerity_over_ub" not in new and "exner_ratio" not in new
    assert new["migration_speed_over_ub"]["value"] == pytest.approx(m["migration_speed_over_ub"]["value"], rel=1e-9)
    assert new["simulated_time"]["value"] == 1.05 and new["simulated_time"]["start"] == "seeded"
    assert all(v.get("report_only") for k, v in new.items() if k != "simulated_time")


def test_snapshot_times_of_a_resumed_run(seeded, tmp_path):
    """A resumed run's fluid.pvd lists only the snapshots since the resume: the times come
    from the particle records' (exchange, time) instead, every snapshot kept."""
    import shutil
    from sedflow.analysis.dune_flow import snapshot_times
    run, *_ = seeded
    vtk = tmp_path / "vtk"
    shutil.copytree(run / "output" / "vtk", vtk)
    pvd = (vtk / "fluid.pvd").read_text()
    (vtk / "fluid.pvd").write_text(pvd[:pvd.index("<DataSet")] + pvd[pvd.rindex("<DataSet"):])
    assert len(snapshot_times(vtk)) == 1
    snaps = snapshot_times(vtk, np.arange(1, TIMES.size + 1), TIMES)
    assert [t for t, _ in snaps] == pytest.approx(list(TIMES))
    assert [p.name for _, p in snaps] == [f"fluid_{k:07d}.vtu" for k in range(1, TIMES.size + 1)]


def test_a_run_s_bed_record_gives_the_analysis_of_its_grains(tmp_path):
    """output/bed.h5, written frame by frame as the coupled run writes it (BedRecorder),
    gives write_dunes the metrics and profiles it gets from the grains' records."""
    from sedflow.coupling.layout import BED, PARTICLES
    from sedflow.coupling.record import BedRecorder
    run, _ = synthetic_run(tmp_path, "small_dune", np.linspace(0.0, 1.1, 12))
    from_grains = write_dunes(run, tmp_path / "grains", "small_dune")
    c = yaml.safe_load((run / "case.yaml").read_text())
    cfg = types.SimpleNamespace(domain=types.SimpleNamespace(size=SIZE), gravity=(0.0, -9.81, 0.0),
                                particles=types.SimpleNamespace(**{k: c["particles"][k] for k in ("diameter", "density")}),
                                fluid=types.SimpleNamespace(**c["fluid"]))
    with h5py.File(PARTICLES.path(run)) as f, BedRecorder(BED.path(run), 2, cfg) as rec:
        for k in range(len(f[PARTICLES.time])):
            rec.write(2 * k + 1, types.SimpleNamespace(time=float(f[PARTICLES.time][k]), radius=f[PARTICLES.radius][:],
                                                        x=f[PARTICLES.x][k], v=f[PARTICLES.v][k]))  # odd: not recorded
            rec.write(2 * k, types.SimpleNamespace(time=float(f[PARTICLES.time][k]), radius=f[PARTICLES.radius][:],
                                                    x=f[PARTICLES.x][k], v=f[PARTICLES.v][k]))
    with h5py.File(BED.path(run)) as b:
        assert b[BED.h].shape == (12, round(LX / DP)) and list(b[BED.exchange][:]) == list(range(0, 24, 2))
    assert write_dunes(run, tmp_path / "bed", "small_dune") == from_grains
    with h5py.File(tmp_path / "grains" / "dunes.h5") as a, h5py.File(tmp_path / "bed" / "dunes.h5") as b:
        for name in ("x", "time", "h", "qp", "h_moving_frame", "q_moving_frame"):
            np.testing.assert_array_equal(a[name][:], b[name][:])
    assert not BedRecorder(tmp_path / "off.h5", 0, cfg).__enter__().rows()       # interval 0: no record
    assert not (tmp_path / "off.h5").exists()


def test_mode_rates_of_a_growing_and_a_decaying_mode_by_hand():
    """h' = 0.2 dp e^(0.5 t) cos(4 pi x / L) + 0.1 dp e^(-1 t) sin(6 pi x / L): modes 2 and 3
    at rates 0.5 and -1 per second, times H/ub = 0.1 s: 0.05 and -0.1 ub/H; their
    amplitudes at the first and last record; mode 1 absent."""
    x = (np.arange(40) + 0.5) * LX / 40
    t = np.linspace(0.0, 2.0, 21)
    hp = (0.2 * DP * np.exp(0.5 * t)[:, None] * np.cos(4 * np.pi * x / LX)[None, :]
          + 0.1 * DP * np.exp(-t)[:, None] * np.sin(6 * np.pi * x / LX)[None, :])
    modes = dm.mode_rates(hp, t, LX, 0.1, 4 * DP)
    assert [mo["n"] for mo in modes] == list(range(1, 11)) and modes[1]["wavelength"] == pytest.approx(LX / 2)
    assert modes[1]["rate"] == pytest.approx(0.05, rel=1e-9) and modes[2]["rate"] == pytest.approx(-0.1, rel=1e-9)
    assert modes[1]["amplitude_first"] == pytest.approx(0.2 * DP, rel=1e-9)
    assert modes[2]["amplitude_last"] == pytest.approx(0.1 * DP * np.exp(-2.0), rel=1e-9)
    assert modes[0]["amplitude_first"] < 1e-12 * DP


def test_mode_speeds_by_hand():
    """Mode 2 moving at 0.003 m/s and mode 3 standing: speeds 0.003 / ub and 0 (ub 0.3)."""
    x = (np.arange(40) + 0.5) * LX / 40
    t = np.linspace(0.0, 2.0, 21)
    hp = (0.2 * DP * np.cos(4 * np.pi * (x[None, :] - 0.003 * t[:, None]) / LX)
          + 0.1 * DP * np.sin(6 * np.pi * x / LX)[None, :] * np.ones_like(t)[:, None])
    modes = dm.mode_rates(hp, t, LX, 0.1, 4 * DP, ub=0.3)
    assert modes[1]["speed"] == pytest.approx(0.01, rel=1e-9)
    assert abs(modes[2]["speed"]) < 1e-12 and modes[1]["speed_uncertainty"] < 1e-9
