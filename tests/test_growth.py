"""The growth table of seeded-sinusoid runs (analysis/growth.py) from their metrics."""
import json
import math

import pytest

from sedflow.analysis import growth


def _metrics(folder, wavelength_dp, rate, unc):
    folder.mkdir()
    (folder / "metrics.json").write_text(json.dumps({
        "amplitude_growth_rate": {"value": 0.1, "per_second": 1.0, "seeded_mode_rate": rate, "seeded_mode_uncertainty": unc,
                                  "seeded_mode_wavelength_dp": wavelength_dp, "seeded_mode_amplitude_first_dp": 0.2,
                                  "seeded_mode_amplitude_last_dp": 0.1},
        "migration_speed_over_ub": {"seeded_mode_speed": 0.01, "seeded_mode_uncertainty": 0.002},
        "crest_travel_dp": {"window": [0.2, 2.0]}}))
    return folder


def test_rows_by_wavelength_and_the_two_uncertainty_verdict(tmp_path):
    dirs = [_metrics(tmp_path / "a", 26.0, 0.05, 0.02), _metrics(tmp_path / "b", 78.0, -0.02, 0.009),
            _metrics(tmp_path / "c", 39.0, 0.01, 0.01)]
    rows = growth.growth_rows(dirs)
    assert [r["wavelength_dp"] for r in rows] == [78.0, 39.0, 26.0]
    assert [r["verdict"] for r in rows] == ["decays", "steady within the noise", "grows"]
    growth.main(str(tmp_path / "out"), *map(str, dirs))
    assert json.loads((tmp_path / "out" / "growth.json").read_text()) == rows
    assert "| b | 78 | -0.0200 ± 0.0090 | -0.0385 |" in (tmp_path / "out" / "table.md").read_text()
    assert rows[0]["rate_first_last"] == pytest.approx(0.1 * math.log(0.5) / 1.8)   # H/ub 0.1 s
    assert growth.verdict(0.02, 0.01) == "steady within the noise" and growth.verdict(0.021, 0.01) == "grows"
    assert growth.verdict(-0.06, 0.09, 0.23, 0.001).startswith("decays into") and \
        growth.verdict(0.01, 0.09, 0.1, 0.3).startswith("grows (")
    with pytest.raises(FileNotFoundError):
        growth.growth_rows([tmp_path / "missing"])
