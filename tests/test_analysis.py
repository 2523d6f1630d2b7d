"""Case 1 analysis, figures and report against synthetic data with known answers (no solvers)."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from run_records import write_fluid, write_particles

from sedflow.analysis import case1 as c1
from sedflow.analysis import mobile_layer as ml
from sedflow.analysis import numbers, profiles, references, windows
from sedflow.bed import FROZEN, MOBILE

DP = 5e-4
NU = 5e-6


# ---------------------------------------------------------------- synthetic inputs
def lattice(nx: int, nlayers: int, nz: int, dp: float = DP) -> np.ndarray:
    """Simple cubic lattice of touching spheres, layer k centred at (k + 1/2) dp."""
    i, j, k = np.meshgrid(np.arange(nx), np.arange(nlayers), np.arange(nz), indexing="ij")
    return (np.stack([i, j, k], axis=-1).reshape(-1, 3) + 0.5) * dp


def poiseuille(y: np.ndarray, y0: float, y1: float, um: float) -> np.ndarray:
    """Plane Poiseuille profile of maximum um between y0 and y1, zero below y0."""
    return np.where(y > y0, 4 * um * (y - y0) * (y1 - y) / (y1 - y0) ** 2, 0.0)


def make_run(root: Path, name: str = "case1a_test", nx=8, nlayers=10, nz=4, ly_over_dp=20,
             moving_layers=2, speeds=(0.0, 0.01, 0.02, 0.04), um=0.2, ny_fluid=400) -> dict:
    """A run folder with a lattice bed: the bottom layer frozen (FROZEN), the top
    `moving_layers` layers moving in x at speeds[k] in record k, a Poiseuille flow of
    maximum um above hb_fluid = nlayers dp. Returns the known answers."""
    run = root / name
    (run / "output").mkdir(parents=True)
    lx, ly, lz = nx * DP, ly_over_dp * DP, nz * DP
    case = {"name": name, "gravity": [0.0, -9.81, 0.0],
            "domain": {"size": [lx, ly, lz], "cells": [nx, ny_fluid, nz]},
            "particles": {"diameter": DP, "density": 2500.0, "count": nx * nlayers * nz},
            "fluid": {"nu": NU, "rho": 1000.0, "mean_velocity": 0.1}}
    (run / "case.yaml").write_text(yaml.safe_dump(case))
    x = lattice(nx, nlayers, nz)
    layer = np.floor(x[:, 1] / DP).astype(int)
    moving = layer >= nlayers - moving_layers
    types = np.where(layer == 0, FROZEN, MOBILE)
    t = np.arange(len(speeds), dtype=float)
    v = np.zeros((len(speeds),) + x.shape)
    v[:, moving, 0] = np.asarray(speeds)[:, None]
    write_particles(run, t, np.repeat(x[None], len(speeds), axis=0), v, np.full(x.shape[0], DP / 2), types)
    edges = np.linspace(0, ly, ny_fluid + 1)
    yf = 0.5 * (edges[1:] + edges[:-1])
    hb_f = nlayers * DP
    ux = poiseuille(yf, hb_f, ly, um)
    write_fluid(run, y=yf, y_edges=edges, time=t, eps_s=np.repeat(np.where(yf < hb_f, 0.5, 0.0)[None], len(t), axis=0),
                Ux=np.repeat(ux[None], len(t), axis=0))
    (run / "output" / "timing.json").write_text(json.dumps({"loop_wall_seconds": 12.5,
                                                            "total_wall_seconds": 14.0}))
    steady = np.asarray(speeds)[len(speeds) // 2:]
    n_moving = int(moving.sum())
    flux = math.pi * DP ** 3 / (6 * lx * lz) * n_moving
    return {"run": run, "qp_mean": flux * steady.mean(), "qp_std": flux * steady.std(),
            "qf": 2 / 3 * um * (ly - hb_f), "h_star": (ly - hb_f) / 2, "um": um, "ly": ly,
            # top layer centre + the height where a sphere's cross-section fills 0.1 of dp^2
            "hb": (nlayers - 0.5) * DP + math.sqrt(0.25 - 0.1 / math.pi) * DP,
            "hm_bottom": (nlayers - moving_layers) * DP}


# ---------------------------------------------------------------- unit tests
def test_steady_mask_default_second_half_and_start():
    t = np.linspace(0, 10, 11)
    assert windows.steady_mask(t).sum() == 6
    assert windows.steady_mask(t, 8.0).sum() == 3
    with pytest.raises(ValueError):
        windows.steady_mask(t, 11.0)
    assert np.flatnonzero(windows.steady_mask(t, 2.0, 5.0)).tolist() == [2, 3, 4, 5]


def test_steady_stats():
    t = np.arange(4.0)
    assert windows.steady_stats(t, [9, 9, 1, 3]) == (2.0, 1.0)
    # a window that ends before a burst: records 0-2 only
    assert windows.steady_stats(t, [1, 3, 2, 50], 0.0, 2.0) == (2.0, pytest.approx(math.sqrt(2 / 3)))
    mean, _, blocks = windows.block_stats(t, [1, 3, 2, 50], 0.0, n_blocks=3, t_end=2.0)
    assert mean == 2.0 and blocks.tolist() == [1.0, 3.0, 2.0]


def test_sediment_flux_units_and_value():
    # 10 grains at 0.1 m/s in a 1 cm x 1 cm box: pi dp^3/6 * 10 * 0.1 / 1e-4 m^2/s
    q = profiles.sediment_flux(np.full((3, 10), 0.1), DP, 0.01, 0.01)
    assert q.shape == (3,)
    np.testing.assert_allclose(q, math.pi * DP ** 3 / 6 * 1.0 / 1e-4)


def test_sphere_volume_in_slabs_is_exact():
    r = np.array([1.0])
    full = profiles.solid_fraction_profile(np.array([0.0]), r, np.array([-2.0, 2.0]), 1.0, 1.0)
    assert full[0] * 4 == pytest.approx(4 / 3 * math.pi)
    halves = profiles.solid_fraction_profile(np.array([0.0]), r, np.array([-1.0, 0.0, 1.0]), 1.0, 1.0)
    np.testing.assert_allclose(halves, [2 / 3 * math.pi] * 2)
    # cap of height 0.5: pi h^2 (3r - h)/3
    cap = profiles.solid_fraction_profile(np.array([0.0]), r, np.array([0.5, 1.5]), 1.0, 1.0)
    assert cap[0] == pytest.approx(math.pi * 0.25 * 2.5 / 3)


def test_lattice_solid_fraction_and_eps_bed():
    x = lattice(6, 8, 4)
    r = np.full(x.shape[0], DP / 2)
    edges = np.arange(9) * DP
    prof = profiles.solid_fraction_profile(x[:, 1], r, edges, 6 * DP, 4 * DP)
    np.testing.assert_allclose(prof, math.pi / 6)
    assert profiles.bed_solid_fraction(x[:, 1], r, DP, 6 * DP, 4 * DP) == pytest.approx(math.pi / 6)


def test_bed_top_excess_of_a_lattice():
    # 6 x 8 x 4 grains of diameter DP on a cubic lattice of spacing DP: packed at pi/6 they
    # fill 8 DP exactly, so a bed height of 8.3 DP has 0.3 DP of top
    r = np.full(6 * 8 * 4, DP / 2)
    assert profiles.bed_top_excess(8.3 * DP, r, 6 * DP, 4 * DP, math.pi / 6) == pytest.approx(0.3 * DP)


def test_crossing_height_linear_profile_and_topmost():
    y = np.linspace(0, 1, 11)
    assert profiles.bed_height(y, 0.5 - 0.5 * y) == pytest.approx(0.8)
    bumpy = np.array([0.6, 0.0, 0.6, 0.3, 0.0])     # two crossings: the top one counts
    assert profiles.crossing_height(np.arange(5.0), bumpy, 0.1) == pytest.approx(3 + 2 / 3)


def test_fluid_flow_rate_poiseuille():
    edges = np.linspace(0, 1, 2001)
    y = 0.5 * (edges[1:] + edges[:-1])
    ux = poiseuille(y, 0.25, 1.0, 3.0)
    eps = np.where(y < 0.25, 0.6, 0.0)
    assert profiles.fluid_flow_rate(edges, eps, ux) == pytest.approx(2 / 3 * 3.0 * 0.75, rel=1e-5)
    # inside the bed only the pore fraction carries flow
    assert profiles.fluid_flow_rate(np.array([0, 1.0]), np.array([0.6]), np.array([2.0])) == pytest.approx(0.8)


def test_dimensionless_numbers_case1():
    ga = numbers.galileo_number(DP, 2500, 1000, NU, 9.81)
    assert ga == pytest.approx(8.6, abs=0.05)                       # Table 1
    assert numbers.q_visc_d(ga, NU) == pytest.approx(1.5 * 9.81 * DP ** 3 / NU)   # Eq. 10
    assert numbers.q_visc_h(ga, NU, DP, 15 * DP) == pytest.approx(numbers.q_visc_d(ga, NU) * 15 ** 3)
    for row in references.TABLE2.values():                                  # Eq. 7 reproduces Table 2
        phi = numbers.shields_poiseuille(row["Re"], ga, DP, row["hf_over_dp"] * DP)
        assert phi == pytest.approx(row["phi_pois"], rel=0.06)


def test_velocity_maximum_and_h_star():
    y = np.linspace(0.0, 1.0, 37)
    ux = poiseuille(y, 0.2, 1.0, 2.0)
    um, ym = profiles.velocity_maximum(y, ux)
    assert (um, ym) == (pytest.approx(2.0), pytest.approx(0.6))
    assert profiles.h_star(y, ux, 1.0) == pytest.approx(0.4)              # = hf / 2


def test_mobile_layer_thickness():
    y = np.arange(0.05, 2.0, 0.1)
    step = np.where((y > 0.8) & (y < 1.6), 0.3, 0.0)                # moving grains in 0.8..1.6
    assert ml.mobile_layer_thickness(y, step, hb=1.5) == pytest.approx(1.5 - 0.8, abs=0.06)
    assert ml.mobile_layer_thickness(y, np.zeros_like(y), hb=1.5) == 0.0
    y = np.linspace(0.0, 2.0, 21)
    lin = np.clip(y - 1.0, 0, None)                                 # 0.01 reached at y = 1.01
    assert ml.mobile_layer_thickness(y, lin, hb=1.5) == pytest.approx(0.49)


def test_moving_fraction_profile_counts_only_fast_grains():
    x = lattice(4, 2, 4)[None]
    v = np.zeros_like(x)
    v[0, x[0, :, 1] > DP, 0] = 1.0                                  # upper layer moves
    edges = np.array([0, DP, 2 * DP])
    prof = ml.moving_fraction_profile(x, v, np.full(x.shape[1], DP / 2), edges, 4 * DP, 4 * DP, 0.5)
    np.testing.assert_allclose(prof, [0, math.pi / 6])


def test_table2_row_names():
    assert references.table2_row("case1a")[0] == "1a"
    assert references.table2_row("case1c_smoke")[0] == "1c"
    assert references.table2_row("1g")[1]["Re"] == 180
    assert references.table2_row("my_flat_bed") == ("-", None)       # a case of the user's own


def test_analyse_case1_on_a_synthetic_run(tmp_path):
    known = make_run(tmp_path)
    a = c1.analyse_case1(known["run"])
    s = a["scalars"]
    assert s["qp_mean"] == pytest.approx(known["qp_mean"])
    assert s["qp_std"] == pytest.approx(known["qp_std"])
    assert s["hb"] == pytest.approx(known["hb"], abs=0.02 * DP)
    assert s["hf"] == pytest.approx(known["ly"] - known["hb"], abs=0.02 * DP)
    assert s["eps_bed"] == pytest.approx(math.pi / 6)
    # the field's 0.5 | 0 step at 10 dp, cells 0.05 dp: 0.10 is 0.8 of the way from the
    # centre below (10 dp - 0.025 dp) to the one above, at 10 dp + 0.015 dp
    assert s["hb_eps_field"] == pytest.approx(10.015 * DP, rel=1e-9)
    assert s["hf_eps_field"] == pytest.approx(known["ly"] - 10.015 * DP, rel=1e-9)
    assert s["qf"] == pytest.approx(known["qf"], rel=1e-4)
    assert s["re_bulk"] == pytest.approx(known["qf"] / NU, rel=1e-4)
    assert s["Um_f"] == pytest.approx(known["um"], rel=1e-4)
    assert s["h_star"] == pytest.approx(known["h_star"], rel=1e-3)
    # moving grains fill the top two layers: hm = hb - their bottom, to one bin (dp/10)
    assert s["hm"] == pytest.approx(known["hb"] - known["hm_bottom"], abs=0.1 * DP)
    # the frozen bottom layer's top (1 dp) is as deep as any layer can reach
    assert s["hm_bound"] == pytest.approx(s["hb"] - 1.0 * DP, rel=1e-12)
    m = c1.metrics_from_analysis(a, None)
    assert m["hm_over_dp"]["bound"] == m["hm_over_dp_ku2014"]["bound"] == pytest.approx(s["hm_bound"] / DP)
    assert s["phi_pois"] == pytest.approx(
        numbers.shields_poiseuille(s["re_bulk"], s["Ga"], DP, s["hf"]))


def test_write_case1_files_and_metric_shape(tmp_path):
    known = make_run(tmp_path)
    out = tmp_path / "results" / "case1a_test"
    m = c1.write_case1(known["run"], out, "case1a_test")
    on_disk = json.loads((out / "metrics.json").read_text())
    assert set(on_disk) == set(m) >= {"phi_pois", "qp_over_qviscD", "hm_over_dp", "eps_bed_abs",
                                      "hf_over_dp", "re_bulk"}
    for entry in on_disk.values():
        assert {"value", "reference", "tolerance", "unit", "pass"} <= set(entry)
    phi = m["phi_pois"]["value"]
    assert m["qp_over_qviscD"]["reference"] == pytest.approx(1.66 * phi ** 3.08)
    assert m["hm_over_dp"]["reference"] == pytest.approx(38.01 * phi ** 2.03)
    assert m["eps_bed_abs"]["reference"] == 0.62 and m["re_bulk"]["reference"] == 375
    assert m["hf_over_dp_eps_field"]["report_only"] and m["hf_over_dp_eps_field"]["reference"] == 15.0
    assert m["eps_bed_abs"]["pass"] is (abs(math.pi / 6 - 0.62) <= 0.03)
    s = c1.read_series(out / "series.h5")
    assert s["case"] == "case1a_test" and s["table2"] == "1a"
    assert s["qp"].shape == (4,) and s["Ux"].shape == (400,)
    assert s["scalars"]["hf"] == pytest.approx(known["ly"] - known["hb"], abs=0.02 * DP)


def test_a_flat_bed_of_the_users_own_is_held_to_the_regressions(tmp_path):
    """No Table 2 row: the DNS regressions at its measured Phi, h*/hf, eps_bed reported;
    the figures and the Table 2 comparison take it without a row."""
    from sedflow.analysis.figures import make_figures, table2_comparison, load_results
    known = make_run(tmp_path, "my_flat_bed")
    m = c1.write_case1(known["run"], tmp_path / "res" / "my_flat_bed")
    assert "hf_over_dp" not in m and "re_bulk" not in m and "phi_pois" not in m
    phi = m["qp_over_qviscD"]["phi_pois"]
    assert m["qp_over_qviscD"]["reference"] == pytest.approx(1.66 * phi ** 3.08)
    assert m["eps_bed_abs"]["reference"] == 0.60 and m["eps_bed_abs"]["report_only"]
    assert len(table2_comparison(load_results(tmp_path / "res"))) == 0
    assert "fig3a_flux" in make_figures(tmp_path / "res", tmp_path / "figs")


# ---------------------------------------------------------------- figures and report
@pytest.fixture
def results(tmp_path):
    """results/ with two Case 1 analyses of synthetic runs and a settling metrics.json."""
    runs, res = tmp_path / "runs", tmp_path / "results"
    for name, speeds in (("case1a_test", (0.0, 0.01, 0.02, 0.04)), ("case1b_test", (0.05, 0.05, 0.06, 0.07))):
        c1.write_case1(make_run(runs, name, speeds=speeds)["run"], res / name, name)
    (runs / "case1a_test" / "dem").mkdir()
    (runs / "case1a_test" / "dem" / "log.liggghts").write_text(
        "LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, compiled 2022-01-26 by buildd)\n")
    (res / "settling").mkdir()
    (res / "settling" / "metrics.json").write_text(json.dumps(
        {"terminal_velocity": {"value": 0.05, "reference": 0.1, "tolerance": 0.02, "unit": "m/s",
                               "pass": False}}))
    return tmp_path


def test_make_figures_writes_png_svg_csv(results, drawn):
    from sedflow.analysis.figures import make_figures
    out = results / "figures"
    made = make_figures(results / "results", out)
    assert set(made) == {"fig3a_flux", "fig4a_mobile_layer", "fig5a_velocity",
                         "fig5b_velocity_normalised", "fig_qp_time", "fig_drag_profile", "table2", "fig15_case1_transport"}
    for name, png in made.items():
        assert png.is_file() and (out / f"{name}.svg").is_file()
    for name in made.keys() - {"table2"}:            # every plot: labelled axes (y shared along a row) with data on them
        assert drawn[name] and drawn[name][0]["ylabel"] and all(a["xlabel"] and a["points"] > 0 for a in drawn[name]), \
            (name, drawn[name])
    assert drawn["fig3a_flux"][0]["xlabel"] == r"$\Phi_{Pois}$"
    table = (out / "table2.csv").read_text().splitlines()
    assert len(table) == 3 and "hf/dp_paper" in table[0] and table[1].startswith("case1a_test,1a")


def test_make_figures_with_one_case_and_with_none(results, tmp_path):
    import shutil
    from sedflow.analysis.figures import make_figures
    shutil.rmtree(results / "results" / "case1b_test")
    assert len(make_figures(results / "results", tmp_path / "one")) == 8
    assert make_figures(tmp_path / "nothing", tmp_path / "none") == {}


def test_report_is_self_contained_and_marks_failures(results):
    from sedflow.analysis.report import make_report
    html = make_report(results / "results", results / "report.html", runs_dir=results / "runs").read_text()
    assert "<img" in html and 'src="data:image/png;base64,' in html
    assert 'src="http' not in html and "href=" not in html          # nothing external
    assert html.count('class="fail"') >= 1 and "terminal_velocity" in html
    assert "LIGGGHTS-PUBLIC 3.8.0" in html and "12.5" in html        # log version, wall time
    short = html.split("<h2>What fell short</h2>")[1].split("<h2>")[0]
    assert "settling" in short and "terminal_velocity" in short
    assert "Sun &amp; Xiao (2016) Fig. 3a" in html
    # it names the results folder by its name, no path of the machine it was made on
    assert "from <code>results</code>" in html and str(results) not in html


def test_report_with_only_settling(tmp_path):
    from sedflow.analysis.report import make_report
    res = tmp_path / "results" / "settling"
    res.mkdir(parents=True)
    (res / "metrics.json").write_text(json.dumps(
        {"terminal_velocity": {"value": 0.1, "reference": 0.1, "tolerance": 0.02, "unit": "m/s",
                               "pass": True}}))
    html = make_report(tmp_path / "results", tmp_path / "r.html", runs_dir=tmp_path / "runs").read_text()
    assert "1 of 1 metrics pass" in html and "No figures" in html and "<img" not in html
    assert "86.25" not in html
    # published results alone (no run folders): the wall times come from their timing.json copy
    (res / "timing.json").write_text(json.dumps({"loop_wall_seconds": 86.25, "total_wall_seconds": 90.5}))
    html = make_report(tmp_path / "results", tmp_path / "r.html", runs_dir=tmp_path / "runs").read_text()
    assert "86.25" in html and "90.5" in html


def test_solid_fraction_profile_matches_dense_evaluation():
    rng = np.random.default_rng(1)
    y, r = rng.uniform(-0.5, 3.5, 200), rng.uniform(0.05, 0.4, 200)
    edges = np.sort(rng.uniform(0, 3, 40))
    h = edges[None, :] - y[:, None]
    u = np.clip(h, -r[:, None], r[:, None])
    dense = np.diff(math.pi * (r[:, None] ** 2 * u - u ** 3 / 3), axis=1).sum(axis=0)
    np.testing.assert_allclose(profiles.solid_fraction_profile(y, r, edges, 1.0, 1.0) * np.diff(edges),
                               dense, rtol=1e-12, atol=1e-15)


def test_block_stats_hand_values():
    # steady part: t >= 5 -> values 1..6 (6 samples) in 3 blocks: means 1.5, 3.5, 5.5
    t = np.arange(11.0)
    s = np.array([99, 99, 99, 99, 99, 1, 2, 3, 4, 5, 6], dtype=float)
    mean, err, blocks = windows.block_stats(t, s, 5.0, n_blocks=3)
    assert mean == pytest.approx(3.5)
    np.testing.assert_allclose(blocks, [1.5, 3.5, 5.5])
    # std of the block means (population) = sqrt(8/3), over sqrt(3 - 1)
    assert err == pytest.approx(math.sqrt(8 / 3) / math.sqrt(2))


def test_clear_fluid_drag_fraction():
    # layers of 1 m: grains (eps_s >= 1e-4) up to y = 2; drag 1, 1, 1 below, 2 in [2, 3]
    y_edges = np.arange(5.0)
    y = np.linspace(0.05, 3.95, 40)                       # particle slabs of 0.1 m
    eps = np.where(y < 2.0, 0.5, 0.0)
    drag = np.array([1.0, 1.0, 0.0, 2.0])
    assert profiles.clear_fluid_drag_fraction(y_edges, drag, y, eps) == pytest.approx(0.5)
    assert profiles.clear_fluid_drag_fraction(y_edges, np.array([1.0, 1.0, 0.0, 0.0]), y, eps) == 0.0


def test_reduced_runs_are_labelled_and_not_counted(tmp_path):
    from sedflow.analysis.report import collect_metrics, make_report, shortfalls
    res = tmp_path / "results"
    for case, t in (("case1b", 0.4), ("case1d", 3.0)):
        (res / case).mkdir(parents=True)
        (res / case / "metrics.json").write_text(json.dumps({
            "simulated_time": {"value": t, "reference": 3.0, "tolerance": 0.01, "unit": "s",
                               "pass": t >= 2.97},
            "hf_over_dp": {"value": 20.0, "reference": 15.0, "tolerance": 0.05, "unit": "-",
                           "pass": False}}))
    rows = collect_metrics(res)
    assert {r["case"] for r in rows if r["reduced"]} == {"case1b"}
    assert [(r["case"], r["metric"]) for r in shortfalls(rows)] == [("case1d", "hf_over_dp")]
    html = make_report(res, tmp_path / "r.html", runs_dir=tmp_path).read_text()
    assert "Reduced runs:</b> case1b" in html and "case1b <i>(reduced)</i>" in html


def test_settled_bed_packing_of_a_cubic_lattice():
    """sedflow settle's bed.json: spheres on a cubic lattice of spacing dp fill pi/6 of any
    whole number of layers (Eq. 8 over 3-6 dp), and the top layer (centres at 7.5 dp) holds
    <eps_s> = 0.10 where pi (r^2 - u^2) / dp^2 = 0.1: u = sqrt(0.25 - 0.1/pi) dp = 0.4671 dp,
    hb = 7.967 dp (to the profile's dp/10 slabs)."""
    from sedflow.settle import packing
    dp = 1e-3
    g = (np.arange(4) + 0.5) * dp
    _, y, _ = np.meshgrid(g, (np.arange(8) + 0.5) * dp, g, indexing="ij")
    p = packing(y.ravel(), np.full(y.size, dp / 2), dp, (4 * dp, 20 * dp, 4 * dp))
    assert p["eps_bed"] == pytest.approx(np.pi / 6, rel=1e-9)
    assert p["hb"] / dp == pytest.approx(7.5 + np.sqrt(0.25 - 0.1 / np.pi), abs=0.02)
