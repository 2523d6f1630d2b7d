"""Case 1's convergence study as one table: per run, what it changed (the fluid drag's
treatment, DEM steps per exchange, CFD steps per exchange, cells in y, any model term or
graded mesh it adds) read from the
case's own settings, and what it gave (flux, hm/dp, hf/dp, eps_bed over the second half
of the run, from results/<case>/metrics.json); then each run against its flow's reference
run (explicit drag, the catalogue's default interval, mesh and CFD step) and the implicit
drag against the explicit one at the same settings, the 10 % agreement the study asks
for. A run that failed is shown with its error (runs/<case>/output/failure.json, or a
copy in results/<case>/).

python -m sedflow.analysis.convergence CATALOGUE RESULTS_DIR RUNS_DIR OUT_DIR CASE ...
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from sedflow.config import load_case

__all__ = ["AGREEMENT", "QUANTITIES", "convergence_rows", "write_convergence"]

AGREEMENT = 0.10     # implicit against explicit, flux and hm (issue 22)
QUANTITIES = {"qp_over_qviscD": "qp/qvisc,D", "hm_over_dp": "hm/dp", "hm_over_dp_ku2014": "hm/dp (KU2014b reading)",
              "hf_over_dp": "hf/dp", "eps_bed_abs": "εbed"}


def _variant(cfg) -> str:
    """The model terms, mesh and exchange order the run adds to its scheme ("" for none):
    forces beyond the scheme's, the driving gradient's weighting, a graded mesh in y, the
    pipelined order."""
    from sedflow.config.schemes import SCHEMES
    c = cfg.coupling
    base = SCHEMES.get(c.scheme, {}).get("forces", c.forces)
    parts = [f"+{f}" for f in c.forces if f not in base]
    if c.driving_gradient != "uniform":
        parts.append(f"driving gradient {c.driving_gradient}")
    if any(tuple(g) != (1.0, 1.0, 1.0) for g in cfg.domain.grading_y):
        parts.append("graded y")
    if c.order != "sequential":
        parts.append(f"{c.order} order")
    return ", ".join(parts)


def _settings(catalogue: Path, case: str) -> dict:
    cfg = load_case(catalogue, case)
    return {"case": case, "flow": case.split("_")[0].removeprefix("conv"), "drag": cfg.coupling.fluid_drag,
            "dem_steps": cfg.coupling.dem_steps_per_exchange, "cfd_steps": cfg.cfd_steps_per_exchange,
            "ny": cfg.domain.cells[1], "variant": _variant(cfg), "end_time": cfg.coupling.end_time}


def _outcome(results: Path, runs: Path, case: str) -> dict:
    m, failed = results / case / "metrics.json", runs / case / "output" / "failure.json"
    if not failed.is_file():
        failed = results / case / "failure.json"      # as published beside the metrics
    if m.is_file():
        metrics = json.loads(m.read_text())
        out = {k: {"value": metrics[k]["value"], "stderr": metrics[k].get("stderr")}
               for k in QUANTITIES if k in metrics}
        out["window"] = metrics["qp_over_qviscD"].get("window")
        return {"status": "run", "metrics": out}
    if failed.is_file():
        f = json.loads(failed.read_text())
        return {"status": "failed", "why": f"{f['type']}: {f['message'].split('; ')[0]}"}
    return {"status": "not run"}


def convergence_rows(catalogue: Path, results: Path, runs: Path, cases: list[str]) -> list[dict]:
    """One row per case; `vs_reference` (each quantity over the flow's explicit run at
    the smallest variant key) and `implicit_over_explicit` where both ran."""
    rows = [{**_settings(catalogue, c), **_outcome(results, runs, c)} for c in cases]
    key = lambda r: (r["flow"], r["dem_steps"], r["cfd_steps"], r["ny"], r["variant"])      # noqa: E731
    explicit = {key(r): r for r in rows if r["drag"] == "explicit" and r["status"] == "run"}
    for r in rows:
        if r["status"] != "run":
            continue
        # the flow's longest interval, one CFD step, coarsest mesh, no added term
        ref = next((e for k, e in sorted(explicit.items(), key=lambda kv: (-kv[0][1], kv[0][2], kv[0][3]))
                    if k[0] == r["flow"] and not k[4]), None)
        r["vs_reference"] = _ratios(r, ref)
        if r["drag"] == "implicit" and key(r) in explicit:
            ratio = _ratios(r, explicit[key(r)])
            r["implicit_over_explicit"] = {**ratio, "agree": all(abs(ratio[q] - 1) <= AGREEMENT for q in
                                                                 ("qp_over_qviscD", "hm_over_dp") if q in ratio)}
    return rows


def _ratios(r: dict, ref: dict | None) -> dict:
    if ref is None:
        return {}
    a, b = r["metrics"], ref["metrics"]
    return {q: a[q]["value"] / b[q]["value"] for q in ("qp_over_qviscD", "hm_over_dp") if q in a and q in b}


def _cell(m: dict | None, digits: int = 3) -> str:
    if not m:
        return "-"
    se = m.get("stderr")
    return f"{m['value']:.{digits}g}" + (f" ± {se:.1g}" if se else "")


def markdown(rows: list[dict]) -> str:
    head = ("| flow | fluid drag | DEM steps / exchange | CFD steps / exchange | Ny | added | "
            + " | ".join(QUANTITIES.values()) + " | flux, hm vs reference | implicit / explicit (flux, hm) |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        setting = (f"| {r['flow']} | {r['drag']} | {r['dem_steps']} | {r['cfd_steps']} | {r['ny']} | "
                   f"{r.get('variant') or '-'} |")
        if r["status"] != "run":
            status = r["status"] + (f": {r['why']}" if "why" in r else "")
            lines.append(f"{setting} {status} |" + " |" * (len(QUANTITIES) + 1))
            continue
        m = r["metrics"]
        ref = r.get("vs_reference", {})
        vs = ", ".join(f"{ref[q]:.2f}" for q in ("qp_over_qviscD", "hm_over_dp") if q in ref) or "-"
        ie = r.get("implicit_over_explicit")
        agree = "-" if not ie else (", ".join(f"{ie[q]:.2f}" for q in ("qp_over_qviscD", "hm_over_dp") if q in ie)
                                    + (" (within 10 %)" if ie["agree"] else " (**not within 10 %**)"))
        lines.append(setting + " " + " | ".join(_cell(m.get(q)) for q in QUANTITIES) + f" | {vs} | {agree} |")
    return "\n".join(lines) + "\n"


def write_convergence(catalogue: Path, results: Path, runs: Path, out_dir: Path, cases: list[str]) -> list[dict]:
    rows = convergence_rows(Path(catalogue), Path(results), Path(runs), cases)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "convergence.json").write_text(json.dumps(rows, indent=2))
    (out_dir / "table.md").write_text(markdown(rows))
    return rows


if __name__ == "__main__":
    catalogue, results, runs, out, *names = sys.argv[1:]
    print(markdown(write_convergence(Path(catalogue), Path(results), Path(runs), Path(out), names)), end="")
