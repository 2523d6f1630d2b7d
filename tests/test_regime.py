"""Regime map: the placement of a case by hand and the regime rules."""
import json

import pytest

from sedflow.analysis.regime import observed_regime, place, regime_map, threshold_re, write_regime_map
from sedflow.config import load_catalogue


def m(value, **extra):
    return {"value": value, "reference": 1.0, "tolerance": 0.1, "unit": "-", "pass": True, **extra}


GA = 8.57759


def test_case1a_by_hand():
    """ug = sqrt(1.5 * 9.81 * 5e-4) = 0.0857759, Ga = ug dp / nu = 8.57759; measured hf = 15 dp
    = 7.5 mm: ub = 0.1171875 * 16 / 7.5 = 0.25 m/s, Re = hf ub / nu = 375 (closed channel),
    Phi_Pois = 6 * 375 / 8.57759^2 / 15^2 = 0.135916."""
    cfg = load_catalogue("config/cases.yaml")["case1a"]
    p = place(cfg, {"hf_over_dp": m(15.0), "qp_over_qviscD": m(2.8e-3)})
    assert p["Ga"] == pytest.approx(8.57759, rel=1e-5)
    assert p["Re"] == pytest.approx(375.0, rel=1e-9)
    assert p["phi_pois"] == pytest.approx(0.135916, rel=1e-5)
    assert (p["regime"], p["paper_regime"], p["hf_source"]) == ("in motion, shape not measured", "flat bed in motion",
                                                                "measured")
    assert p["evidence"]["q_star"] == pytest.approx(2.8e-3 * p["Ga"], rel=1e-12)
    # the threshold curve passes through the point at its own Phi
    assert threshold_re(p["Ga"], 15.0, p["phi_pois"]) == pytest.approx(375.0, rel=1e-9)


def test_open_channel_doubles_the_height_scale():
    cfg = load_catalogue("config/cases.yaml")["case1a"]
    cfg["fluid"]["top"] = "slip"
    assert place(cfg, {"hf_over_dp": m(15.0)})["Re"] == pytest.approx(750.0, rel=1e-9)


MOVING = {"transport_rate_q_star": m(0.01)}


@pytest.mark.parametrize("metrics, regime", [
    ({"qp_over_qviscD": m(0.0)}, "no motion"),
    ({"qp_over_qviscD": m(5e-6)}, "no motion"),                 # q* = 4.3e-5
    ({"qp_over_qviscD": m(2e-5)}, "in motion, shape not measured"),   # q* = 1.7e-4
    ({"transport_rate_q_star": m(5e-5), "dune_height_over_dp": m(2.0)}, "no motion"),
    ({**MOVING, "dune_height_over_dp": m(0.4, crest_to_trough=1.2)}, "flat bed in motion"),
    ({**MOVING, "dune_height_over_dp": m(0.8, crest_to_trough=2.0)}, "small dune"),
    ({**MOVING, "dune_height_over_dp": m(2.9, crest_to_trough=7.0)}, "vortex dune"),
    ({**MOVING, "dune_height_over_dp": m(2.9, crest_to_trough=7.0),
      "reattachment_over_height": m(0.0, separated=False)}, "small dune"),
    ({**MOVING, "dune_height_over_dp": m(0.8, crest_to_trough=2.0),
      "reattachment_over_height": m(5.0, separated=True)}, "vortex dune"),
    ({**MOVING, "dune_height_over_dp": m(0.8, crest_to_trough=2.0),
      "amplitude_growth_rate": m(-0.05, uncertainty=0.01)}, "decaying bed form"),
    ({**MOVING, "dune_height_over_dp": m(0.8, crest_to_trough=2.0),
      "amplitude_growth_rate": m(-0.05, uncertainty=0.04)}, "small dune"),   # not significant
    ({**MOVING, "dune_height_over_dp": m(2.9, crest_to_trough=7.0), "suspended_fraction": m(0.3)}, "suspended"),
    ({"suspended_fraction": m(0.05), "transport_rate_q_star": m(0.16)}, "in motion, shape not measured"),
])
def test_regime_rules(metrics, regime):
    assert observed_regime(metrics, GA)[0] == regime


