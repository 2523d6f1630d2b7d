"""The mobile layer (analysis/mobile_layer.py) on hand-built grains with known answers."""
from __future__ import annotations

import math

import numpy as np
import pytest

from sedflow.analysis import case1 as c1
from sedflow.analysis import mobile_layer as ml
from sedflow.analysis import references

DP = 1.0


def columns(speeds, n=4):
    """One record of an n x n simple cubic lattice of touching spheres (dp 1), layer k
    centred at k + 1/2, moving in x at speeds[k]: (x (1, N, 3), v (1, N, 3), r (N,))."""
    i, k, j = np.meshgrid(np.arange(n), np.arange(len(speeds)), np.arange(n), indexing="ij")
    x = (np.stack([i, k, j], axis=-1).reshape(-1, 3) + 0.5) * DP
    v = np.zeros_like(x)
    v[:, 0] = np.asarray(speeds)[np.floor(x[:, 1]).astype(int)]
    return x[None], v[None], np.full(x.shape[0], DP / 2)


SPEEDS = [0.0] * 6 + [0.002, 0.008, 0.03, 0.1]         # layers 0..9, m/s


def test_particle_velocity_profile_is_the_layer_speed():
    x, v, r = columns(SPEEDS)
    edges = np.arange(11.0)                            # one slab per layer
    np.testing.assert_allclose(ml.particle_velocity_profile(x, v, r, edges, 4, 4), SPEEDS, atol=1e-15)
    fine = np.linspace(0, 10, 101)                     # dp/10 slabs: each inside one layer
    np.testing.assert_allclose(ml.particle_velocity_profile(x, v, r, fine, 4, 4),
                               np.repeat(SPEEDS, 10), atol=1e-15)


def test_ku2014_thickness_by_hand():
    """Um_f 1 m/s: the level is 0.005 m/s. Going down from hb = 9.75, the first centre below
    it is layer 6's (y 6.5, 0.002); layer 7's (y 7.5) has 0.008: y_m = 6.5 + 0.003/0.006 = 7.0,
    hm = 9.75 - 7.0 = 2.75."""
    y = np.arange(10) + 0.5
    assert ml.mobile_layer_thickness_ku2014(y, np.array(SPEEDS), hb=9.75, um=1.0) == pytest.approx(2.75)
    # slower grains at the interface than the level: no mobile layer
    assert ml.mobile_layer_thickness_ku2014(y, np.array(SPEEDS), hb=9.75, um=100.0) == 0.0
    # every layer faster than the level: the whole bed under hb
    assert ml.mobile_layer_thickness_ku2014(y, np.full(10, 0.1), hb=9.75, um=1.0) == pytest.approx(9.25)
    # no grain above y 9.5 (NaN): the interface above the last sample takes the last value
    above = np.append(SPEEDS, np.nan)
    assert ml.mobile_layer_thickness_ku2014(np.arange(11) + 0.5, above, hb=10.2, um=1.0) == pytest.approx(3.2)


def test_velocity_decay_length_by_hand():
    # up_x = 0.2 exp(-(hb - y)/0.3 mm) under hb = 8 mm, zero deep down; level 0.005 Um_f with
    # Um_f 1 m/s: the profile reaches it at depth 0.3 ln(0.2/0.005) = 1.107 mm, and the fit
    # over 0.25 mm to there returns the 0.3 mm; hm_ku2014 = lam ln(U/level) by the same numbers
    y = np.linspace(0.0, 0.01, 201)
    depth = 0.008 - y
    up = np.where(depth >= 0, 0.2 * np.exp(-depth / 3e-4), 0.2)
    up[depth > 1.5e-3] = 0.0
    assert ml.velocity_decay_length(y, up, 0.008, 0.005, 2.5e-4) == pytest.approx(3e-4, rel=1e-6)
    assert ml.mobile_layer_thickness_ku2014(y, up, 0.008, 1.0) == pytest.approx(3e-4 * math.log(40), rel=1e-3)
    assert math.isnan(ml.velocity_decay_length(y, up, 0.008, 0.5, 2.5e-4))   # slower than level at hb


