"""One self-contained HTML report of every result: figures (PNG embedded as base64) with
captions and references, a pass/fail table of every results/*/metrics.json, a list of what
fell short, software versions and wall times per run. Works with any subset of results."""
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

__all__ = ["TEMPLATE", "TIMING_KEYS", "collect_metrics", "dpkg_version", "embed_png", "figure_entries",
           "liggghts_log_version", "make_report", "metric_rows", "render", "run_info", "series_rows", "shortfalls",
           "shown_folder", "software_versions"]

TEMPLATE = Path(__file__).resolve().parent.parent / "templates" / "report" / "report.html.j2"
TIMING_KEYS = ("transport", "exchanges", "loop_wall_seconds", "total_wall_seconds",
               "dem_compute_seconds", "fluid_compute_seconds")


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
    return [{"case": case, "metric": name, **m,
             "kind": m.get("comparison") or ("absolute" if name.endswith("_abs") else "relative"),
             "report_only": bool(m.get("report_only", False)), "reduced": reduced}
            for name, m in metrics.items()]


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
    context = {"generated": datetime.datetime.now().isoformat(timespec="seconds"),
               "results_dir": shown_folder(results_dir), "metrics": rows, "failed": shortfalls(rows),
               "n_pass": sum(r["pass"] for r in rows), "figures": figures, "runs": runs,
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
