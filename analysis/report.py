"""One self-contained HTML report of every result (PNG figures embedded as base64), in the
order a reviewer reads it: a summary first (per regime, the paper's numbers beside
sedflow's, the verdict and a figure: `results_table.result_rows`), what fell short, then the
per-case tables grouped by subject, each block of metrics with the figures that show them
beside it (one-sided targets as "≤ 1.1" / "≥ 0.1"; reduced runs in their own, marked part of
each table), Table 3, software versions and wall times. Works with any subset of results."""
from __future__ import annotations

import base64
import datetime
import json
import subprocess
import tempfile
from pathlib import Path

import jinja2

import sedflow
from sedflow.analysis.figures import FIGURES, load_results, make_figures
from sedflow.analysis.metrics import is_reduced
from sedflow.analysis.mobile_layer import case1_series_metrics
from sedflow.analysis.figures_dunes import FIGURES as DUNE_FIGURES
from sedflow.analysis.figures_transport import FIGURES as TRANSPORT_FIGURES
from sedflow.analysis.references import TABLE2, TABLE3_COLUMNS, TABLE3_SOURCE
from sedflow.analysis import table3
from sedflow.analysis.results_table import result_rows

__all__ = ["BLOCKS", "GROUPS", "LOWER_LIMITS", "TEMPLATE", "TIMING_KEYS", "collect_metrics", "dpkg_version",
           "embed_png", "figure_entries", "group_of", "grouped", "liggghts_log_version", "make_report", "metric_rows",
           "render", "run_info", "series_rows", "shortfalls", "shown_folder", "software_versions", "summary",
           "target_text", "verdict_text"]

TEMPLATE = Path(__file__).resolve().parent.parent / "templates" / "report" / "report.html.j2"
TIMING_KEYS = ("transport", "exchanges", "loop_wall_seconds", "total_wall_seconds",
               "dem_compute_seconds", "fluid_compute_seconds")


# one-sided targets whose metrics.json predates the "comparison" key: at least the reference
LOWER_LIMITS = {"speedup_two_cores"}

# The report's subjects, in order: (key, title, what it holds)
GROUPS = (("case1", "Case 1: flat bed in motion", "the seven beds of Table 2 and the series as a whole"),
          ("dunes", "Case 2: dunes", "seeded dunes and formation runs (Table 3)"),
          ("suspended", "Case 3: suspended load and the LES check", "transport rate, suspended share, the flow"),
          ("checks", "Checks of the coupled core", "settling, cloud, packed bed, beds at rest"),
          ("performance", "Performance", "benchmarks at the cases' settings"),
          ("other", "Other results", "cases of the user's own"))

# Within a group: blocks of metrics with the figures that show them, best first; a metric
# in no block goes to the group's last block ("other metrics")
BLOCKS = {
    "case1": (("Sediment flux", ("qp_over_qviscD", "phi_pois"), ("fig3a_flux", "fig_qp_time", "fig15_case1_transport")),
              ("Mobile layer", ("hm_over_dp", "hm_over_dp_ku2014", "hm_over_dp_fit_exponent",
                                "hm_over_dp_ku2014_fit_exponent"), ("fig4a_mobile_layer",)),
              ("Bed and clear-fluid height against Table 2", ("hf_over_dp", "hf_over_dp_eps_field", "eps_bed_abs",
                                                              "re_bulk"), ("table2",)),
              ("Velocity profile and drag", ("h_star_over_hf_abs", "drag_clear_fluid_fraction_abs"),
               ("fig5a_velocity", "fig5b_velocity_normalised", "fig_drag_profile"))),
    "dunes": (("Shape", ("dune_height_over_dp", "wavelength_over_dp", "lee_slope_deg", "amplitude_growth_rate"),
               ("fig8_side_view", "table3", "fig2_regime_map")),
              ("Migration", ("migration_speed_over_ub", "crest_travel_dp", "exner_ratio"), ("fig7_space_time",)),
              ("Flow and transport", ("reattachment_over_height", "transport_rate_q_star", "suspended_fraction",
                                      "hf_over_dp"), ("fig9_q_criterion", "fig10_transport"))),
    "suspended": (("Transport", ("transport_rate_q_star", "suspended_fraction", "eps_s_bottom_abs"),
                   ("fig17_flux_split", "fig18_solid_fraction_split", "fig11a_transport", "fig16_bagnold")),
                  ("Flow", ("log_law_deviation_abs", "u_tau_stress_over_drag", "cf_over_nikuradse"),
                   ("fig13_reynolds_stress",))),
}