def test_weighting_is_by_volume_and_pooled_over_records():
    """A slab holding a sphere of r 1 at 9 m/s and one of r 2 at rest: the volume-weighted
    mean is 9 * 1 / (1 + 8) = 1 (a mean over grains would give 4.5). Over two records, one
    sphere at 3 m/s, then two at rest: pooled 3 / 3 = 1 (the mean of the records' means: 1.5)."""
    edges = np.array([-3.0, 3.0])
    x = np.zeros((1, 2, 3))
    v = np.array([[[9.0, 0, 0], [0.0, 0, 0]]])
    assert ml.particle_velocity_profile(x, v, np.array([1.0, 2.0]), edges, 10, 10)[0] == pytest.approx(1.0)
    heights = np.array([[0.0, 50.0, 50.0],           # record 1: grain 0 in the slab, at 3 m/s
                        [50.0, 0.0, 0.0]])            # record 2: grains 1 and 2 in it, at rest
    x3 = np.zeros((2, 3, 3))
    x3[:, :, 1] = heights
    v3 = np.zeros((2, 3, 3))
    v3[0, 0, 0] = 3.0
    prof = ml.particle_velocity_profile(x3, v3, np.ones(3), edges, 10, 10)
    assert prof[0] == pytest.approx(3.0 / 3.0)
    empty = ml.particle_velocity_profile(x3, v3, np.ones(3), np.array([10.0, 20.0]), 10, 10)
    assert np.isnan(empty[0])                          # no grain ever there


def test_only_streamwise_motion_counts():
    """Grains that rattle across the stream (|up| large, up,x 0) are in the present
    layer (|up| > threshold) but not in the KU2014 one (mean streamwise velocity)."""
    x, v, r = columns([0.0] * 10)
    v[0, :, 1] = np.where(x[0, :, 1] > 5, 0.5, 0.0)   # layers 5..9 jitter vertically
    edges = np.arange(11.0)
    out = ml.mobile_layer(np.repeat(x, 2, 0), np.repeat(v, 2, 0), r, np.ones(r.size, bool),
                          edges, 4, 4, um=1.0, hb=9.75)
    assert out["hm_ku2014"] == 0.0 and out["hm"] > 4


def test_mobile_layer_of_records_and_its_blocks():
    """Ten identical records of the lattice: hm_ku2014 2.75 (above), no scatter over blocks;
    the frozen bottom layer (mobile False) is in up_x, not in eps_s_moving."""
    x, v, r = columns(SPEEDS)
    x, v = np.repeat(x, 10, 0), np.repeat(v, 10, 0)
    mobile = x[0, :, 1] > 1
    out = ml.mobile_layer(x, v, r, mobile, np.arange(11.0), 4, 4, um=1.0, hb=9.75)
    assert out["hm_ku2014"] == pytest.approx(2.75) and out["hm_ku2014_err"] == 0.0
    assert out["up_x"][0] == 0.0 and out["eps_s_moving"][0] == 0.0
    np.testing.assert_allclose(out["eps_s_moving"][7:], math.pi / 6)      # layers 7..9 > 0.005
    # the present definition, by hand: grains faster than 0.005 m/s (layers 7..9) are moving,
    # eps_s_moving pi/6 at y 7.5 and 0 at y 6.5; going down from hb 9.75 it falls below 0.01
    # at y_m = 6.5 + 0.01 / (pi/6) = 6.5191: hm = 9.75 - 6.5191 = 3.2309
    assert out["hm"] == pytest.approx(9.75 - (6.5 + 0.01 / (math.pi / 6)), rel=1e-9)
    assert out["hm"] == pytest.approx(3.2309, abs=1e-4)


