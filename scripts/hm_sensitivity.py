"""Where the mobile layer's Phi scaling goes (issue 22, item 3): hm/dp of each committed
Case 1 run (series.h5: the time-mean solid fraction of grains faster than 0.005 Um_f) for
cut-offs eps_min of that fraction from 0.001 to 0.1, against K&U 2014b's 38.01 Phi^2.03,
with the fitted exponent per cut-off, over all the runs and without the ones named by
--transitional (a flow that bursts is not the DNS's laminar state: 1d).

    python scripts/hm_sensitivity.py OUT.json SERIES_DIR... [--transitional NAME,...]
"""
import json
import sys
from pathlib import Path

import h5py

from sedflow.analysis.mobile_layer import fit_exponent, mobile_layer_thickness
from sedflow.analysis.references import REGRESSIONS

CUTOFFS = (0.001, 0.003, 0.01, 0.03, 0.1)
WITHIN = 0.30


def case(series: Path) -> dict:
    with h5py.File(series / "series.h5") as f:
        a, y, em = f.attrs, f["y"][:], f["eps_s_moving"][:]
        dp, phi = float(a["dp"]), float(a["phi_pois"])
        hm = {str(e): mobile_layer_thickness(y, em, float(a["hb"]), e) / dp for e in CUTOFFS}
    r = REGRESSIONS["hm_over_dp"]
    return {"name": series.name, "phi_pois": phi, "reference": r["coefficient"] * phi ** r["exponent"], "hm_over_dp": hm}


def fits(rows: list[dict]) -> dict:
    return {str(e): {"exponent": fit_exponent([r["phi_pois"] for r in rows], [r["hm_over_dp"][str(e)] for r in rows]),
                     "within_30_percent": sum(abs(r["hm_over_dp"][str(e)] / r["reference"] - 1) <= WITHIN for r in rows),
                     "of": len(rows)} for e in CUTOFFS}


def main(argv: list[str]) -> None:
    transitional = set()
    if "--transitional" in argv:
        i = argv.index("--transitional")
        transitional = set(argv[i + 1].split(","))
        argv = argv[:i] + argv[i + 2:]
    out, dirs = Path(argv[0]), [Path(d) for d in argv[1:]]
    rows = [case(d) for d in dirs]
    result = {"cases": rows, "fit_all": fits(rows),
              "fit_laminar": fits([r for r in rows if r["name"] not in transitional]),
              "transitional": sorted(transitional)}
    out.write_text(json.dumps(result, indent=2) + "\n")
    print("| case | Phi | 38.01 Phi^2.03 | " + " | ".join(f"hm/dp at {e}" for e in CUTOFFS) + " |")
    for r in rows:
        print(f"| {r['name']} | {r['phi_pois']:.3f} | {r['reference']:.2f} | "
              + " | ".join(f"{r['hm_over_dp'][str(e)]:.2f}" for e in CUTOFFS) + " |")
    for key in ("fit_all", "fit_laminar"):
        print(f"| {key}: exponent (within 30 %) | | | "
              + " | ".join(f"{v['exponent']:.2f} ({v['within_30_percent']}/{v['of']})" for v in result[key].values()) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
