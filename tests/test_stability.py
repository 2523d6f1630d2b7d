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
    # the bound is the largest of the modes' needs, and the fastest mode sits at 2 pi l / 0.3098
    b = json.loads((tmp_path / "saturation_length.json").read_text())
    dp = 5e-4
    needs = [stability.least_saturation_length(2 * math.pi / (r["wavelength_dp"] * dp),
                                               (r["rate"] + 2 * r["uncertainty"]) / r["h_over_ub"],
                                               r["q0"], r["phi_b"], r["gdot"], r["nu"]) / dp
             for r in json.loads((tmp_path / "theory.json").read_text())]
    assert b["least_saturation_length_dp"] == pytest.approx(max(needs))
    if "fastest_wavelength_dp" in b:
        assert b["fastest_wavelength_dp"] == pytest.approx(2 * math.pi * max(needs) / 0.30983, rel=1e-4)


def test_the_fastest_mode_and_the_shortest_saturation_length_a_rate_allows():
    # (k l)* solves 4/3 (1 - r3 x)(1 + x^2) = x (r3 (1 + x^2) + 2 x (1 - r3 x)); by hand 0.30983
    x, r3 = stability.FASTEST_KL, math.sqrt(3)
    assert x == pytest.approx(0.30983, abs=1e-5)
    assert 4 / 3 * (1 - r3 * x) * (1 + x * x) == pytest.approx(x * (r3 * (1 + x * x) + 2 * x * (1 - r3 * x)))
    l, args = 0.005, (1e-6, 0.6, 80.0, 1.8e-5)
    lam = stability.fastest_wavelength(l)
    assert lam == pytest.approx(2 * math.pi * l / 0.30983, rel=1e-5)
    growth = [complex(dispersion(2 * math.pi / (f * lam), *args, l_sat=l)).real for f in (0.95, 1.0, 1.05)]
    assert growth[1] > max(growth[0], growth[2])
    # a rate of zero needs the neutral length; the l = 0 rate needs none; a rate below the
    # least Re s (at k l = sqrt 3) cannot be reached; in between Re s falls to the rate
    k = 2 * math.pi / 0.039
    assert stability.least_saturation_length(k, 0.0, *args) == pytest.approx(neutral_length(0.039), rel=1e-9)
    s0 = complex(dispersion(k, *args)).real
    assert stability.least_saturation_length(k, s0, *args) == 0.0
    assert stability.least_saturation_length(k, -s0, *args) == math.inf    # least Re s is -s0 / 2 (by hand)
    l_half = stability.least_saturation_length(k, -s0 / 4, *args)
    assert complex(dispersion(k, *args, l_sat=l_half)).real == pytest.approx(-s0 / 4, rel=1e-9)
