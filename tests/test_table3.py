"""Table 3 side by side (analysis/table3.py): the paper's numbers as data, the seeded runs
labelled seeded (and reduced), then the formation runs labelled with how far they got."""
import json

from sedflow.analysis import table3
from sedflow.analysis.references import TABLE3, TABLE3_COLUMNS, TABLE3_SOURCE
from sedflow.cli import main


def m(value, reference=1.0, **extra):
    return {"value": value, "reference": reference, "tolerance": 0.5, "unit": "-", "pass": False, **extra}


def result(folder, name, start, reduced, kind="small_dune"):
    (folder / name).mkdir(parents=True)
    metrics = {"dune_height_over_dp": m(0.8, 2.0, crest_to_trough=1.9, seeded=2.0, settled=1.8),
               "wavelength_over_dp": m(156.0, 156.0),
               "migration_speed_over_ub": m(0.0051, 0.004, uncertainty=0.0004),
               "crest_travel_dp": m(4.2, 3.0), "exner_ratio": m(1.1, 1.0, uncertainty=0.2),
               "simulated_time": m(1.2, 10.0, start=start, kind=kind, reduced=reduced)}
    (folder / name / "metrics.json").write_text(json.dumps(metrics))


def test_paper_numbers_with_their_source():
    assert TABLE3["small_dune"]["migration"] == {"paper CFD-DEM": 0.004, "DNS": 0.011, "experiment": (0.0024, 0.01)}
    assert TABLE3["vortex_dune"]["height"]["experiment"] == (4.0, 8.0)
    assert TABLE3["vortex_dune"]["wavelength"]["DNS"] == 153.6
    assert "Table 3" in TABLE3_SOURCE and set(TABLE3_COLUMNS) == {"paper CFD-DEM", "DNS", "experiment"}
    assert table3.paper_value("vortex_dune", "migration", "experiment") == 0.02


def test_seeded_runs_first_then_the_formation_runs_with_how_far_they_got(tmp_path):
    result(tmp_path, "case2a_seeded_laptop", "seeded", True)
    result(tmp_path, "case2a_formation_laptop", "formation", True)
    rows = table3.table3_rows(tmp_path)
    assert [r["case"] for r in rows] == ["case2a_seeded_laptop (seeded, reduced)"] * 3 + \
        ["case2a_formation_laptop (formation, reduced, 1.2 s of 10 s)"] * 3
    speed = next(r for r in rows if r["quantity"] == "migration speed (ub)")
    assert (speed["sedflow"], speed["paper CFD-DEM"], speed["DNS"], speed["experiment"]) == \
        ("0.0051 ± 0.0004", "0.004", "0.011", "0.0024-0.01")
    heights = [r["sedflow"] for r in rows if r["quantity"] == "dune height (dp)"]
    assert heights[0].endswith("seeded 2, settled 1.8") and "seeded" not in heights[1]
    assert [r["sedflow"] for r in rows if r["quantity"] == "wavelength (dp)"][1] == "156 (the bed's dominant mode)"
    more = {r["quantity"]: r["sedflow"] for r in table3.morphodynamic_rows(tmp_path)}
    assert more["Exner ratio c(1-n)H_d/Δq"] == "1.1 ± 0.2" and more["reattachment (dune heights)"] == "not measured"
    assert {r["case"] for r in table3.morphodynamic_rows(tmp_path)} == {"case2a_seeded_laptop (seeded, reduced)"}
    assert main(["table3", str(tmp_path), str(tmp_path / "table3.md")]) == 0
    md = (tmp_path / "table3.md").read_text()
    assert "| case2a_seeded_laptop (seeded, reduced) | dune height (dp) | 1.9 crest to trough" in md
    assert "| case2a_formation_laptop (formation, reduced, 1.2 s of 10 s) | wavelength (dp) |" in md
    assert "Formation runs (from a flat bed; in the table after the seeded ones)" in md
    assert "case2a_formation_laptop (1.2 s of 10 s)" in md
