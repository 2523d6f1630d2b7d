"""The viscous-bedload linear stability (analysis/stability.py) against hand values."""
import json
import math
from pathlib import Path

import pytest

from sedflow.analysis import stability
from sedflow.analysis.stability import dispersion, neutral_length, stress_response

ROOT = Path(__file__).resolve().parent.parent


def test_the_lower_layer_stress_leads_the_crest_by_thirty_degrees():
    # k gdot / nu = 100 * 180 / 1.8e-5 = 1e9 m^-3: |T| = 3 Ai(0) * 1000 = 1065.084 1/m
    t = complex(stress_response(100.0, 180.0, 1.8e-5))
    assert abs(t) == pytest.approx(1065.084, rel=1e-6)
    assert math.degrees(math.atan2(t.imag, t.real)) == pytest.approx(30.0, abs=1e-9)


def test_growth_rate_and_speed_by_hand():
    # k n q0 |T| / phi_b = 100 * 3 * 1e-6 * 1065.084 / 0.6 = 0.532542 1/s; with l = 0,
    # s = 0.532542 exp(-i pi/3): growth 0.266271 1/s, speed 0.532542 sin(pi/3) / k
    s = complex(dispersion(100.0, 1e-6, 0.6, 180.0, 1.8e-5, n=3.0))
    assert s.real == pytest.approx(0.266271, rel=1e-5)
    assert -s.imag / 100.0 == pytest.approx(0.0046120, rel=1e-4)


def test_a_mode_is_neutral_at_its_neutral_saturation_length():
    lam = 0.039
    k = 2 * math.pi / lam
    l_c = neutral_length(lam)
    assert k * l_c == pytest.approx(1 / math.sqrt(3))
    assert abs(complex(dispersion(k, 1e-6, 0.6, 80.0, 1.8e-5, l_sat=l_c)).real) < 1e-12
    assert complex(dispersion(k, 1e-6, 0.6, 80.0, 1.8e-5, l_sat=1.1 * l_c)).real < 0     # longer l: decays
    assert complex(dispersion(k, 1e-6, 0.6, 80.0, 1.8e-5, l_sat=0.9 * l_c)).real > 0


def test_the_flat_beds_modes_are_judged_by_their_fit_alone(tmp_path):
    """The formation run's modes start in the bed's noise: a chance halving of one of them
    is not a decay (the committed records, rerun into tmp_path)."""
    from sedflow.analysis.growth import verdict
    docs = ROOT / "docs" / "validation"
    seeded = sorted((docs / "growth2a").glob("growth2a_lambda*"))
    stability.main(str(tmp_path), "case2a_formation_laptop", str(docs / "growth2a" / "growth.json"),
                   str(docs / "case2a_formation_laptop"), *map(str, seeded))
    rows = [r for r in json.loads((tmp_path / "theory.json").read_text()) if r["run"] == "case2a_formation_laptop"]
    assert len(rows) == 4
    assert all(r["verdict"] == verdict(r["rate"], r["uncertainty"]) for r in rows)