def test_fit_exponent():
    phi = np.array([0.1, 0.2, 0.4, 0.8])
    assert ml.fit_exponent(phi, references.hm_regression(phi)) == pytest.approx(2.03)
    assert ml.fit_exponent(phi, 3 * phi) == pytest.approx(1.0)
    assert ml.fit_exponent([0.1, 0.2, 0.3], [0.0, 1.0, 3.0]) == pytest.approx(math.log(3) / math.log(1.5))
    assert math.isnan(ml.fit_exponent([0.2, 0.2], [1.0, 2.0]))


def test_case1_series_metrics():
    phi = [0.14, 0.27, 0.43]
    cases = [{"name": f"case1{k}", "table2": k, "scalars": {"phi_pois": p, "dp": 2.0,
              "hm": 2.0 * float(references.hm_regression(p)), "hm_ku2014": 2.0 * p}}
             for k, p in zip("abc", phi)]
    m = ml.case1_series_metrics(cases)
    assert m["hm_over_dp_fit_exponent"]["value"] == pytest.approx(2.03)
    assert m["hm_over_dp_fit_exponent"]["pass"] and not m["hm_over_dp_fit_exponent"]["report_only"]
    ku = m["hm_over_dp_ku2014_fit_exponent"]
    assert ku["value"] == pytest.approx(1.0) and not ku["pass"] and ku["report_only"]
    assert ku["cases"] == ["case1a", "case1b", "case1c"]
    assert "regression_beyond_bed" not in ku                # no case has hm_bound
    for c, bound in zip(cases, (10.0, 10.0, 3.0)):     # 1c: 38.01*0.43^2.03 * dp 2 = 13.7 > 3
        c["scalars"]["hm_bound"] = bound
    assert ml.case1_series_metrics(cases)["hm_over_dp_fit_exponent"]["regression_beyond_bed"] == ["case1c"]
    del cases[0]["scalars"]["hm_ku2014"]                # a series written before up_x
    assert set(ml.case1_series_metrics(cases)) == {"hm_over_dp_fit_exponent"}
    assert ml.case1_series_metrics(cases[:1]) == {}


def test_case1_analysis_writes_the_ku2014_layer_and_the_report_its_exponent(tmp_path):
    """make_run's lattice: layers 8 and 9 move, at 0.02 then 0.04 m/s over the steady
    records (pooled 0.03), under a flow of Um_f 0.2 (level 0.001). On dp/10 slabs the
    centres either side of layer 8's bottom are 7.95 dp (0) and 8.05 dp (0.03):
    y_m = 7.95 dp + 0.1 dp * 0.001 / 0.03."""
    from test_analysis import DP as DP_RUN, make_run
    from sedflow.analysis.report import make_report
    runs, res = tmp_path / "runs", tmp_path / "results"
    for name, um in (("case1a_x", 0.2), ("case1b_x", 0.3)):
        c1.write_case1(make_run(runs, name, um=um)["run"], res / name, name)
    known = make_run(tmp_path / "again", um=0.2)
    s = c1.read_series(res / "case1a_x" / "series.h5")
    y_m = 7.95 * DP_RUN + 0.1 * DP_RUN * (0.005 * s["scalars"]["Um_f"]) / 0.03
    assert s["scalars"]["hm_ku2014"] == pytest.approx(s["scalars"]["hb"] - y_m, rel=1e-9)
    assert s["scalars"]["hb"] == pytest.approx(known["hb"], abs=0.02 * DP_RUN)
    assert s["up_x"].shape == s["y"].shape and np.nanmax(s["up_x"]) == pytest.approx(0.03)
    import json
    m = json.loads((res / "case1a_x" / "metrics.json").read_text())
    assert m["hm_over_dp_ku2014"]["report_only"] and "report_only" not in m["hm_over_dp"]
    assert m["hm_over_dp_ku2014"]["value"] == pytest.approx(s["scalars"]["hm_ku2014"] / DP_RUN)
    html = make_report(res, tmp_path / "r.html", runs_dir=runs).read_text()
    assert "case1_series" in html and "hm_over_dp_fit_exponent" in html
    assert "hm_over_dp_ku2014_fit_exponent" in html
