"""The Case 1 series as a whole from the case1-metrics outputs of its runs (issue 22, item 3):
per case Phi_Pois, both hm/dp (held; KU2014b reading), the regression 38.01 Phi^2.03,
hm_bound/dp where the series has it, qp/qvisc,D against 1.66 Phi^3.08, and where the series
has the up_x profile the two factors of the KU2014b-reading hm (`velocity_decay_length`:
hm = lam ln(up_x(hb) / 0.005 Um_f) for an exponential profile) with their exponents; then
`case1_series_metrics` (the fitted exponents) and how many cases lie within +-30 % of the
regression for each definition. Writes OUT.json and OUT.md.

    python scripts/series_summary.py OUT RESULT_DIR... [--title TEXT]
"""
import json
import sys
from pathlib import Path

import numpy as np

from sedflow.analysis.case1 import read_series
from sedflow.analysis.mobile_layer import case1_series_metrics, fit_exponent, velocity_decay_length
from sedflow.analysis.references import MOVING_THRESHOLD, hm_regression, qp_regression

WITHIN = 0.30          # the band for hm


def row(result: Path) -> dict:
    s = read_series(result / "series.h5")
    sc, dp = s["scalars"], s["scalars"]["dp"]
    phi = sc["phi_pois"]
    out = {"name": result.name, "table2": s["table2"], "phi_pois": phi,
           "hm_over_dp": sc["hm"] / dp, "hm_over_dp_ku2014": sc.get("hm_ku2014", float("nan")) / dp,
           "hm_regression": float(hm_regression(phi)),
           "qp_over_qviscD": sc["qp_mean"] / sc["q_visc_D"], "qp_regression": float(qp_regression(phi)),
           "hf_over_dp": sc["hf"] / dp, "window": [sc["t_start"], sc["t_end"]]}
    if "hm_bound" in sc:
        out["hm_bound_over_dp"] = sc["hm_bound"] / dp
    if "up_x" in s:
        level = MOVING_THRESHOLD * sc["Um_f"]
        out["decay_length_over_dp"] = velocity_decay_length(s["y"], s["up_x"], sc["hb"], level) / dp
        out["up_x_hb_over_um"] = float(np.interp(sc["hb"], s["y"], s["up_x"])) / sc["Um_f"]
        # the averaged fluid's own decay under hb, by the same fit: do the grains follow it?
        out["fluid_decay_length_over_dp"] = velocity_decay_length(s["y_fluid"], s["Ux"], sc["hb"], level) / dp
    return out, s


def main(argv: list[str]) -> None:
    title = "Case 1 series"
    if "--title" in argv:
        i = argv.index("--title")
        title = argv[i + 1]
        del argv[i:i + 2]
    out, dirs = Path(argv[0]), [Path(a) for a in argv[1:]]
    pairs = sorted((row(d) for d in dirs), key=lambda p: p[0]["table2"])
    rows, series = [p[0] for p in pairs], [p[1] for p in pairs]
    for s, r in zip(series, rows):
        s["name"] = r["name"]
    fits = case1_series_metrics(series)
    within = {k: sum(abs(r[k] / r["hm_regression"] - 1) <= WITHIN for r in rows)
              for k in ("hm_over_dp", "hm_over_dp_ku2014")}
    phi = [r["phi_pois"] for r in rows]
    factors = {f"{k}_fit_exponent": fit_exponent(phi, [r.get(k, float("nan")) for r in rows])
               for k in ("decay_length_over_dp", "up_x_hb_over_um", "fluid_decay_length_over_dp")}
    summary = {"title": title, "cases": rows, "fits": fits, "factors": factors,
               "within_30_percent": within, "of": len(rows)}
    out.with_suffix(".json").write_text(json.dumps(summary, indent=1))
    lines = [f"# {title}", "",
             "| case | run | Phi_Pois | qp/qvisc,D (regression) | hm/dp held | hm/dp KU2014b reading | "
             "38.01 Phi^2.03 | hm_bound/dp | hf/dp | up_x(hb)/Um_f | decay length/dp | fluid's decay length/dp |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['table2']} | {r['name']} | {r['phi_pois']:.3f} | {r['qp_over_qviscD']:.4f} "
                     f"({r['qp_regression']:.4f}) | {r['hm_over_dp']:.2f} | {r['hm_over_dp_ku2014']:.2f} | "
                     f"{r['hm_regression']:.2f} | {r.get('hm_bound_over_dp', float('nan')):.2f} | "
                     f"{r['hf_over_dp']:.2f} | {r.get('up_x_hb_over_um', float('nan')):.3f} | "
                     f"{r.get('decay_length_over_dp', float('nan')):.2f} | "
                     f"{r.get('fluid_decay_length_over_dp', float('nan')):.2f} |")
    lines.append("")
    for name, m in fits.items():
        extra = f", regression beyond the bed in {m['regression_beyond_bed']}" if "regression_beyond_bed" in m else ""
        lines.append(f"- {name}: {m['value']:.2f} (held to 2.03 +- 0.41: {'pass' if m['pass'] else 'fail'}){extra}")
    lines += [f"- {k}: {v:.2f}" for k, v in factors.items()]
    lines.append(f"- within +-30 % of 38.01 Phi^2.03: held {within['hm_over_dp']} of {len(rows)}, "
                 f"KU2014b reading {within['hm_over_dp_ku2014']} of {len(rows)}")
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1:])