def group_of(case: str, names) -> str:
    """The report's subject of a case, from its name and the metrics it has."""
    names = set(names)
    if case == "case1_series" or {"qp_over_qviscD", "hm_over_dp"} & names:
        return "case1"
    if "dune_height_over_dp" in names or case.startswith("case2"):
        return "dunes"
    if case.startswith(("case3", "les_check")) or "log_law_deviation_abs" in names:
        return "suspended"
    if case.startswith("bench"):
        return "performance"
    if case in ("settling", "cloud", "packed_bed") or case.endswith("_bed_check") or "bed_check" in case:
        return "checks"
    return "other"


def _g(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def target_text(row: dict) -> str:
    """The target as a reader states it: '≥ 0.1', '≤ 1.1', '15 ± 5 %', '0.62 ± 0.03'."""
    ref, tol = row.get("reference"), row.get("tolerance")
    if ref is None:
        return "-"
    if row.get("comparison") == "at least" or (row["metric"] in LOWER_LIMITS and not tol):
        return f"≥ {_g(ref)}"
    if row.get("comparison") == "at most" or row.get("upper_limit"):
        return f"≤ {_g(ref)}"
    if not tol:
        return f"= {_g(ref)}"
    if row["metric"].endswith("_abs"):
        return f"{_g(ref)} ± {_g(tol)}"
    return f"{_g(ref)} ± {_g(tol * 100)} %"


def verdict_text(row: dict) -> str:
    """pass / FAIL for a metric that counts; a reported one says which side it is on."""
    side = "within" if row["pass"] else "outside"
    if row["reduced"]:
        return f"reported ({side}; reduced run)"
    if row["report_only"]:
        return f"reported ({side})"
    return "pass" if row["pass"] else "FAIL"


def grouped(rows: list[dict], figures: list[dict]) -> tuple[list[dict], list[dict]]:
    """The per-case part of the report: GROUPS present, each with its blocks of rows (the
    cases that count first, then the reduced ones) and the figures present beside them;
    every figure goes to one block, the rest to the last group's `left_over`."""
    fig_by_name = {f["name"]: f for f in figures}
    placed, out = set(), []
    for key, title, what in GROUPS:
        mine = [r for r in rows if r["group"] == key]
        if not mine:
            continue
        blocks, used = [], set()
        for name, metrics, figs in BLOCKS.get(key, ()):
            chosen = [r for r in mine if r["metric"] in metrics]
            chosen.sort(key=lambda r: (metrics.index(r["metric"]), r["case"]))
            fs = [fig_by_name[f] for f in figs if f in fig_by_name and f not in placed]
            placed |= {f["name"] for f in fs}
            if chosen or fs:
                blocks.append({"title": name, "rows": [r for r in chosen if not r["reduced"]],
                               "reduced_rows": [r for r in chosen if r["reduced"]], "figures": fs})
            used |= {id(r) for r in chosen}
        rest = sorted((r for r in mine if id(r) not in used), key=lambda r: (r["case"], r["metric"]))
        if rest:
            blocks.append({"title": "Other metrics" if blocks else "Metrics",
                           "rows": [r for r in rest if not r["reduced"]],
                           "reduced_rows": [r for r in rest if r["reduced"]], "figures": []})
        out.append({"key": key, "title": title, "what": what, "blocks": blocks})
    left = [f for f in figures if f["name"] not in placed]
    return out, left


def summary(results_dir: Path, figures: list[dict]) -> list[dict]:
    """Per regime: the rows of `result_rows` (the paper beside sedflow, the verdict) and the
    first figure present that shows them."""
    fig_by_name = {f["name"]: f for f in figures}
    regimes = []
    for r in result_rows(results_dir, shown_folder(results_dir)):
        if not regimes or regimes[-1]["regime"] != r["regime"]:
            regimes.append({"regime": r["regime"], "rows": [], "figure": None})
        reg = regimes[-1]
        reg["rows"].append({**r, "is_reduced": r["reduced"].startswith("**yes")})
        if reg["figure"] is None:
            reg["figure"] = next((fig_by_name[f] for f in r["figures"] if f in fig_by_name), None)
    return regimes


def collect_metrics(results_dir: Path) -> list[dict]:
    """One row per metric of every results_dir/<case>/metrics.json: case, metric, value,
    reference, tolerance, unit, pass, kind ('absolute' if the name ends in _abs, else
    'relative'), report_only, reduced (the run is shorter than the paper's: its
    `simulated_time` metric is below the reference)."""
    rows = []
    for f in sorted(Path(results_dir).glob("*/metrics.json")):
        metrics = json.loads(f.read_text())
        rows += metric_rows(f.parent.name, metrics, is_reduced(metrics))
    return rows


def metric_rows(case: str, metrics: dict, reduced: bool) -> list[dict]:
    """The rows of `collect_metrics` of one metrics dict."""
    rows = [{"case": case, "metric": name, **m,
             "kind": m.get("comparison") or ("absolute" if name.endswith("_abs") else "relative"),
             "report_only": bool(m.get("report_only", False)), "reduced": reduced,
             "group": group_of(case, metrics)}
            for name, m in metrics.items()]
    for r in rows:
        r["target"], r["verdict"] = target_text(r), verdict_text(r)
    return rows


def series_rows(results_dir: Path) -> list[dict]:
    """Rows of the Case 1 series as a whole (case 'case1_series'): `case1_series_metrics` of
    the results_dir/<case>/series.h5 with a Table 2 row, reduced if any of them is."""
    cases = [c for c in load_results(results_dir) if c["table2"] in TABLE2]
    return metric_rows("case1_series", case1_series_metrics(cases),
                       any(is_reduced(c["metrics"]) for c in cases))


def shortfalls(rows: list[dict]) -> list[dict]:
    """The failed metrics that count: not report-only, and not of a reduced run, which is
    never held against the paper's numbers as if it were the paper's run."""
    return [r for r in rows if not r["pass"] and not r["report_only"] and not r["reduced"]]


def dpkg_version(package: str) -> str | None:
    """Installed Debian package version, or None."""
    try:
        out = subprocess.run(["dpkg-query", "-W", "-f=${Version}", package],
                             capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return (out.stdout.strip() or None) if out.returncode == 0 else None


def liggghts_log_version(log: Path) -> str | None:
    """'LIGGGHTS-PUBLIC 3.8.0' from a log.liggghts first line
    'LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, compiled ...)'."""
    if not log.is_file():
        return None
    with log.open(errors="replace") as f:
        for line in [f.readline() for _ in range(5)]:
            if "Version" in line:
                return line.split("Version", 1)[1].split(",")[0].strip(" ()\n")
    return None


def run_info(runs_dir: Path, case: str, results_dir: Path | None = None) -> dict:
    """Wall times (output/timing.json) and the LIGGGHTS version of runs_dir/<case>; the
    timing falls back to results_dir/<case>/timing.json, the copy that publishing keeps
    (docs/validation), so a report made from the published results alone shows them."""
    run = Path(runs_dir) / case
    timing_file = run / "output" / "timing.json"
    if not timing_file.is_file() and results_dir is not None:
        timing_file = Path(results_dir) / case / "timing.json"
    timing = json.loads(timing_file.read_text()) if timing_file.is_file() else {}
    return {"case": case, "liggghts": liggghts_log_version(run / "dem" / "log.liggghts"),
            **{k: timing.get(k) for k in TIMING_KEYS}, "has_timing": bool(timing)}


def software_versions(runs: list[dict]) -> dict:
    """LIGGGHTS (from the run logs, else dpkg), OpenFOAM (dpkg), sedflow."""
    logged = sorted({r["liggghts"] for r in runs if r["liggghts"]})
    return {"LIGGGHTS": ", ".join(logged) or dpkg_version("liggghts") or "unknown",
            "LIGGGHTS (dpkg)": dpkg_version("liggghts") or "not installed",
            "OpenFOAM (dpkg)": dpkg_version("openfoam") or "not installed",
            "sedflow": sedflow.__version__}


def embed_png(path: Path) -> str:
    """A data: URI of a PNG file."""
    return "data:image/png;base64," + base64.b64encode(Path(path).read_bytes()).decode()


def figure_entries(figures_dir: Path) -> list[dict]:
    """Every known figure present in figures_dir as {name, caption, reference, src}."""
    return [{"name": name, "caption": cap, "reference": ref,
             "src": embed_png(figures_dir / f"{name}.png")}
            for name, (cap, ref) in {**FIGURES, **DUNE_FIGURES, **TRANSPORT_FIGURES}.items()
            if (figures_dir / f"{name}.png").is_file()]


def render(context: dict) -> str:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(TEMPLATE.parent),
                             autoescape=True, undefined=jinja2.StrictUndefined)
    env.filters["num"] = lambda v: "-" if v is None else (f"{v:.4g}" if isinstance(v, float) else v)
    return env.get_template(TEMPLATE.name).render(**context)


def shown_folder(folder: Path) -> str:
    """How the report names a folder: as given when it is a relative path below the current
    folder (results, docs/validation), else by its name alone: the report names no path of
    the machine it was made on."""
    folder = Path(folder)
    return str(folder) if not folder.is_absolute() and ".." not in folder.parts else folder.name


def make_report(results_dir: Path, out_html: Path, runs_dir: Path = "runs",
                figures_dir: Path | None = None) -> Path:
    """Write the report to out_html. Figures are read from figures_dir (as made by
    `make_figures`); without one they are made from results_dir in a temporary folder."""
    results_dir, out_html = Path(results_dir), Path(out_html)
    rows = collect_metrics(results_dir) + series_rows(results_dir)
    cases = sorted(d.name for d in results_dir.glob("*")
                   if any((d / f).is_file() for f in ("metrics.json", "series.h5", "timing.json")))
    runs = [run_info(Path(runs_dir), c, results_dir) for c in cases]
    with tempfile.TemporaryDirectory() as tmp:
        fig_dir = Path(figures_dir) if figures_dir else Path(tmp)
        if not figures_dir:
            make_figures(results_dir, fig_dir)
        figures = figure_entries(fig_dir)
    groups, left_over = grouped(rows, figures)
    context = {"generated": datetime.datetime.now().isoformat(timespec="seconds"),
               "results_dir": shown_folder(results_dir), "metrics": rows, "failed": shortfalls(rows),
               "n_pass": sum(r["pass"] for r in rows), "figures": figures, "runs": runs,
               "summary": summary(results_dir, figures), "groups": groups, "left_over": left_over,
               "reduced": sorted({r["case"] for r in rows if r["reduced"]}),
               "table3": table3.table3_rows(results_dir), "table3_more": table3.morphodynamic_rows(results_dir),
               "table3_columns": TABLE3_COLUMNS, "table3_source": TABLE3_SOURCE,
               "versions": software_versions(runs)}
    out_html.parent.mkdir(parents=True, exist_ok=True)
    out_html.write_text(render(context))
    return out_html


if __name__ == "__main__":      # python -m sedflow.analysis.report RESULTS_DIR OUT_HTML [RUNS_DIR [FIGURES_DIR]]
    import sys
    print(make_report(*sys.argv[1:3], *sys.argv[3:5]))
