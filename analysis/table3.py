"""Table 3 of Sun & Xiao (2016) side by side with sedflow's dune runs: the paper's
numbers (references.TABLE3, with where each column comes from), the rows of the comparison
from results/<case>/metrics.json, and docs/validation/table3.md. A seeded run starts from a
dune carved into the bed: it measures how a dune of Table 3's size moves and keeps its
shape, not how one forms, and is labelled so ("seeded", plus "reduced" where its box,
grains or time are cut); formation runs (from a flat bed) follow, labelled with the time
they have run of their reference, never as seeded ones.

python -m sedflow.analysis.table3 RESULTS_DIR OUT_MD   (or `sedflow table3 ...`)
"""
from __future__ import annotations

import json
from pathlib import Path

from sedflow.analysis.metrics import is_reduced
from sedflow.analysis.references import REATTACHMENT  # noqa: F401 (the dune analyses' import)
from sedflow.analysis.references import TABLE3 as PAPER
from sedflow.analysis.references import TABLE3_COLUMNS as COLUMNS
from sedflow.analysis.references import TABLE3_SOURCE as SOURCE

__all__ = ["QUANTITIES", "dune_cases", "morphodynamic_rows", "paper_value", "start_label", "table3_markdown",
           "table3_rows", "write_table3"]

QUANTITIES = {"height": "dune height (dp)", "wavelength": "wavelength (dp)", "migration": "migration speed (ub)"}


def paper_value(kind: str, quantity: str, column: str = "paper CFD-DEM") -> float:
    v = PAPER[kind][quantity][column]
    return 0.5 * (v[0] + v[1]) if isinstance(v, tuple) else v


def _fmt(v, digits: int = 4) -> str:
    if v is None:
        return "-"
    if isinstance(v, tuple):
        return f"{v[0]:g}-{v[1]:g}"
    return f"{v:.{digits}g}" if isinstance(v, float) else str(v)


def _pm(m: dict | None) -> str:
    """'value +- uncertainty' of a metric (or '-')."""
    if not m:
        return "not measured"
    if m.get("separated") is False:
        return "no separation"
    u = m.get("uncertainty")
    return _fmt(m["value"], 3) + (f" ± {_fmt(u, 2)}" if u is not None else "")


def start_label(metrics: dict) -> str:
    """'seeded' or 'formation', plus ', reduced' where the run is cut."""
    t = metrics.get("simulated_time", {})
    return t.get("start", "formation") + (", reduced" if is_reduced(metrics) else "")


def dune_cases(results_dir: Path) -> list[dict]:
    """Every results_dir/<case>/metrics.json of a dune analysis: name, kind, metrics, label."""
    out = []
    for f in sorted(Path(results_dir).glob("*/metrics.json")):
        m = json.loads(f.read_text())
        if "dune_height_over_dp" not in m:
            continue
        kind = m["simulated_time"].get("kind") or ("small_dune" if m["dune_height_over_dp"]["reference"] < 4
                                                   else "vortex_dune")
        out.append({"name": f.parent.name, "kind": kind, "metrics": m, "label": start_label(m)})
    return out


def table3_rows(results_dir: Path) -> list[dict]:
    """One row per (dune run, quantity): sedflow's value beside the three paper columns;
    the seeded runs first, then the formation runs (from a flat bed) with how far they got."""
    rows = []
    cases = dune_cases(results_dir)
    for c in sorted(cases, key=lambda c: not c["label"].startswith("seeded")):
        m, seeded = c["metrics"], c["label"].startswith("seeded")
        h, t = m["dune_height_over_dp"], m["simulated_time"]
        ours = {"height": f"{_fmt(h['crest_to_trough'], 3)} crest to trough ({_fmt(h['value'], 3)} as √2 rms h′)"
                          + (f"; seeded {_fmt(h.get('seeded'), 3)}, settled {_fmt(h.get('settled'), 3)}" if seeded
                             else ""),
                "wavelength": f"{_fmt(m['wavelength_over_dp']['value'], 3)} "
                              + ("(seeded: the box)" if seeded else "(the bed's dominant mode)"),
                "migration": _pm(m.get("migration_speed_over_ub"))}
        label = c["label"] if seeded else f"{c['label']}, {t['value']:.3g} s of {t['reference']:g} s" + (
            f" = {t['in_H_over_ub']:.0f} H/ub of its flow" if "in_H_over_ub" in t else "")
        for q, name in QUANTITIES.items():
            rows.append({"case": f"{c['name']} ({label})", "quantity": name, "sedflow": ours[q],
                         **{col: _fmt(PAPER[c["kind"]][q][col]) for col in COLUMNS}})
    return rows


def morphodynamic_rows(results_dir: Path) -> list[dict]:
    """The seeded runs' other measures (no Table 3 column): crest travel, growth, lee,
    Exner, reattachment."""
    names = {"crest_travel_dp": "crest travel (dp)", "amplitude_growth_rate": "growth d ln A/dt (ub/H)",
             "lee_slope_deg": "lee slope (deg)", "exner_ratio": "Exner ratio c(1-n)H_d/Δq",
             "reattachment_over_height": "reattachment (dune heights)"}
    rows = []
    for c in dune_cases(results_dir):
        if not c["label"].startswith("seeded"):
            continue
        for key, label in names.items():
            m = c["metrics"].get(key)
            ref = "-" if not m else (m.get("reference_source") or _fmt(m["reference"]))
            rows.append({"case": f"{c['name']} ({c['label']})", "quantity": label, "sedflow": _pm(m), "reference": ref})
    return rows


def _md_table(rows: list[dict]) -> list[str]:
    if not rows:
        return ["(none)"]
    cols = list(rows[0])
    return (["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
            + ["| " + " | ".join(str(r[c]) for c in cols) + " |" for r in rows])


def table3_markdown(results_dir: Path) -> str:
    formation = [c for c in dune_cases(results_dir) if not c["label"].startswith("seeded")]
    lines = ["# Table 3 side by side", "",
             f"Paper columns: {SOURCE}.", *[f"- **{k}**: {v}." for k, v in COLUMNS.items()],
             "- **sedflow**: seeded runs (a dune carved into the settled bed, `particles.placement.bed_shape`); "
             "they measure how a dune of Table 3's size moves and keeps its shape, not how one forms; then the "
             "formation runs from a flat bed, with the time they have run. "
             "Reduced runs are reported only, never held against the paper. Uncertainties: "
             "analysis/dune_metrics.py.", "",
             *_md_table(table3_rows(results_dir)), "", "## Other measures of the seeded runs", "",
             *_md_table(morphodynamic_rows(results_dir)), ""]
    if formation:
        lines += ["Formation runs (from a flat bed; in the table after the seeded ones): until one has run its "
                  "reference time (~1000 H/ub) their heights are the bed's noise or a form still growing: "
                  + ", ".join(f"{c['name']} ({c['metrics']['simulated_time']['value']:.3g} s of "
                              f"{c['metrics']['simulated_time']['reference']:g} s)" for c in formation) + ".", ""]
    lines += [f"Generated by `python -m sedflow.analysis.table3 {results_dir} OUT.md`.", ""]
    return "\n".join(lines)


def write_table3(results_dir: Path, out_md: Path) -> Path:
    out_md = Path(out_md)
    out_md.parent.mkdir(parents=True, exist_ok=True)
    out_md.write_text(table3_markdown(Path(results_dir)))
    return out_md


if __name__ == "__main__":      # python -m sedflow.analysis.table3 RESULTS_DIR OUT_MD
    import sys
    print(write_table3(sys.argv[1], sys.argv[2]))
