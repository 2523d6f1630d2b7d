"""Regime map: the placement of a case by hand and the regime rules."""
import json

import pytest

from sedflow.analysis.regime import observed_regime, place, regime_map, threshold_re
from sedflow.config import load_catalogue


def m(value):
    return {"value": value, "reference": 1.0, "tolerance": 1.0, "unit": "-", "pass": True}


def test_case1a_by_hand():
    """ug = sqrt(1.5 * 9.81 * 5e-4) = 0.0857759, Ga = ug dp / nu = 8.57759; measured hf = 15 dp
    = 7.5 mm: ub = 0.1171875 * 16 / 7.5 = 0.25 m/s, Re = hf ub / nu = 375 (closed channel),
    Phi_Pois = 6 * 375 / 8.57759^2 / 15^2 = 0.135916."""
    cfg = load_catalogue("config/cases.yaml")["case1a"]
    p = place(cfg, {"hf_over_dp": m(15.0), "qp_over_qviscD": m(2.8e-3)})
    assert p["Ga"] == pytest.approx(8.57759, rel=1e-5)
    assert p["Re"] == pytest.approx(375.0, rel=1e-9)
    assert p["phi_pois"] == pytest.approx(0.135916, rel=1e-5)
    assert (p["regime"], p["paper_regime"], p["hf_source"]) == ("flat bed in motion", "flat bed in motion", "measured")
    # the threshold curve passes through the point at its own Phi
    assert threshold_re(p["Ga"], 15.0, p["phi_pois"]) == pytest.approx(375.0, rel=1e-9)


def test_open_channel_doubles_the_height_scale():
    cfg = load_catalogue("config/cases.yaml")["case1a"]
    cfg["fluid"]["top"] = "slip"
    assert place(cfg, {"hf_over_dp": m(15.0)})["Re"] == pytest.approx(750.0, rel=1e-9)


@pytest.mark.parametrize("metrics, regime", [
    ({"qp_over_qviscD": m(0.0)}, "no motion"),
    ({"qp_over_qviscD": m(5e-5)}, "no motion"),
    ({"qp_over_qviscD": m(2e-4)}, "flat bed in motion"),
    ({"dune_height_over_dp": m(0.4), "qp_over_qviscD": m(0.1)}, "flat bed in motion"),
    ({"dune_height_over_dp": m(2.0)}, "small dune"),
    ({"dune_height_over_dp": m(7.0)}, "vortex dune"),
    ({"dune_height_over_dp": m(7.0), "suspended_fraction": m(0.3)}, "suspended"),
    ({"simulated_time": m(3.0)}, None),
])
def test_regime_rules(metrics, regime):
    assert observed_regime(metrics) == regime


def test_map_places_every_bed_case(tmp_path):
    cat = load_catalogue("config/cases.yaml")
    (tmp_path / "case1b").mkdir()
    (tmp_path / "case1b" / "metrics.json").write_text(json.dumps({"hf_over_dp": m(15.1), "qp_over_qviscD": m(0.03)}))
    pts = regime_map(cat, tmp_path)
    beds = [n for n, c in cat.items() if c["particles"]["placement"]["kind"] == "bed" and c["fluid"].get("mean_velocity")]
    assert sorted(pts) == sorted(beds)
    assert pts["case1b"]["regime"] == "flat bed in motion" and pts["case1c"]["regime"] is None
    assert pts["case1c"]["hf_source"] == "estimated"