@pytest.mark.parametrize("metrics", [
    {"simulated_time": m(3.0)},
    {"dune_height_over_dp": m(2.0)},                     # a dune, but no flux measured
    {"hf_over_dp": m(15.0), "dune_height_over_dp": m(0.1)},
])
def test_a_missing_flux_is_not_measured_never_no_motion(metrics):
    regime, why = observed_regime(metrics, GA)
    assert regime == "not measured" and why["q_star"] is None


def test_map_places_every_bed_case(tmp_path):
    cat = load_catalogue("config/cases.yaml")
    (tmp_path / "case1b").mkdir()
    (tmp_path / "case1b" / "metrics.json").write_text(json.dumps({"hf_over_dp": m(15.1), "qp_over_qviscD": m(0.03)}))
    pts = regime_map(cat, tmp_path)
    beds = [n for n, c in cat.items() if c["particles"]["placement"]["kind"] == "bed" and c["fluid"].get("mean_velocity")]
    assert sorted(pts) == sorted(beds)
    assert pts["case1b"]["regime"] == "in motion, shape not measured" and pts["case1c"]["regime"] == "not run"
    assert pts["case1c"]["hf_source"] == "estimated" and pts["case1c"]["source"] is None


def test_the_longest_run_of_a_case_is_the_one_placed(tmp_path):
    """results/ holds a 0.4 s case1a, docs/validation a 3 s one: the map takes the 3 s run,
    and says where it came from."""
    cat = load_catalogue("config/cases.yaml")
    for folder, t, q in (("results", 0.4, 1e-6), ("committed", 3.0, 2.9e-3)):
        (tmp_path / folder / "case1a").mkdir(parents=True)
        (tmp_path / folder / "case1a" / "metrics.json").write_text(json.dumps(
            {"simulated_time": m(t), "qp_over_qviscD": m(q), "hf_over_dp": m(15.6)}))
    pts = regime_map(cat, [tmp_path / "results", tmp_path / "committed"])
    assert pts["case1a"]["source"] == str(tmp_path / "committed")
    assert pts["case1a"]["evidence"]["q_star"] == pytest.approx(2.9e-3 * pts["case1a"]["Ga"])


def test_committed_case1_runs_are_placed_from_their_current_metrics(tmp_path):
    """The committed Case 1 runs (docs/validation/case1x, 10 DEM steps per exchange, 3 s):
    each point carries its own metrics.json's flux, q* = qp/qviscD x Ga (case1a's Ga
    8.57759 by hand, test_case1a_by_hand), none is 'no motion'. The twin that must differ:
    the same metrics with case1a's flux set to 0 and case1b's x 10 move those two points,
    and only them (a map that kept copied values would not move)."""
    pts = write_regime_map("config/cases.yaml", ["docs/validation"], tmp_path)
    assert pts["case1a"]["Ga"] == pytest.approx(GA, rel=1e-5)
    for c in "abcdefg":
        mets = json.loads(open(f"docs/validation/case1{c}/metrics.json").read())
        p = pts[f"case1{c}"]
        assert p["source"] == "docs/validation" and p["regime"] == "in motion, shape not measured"
        assert p["evidence"]["q_star"] == pytest.approx(mets["qp_over_qviscD"]["value"] * p["Ga"], rel=1e-12)
        assert p["Re"] == pytest.approx(mets["re_bulk"]["value"], rel=1e-12)
    assert (tmp_path / "fig2_regime_map.png").exists() and json.loads((tmp_path / "regime.json").read_text()) == pts
    twin = tmp_path / "twin"
    for c in "abcdefg":
        mets = json.loads(open(f"docs/validation/case1{c}/metrics.json").read())
        mets["qp_over_qviscD"]["value"] *= {"a": 0.0, "b": 10.0}.get(c, 1.0)
        (twin / f"case1{c}").mkdir(parents=True)
        (twin / f"case1{c}" / "metrics.json").write_text(json.dumps(mets))
    moved = regime_map(load_catalogue("config/cases.yaml"), [twin])
    assert moved["case1a"]["regime"] == "no motion" and moved["case1a"]["evidence"]["q_star"] == 0.0
    assert moved["case1b"]["evidence"]["q_star"] == pytest.approx(10 * pts["case1b"]["evidence"]["q_star"], rel=1e-12)
    for c in "cdefg":
        assert (moved[f"case1{c}"]["regime"], moved[f"case1{c}"]["evidence"]) == \
            (pts[f"case1{c}"]["regime"], pts[f"case1{c}"]["evidence"])
