"""Copy the small results of finished runs into docs/validation/ (committed, linked from
the README): each case's metrics.json, series.h5 and timing.json, the report's figures, and a table
of every metric; then, from what docs/validation holds, the results tables of README.md and
docs/validation/*.md (analysis/results_table.py), report.html and its first screen in headless
chromium, report_screenshot.png (where chromium is installed).
Usage: python scripts/publish_validation.py [results] [runs] [docs/validation]
       python scripts/publish_validation.py --report-only [docs/validation]   (tables, report, screenshot)"""
import json
import shutil
import sys
from pathlib import Path


def verdict(m: dict) -> str:
    """A report-only metric (every metric of a reduced run, and diagnostics) is shown, not
    held to its tolerance."""
    if m.get("report_only") or m.get("reduced"):
        return "report only"
    return "pass" if m["pass"] else "**FAIL**"


def metrics_table(out) -> list[str]:
    """metrics.md: every metric published so far (not only this call's results), its target
    as the report writes it ("≤ 1.1", "15 ± 5 %") and its verdict; returns the rows."""
    from sedflow.analysis.metrics import is_reduced
    from sedflow.analysis.report import metric_rows
    out, rows = Path(out), []
    for metrics in sorted(out.glob("*/metrics.json")):
        case, timing = metrics.parent.name, metrics.parent / "timing.json"
        wall = f"{json.loads(timing.read_text())['total_wall_seconds']:.0f}" if timing.exists() else ""
        m = json.loads(metrics.read_text())
        for r in metric_rows(case, m, is_reduced(m)):
            rows.append(f"| {case}{' (reduced)' if r['reduced'] else ''} | {r['metric']} | {r['value']:.4g} | "
                        f"{r['target']} | {r['unit']} | {verdict(r)} | {wall} |")
    table = ["| case | metric | value | target | unit | | wall s |", "|---|---|---|---|---|---|---|", *rows]
    (out / "metrics.md").write_text("\n".join(table) + "\n")
    return rows


def main(results="results", runs="runs", out="docs/validation"):
    results, runs, out = Path(results), Path(runs), Path(out)
    for metrics in sorted(results.glob("*/metrics.json")):
        case = metrics.parent.name
        if case.endswith("_smoke"):
            continue
        dest = out / case
        dest.mkdir(parents=True, exist_ok=True)
        shutil.copy(metrics, dest / "metrics.json")
        if (metrics.parent / "series.h5").exists():      # small: the figures are made from it
            shutil.copy(metrics.parent / "series.h5", dest / "series.h5")
        timing = runs / case / "output" / "timing.json"
        if timing.exists():
            shutil.copy(timing, dest / "timing.json")
    for figs in results.glob("*report_figures"):
        dest = out / "figures"
        dest.mkdir(parents=True, exist_ok=True)
        for png in figs.glob("*.png"):
            shutil.copy(png, dest / png.name)
        for csv in figs.glob("*.csv"):
            shutil.copy(csv, dest / csv.name)
    rows = metrics_table(out)
    print(f"published {len(rows)} metrics to {out}")
    report(out)


def report(out="docs/validation"):
    """The results tables, report.html (from the published results alone: their timing.json
    copies, the published figures) and report_screenshot.png of docs/validation."""
    from sedflow.analysis import report_browser, results_table
    from sedflow.analysis.report import make_report
    out = Path(out)
    metrics_table(out)
    import docs_figures  # scripts/docs_figures.py: the pages' own figures
    docs_figures.main(out)
    for f in results_table.update(folder=out):
        print(f"rewrote the results table in {f}")
    html = make_report(out, out / "report.html", runs_dir=out, figures_dir=out / "figures")
    print(f"wrote {html}")
    if report_browser.chromium():
        print(f"wrote {report_browser.screenshot(html, out / 'report_screenshot.png')}")
    else:
        print("chromium is not installed: report_screenshot.png not remade")


if __name__ == "__main__":
    if sys.argv[1:2] == ["--report-only"]:
        report(*sys.argv[2:])
    else:
        main(*sys.argv[1:])
