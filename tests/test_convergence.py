"""The convergence table (analysis/convergence.py) from hand-made metrics, and the fluid's
solver settings reaching system/fvSolution."""
import json
from pathlib import Path

import yaml

from sedflow.analysis.convergence import convergence_rows, markdown
from sedflow.case import render
from sedflow.config import load_case

CATALOGUE = Path(__file__).resolve().parent.parent / "config" / "cases.yaml"


def _metrics(results: Path, case: str, qp: float, hm: float) -> None:
    (results / case).mkdir(parents=True)
    m = {"qp_over_qviscD": {"value": qp, "stderr": 0.1 * qp, "window": [0.5, 1.0]},
         "hm_over_dp": {"value": hm}, "hf_over_dp": {"value": 15.0}, "eps_bed_abs": {"value": 0.6}}
    (results / case / "metrics.json").write_text(json.dumps(m))


def _with_implicit(tmp_path) -> Path:
    """The catalogue plus 1b-named implicit members on grains placed at random: the input
    check refuses the implicit drag for a bed, and the table still compares treatments."""
    doc = yaml.safe_load(CATALOGUE.read_text())
    doc["cases"]["conv1b_implicit"] = {
        "extends": "_conv1b", "coupling": {"fluid_drag": "implicit"},
        "particles": {"placement": {"kind": "random", "region": [0, 0.016, 0, 0.016, 0, 0.008]}},
        "sweep": {"coupling.dem_steps_per_exchange": [10, 5]}, "sweep_label": "n"}
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_rows_compare_each_run_with_its_reference_and_the_treatments(tmp_path):
    results, runs = tmp_path / "results", tmp_path / "runs"
    _metrics(results, "conv1b_explicit_n10", 0.030, 3.0)
    _metrics(results, "conv1b_explicit_n5", 0.033, 3.0)
    _metrics(results, "conv1b_implicit_n5", 0.0363, 2.4)      # flux 1.10x (on the edge), hm 0.8x
    (runs / "conv1b_implicit_n10" / "output").mkdir(parents=True)
    (runs / "conv1b_implicit_n10" / "output" / "failure.json").write_text(
        json.dumps({"type": "DEMError", "message": "grains were lost: 9341 -> 5646; LIGGGHTS log: x"}))
    cases = ["conv1b_explicit_n10", "conv1b_explicit_n5", "conv1b_implicit_n10", "conv1b_implicit_n5",
             "conv1b_explicit_n2"]
    rows = {r["case"]: r for r in convergence_rows(_with_implicit(tmp_path), results, runs, cases)}
    assert rows["conv1b_explicit_n5"]["dem_steps"] == 5 and rows["conv1b_explicit_n5"]["drag"] == "explicit"
    assert abs(rows["conv1b_explicit_n5"]["vs_reference"]["qp_over_qviscD"] - 1.1) < 1e-12
    ie = rows["conv1b_implicit_n5"]["implicit_over_explicit"]
    assert abs(ie["qp_over_qviscD"] - 1.1) < 1e-12 and abs(ie["hm_over_dp"] - 0.8) < 1e-12
    assert ie["agree"] is False                                # hm 20 % off
    assert rows["conv1b_implicit_n10"]["status"] == "failed"
    assert rows["conv1b_implicit_n10"]["why"] == "DEMError: grains were lost: 9341 -> 5646"
    assert rows["conv1b_explicit_n2"]["status"] == "not run"
    table = markdown(list(rows.values()))
    assert "**not within 10 %**" in table and "failed: DEMError" in table
    assert table.count("\n") == len(cases) + 2


def test_solver_settings_are_rendered(tmp_path):
    render(load_case(CATALOGUE, "case1b", {"fluid": {"correctors": 1, "momentum_predictor": False,
                                                       "p_tolerance": 1e-7}}), tmp_path / "run")
    text = (tmp_path / "run" / "fluid" / "system" / "fvSolution").read_text()
    assert "nCorrectors     1;" in text and "momentumPredictor no;" in text and "tolerance 1e-07;" in text
    props = (tmp_path / "run" / "fluid" / "constant" / "couplingProperties").read_text()
    assert "sendDUDt        false;" in props     # case1b has no added mass


def test_a_model_term_run_is_its_own_row_against_the_flows_default(tmp_path):
    results, runs = tmp_path / "results", tmp_path / "runs"
    _metrics(results, "conv1b_explicit_n10", 0.030, 3.0)
    _metrics(results, "conv1b_graded", 0.024, 3.3)
    cases = ["conv1b_explicit_n10", "conv1b_eps_f_drive", "conv1b_graded", "conv1b_pipelined"]
    rows = {r["case"]: r for r in convergence_rows(CATALOGUE, results, runs, cases)}
    assert [rows[c]["variant"] for c in cases] == ["", "driving gradient eps_f", "graded y", "pipelined order"]
    # against the default, not against itself (same interval, Ny and drag)
    assert abs(rows["conv1b_graded"]["vs_reference"]["qp_over_qviscD"] - 0.8) < 1e-12
    assert abs(rows["conv1b_graded"]["vs_reference"]["hm_over_dp"] - 1.1) < 1e-12
    assert "| graded y |" in markdown(list(rows.values()))
