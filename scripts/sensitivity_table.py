"""Markdown table of Case 1 runs side by side (the sensitivity study of
docs/validation/sensitivity/). Usage:
python scripts/sensitivity_table.py OUT.md LABEL=path/to/metrics.json [LABEL=...]"""
import json
import sys
from pathlib import Path

COLUMNS = ("| run | window (s) | Φ_Pois | qp/qvisc,D (regression, ratio) | hm/dp (regression) "
           "| εbed | hf/dp | h*/hf | drag in clear fluid |")


def row(label: str, m: dict) -> str:
    def v(name, fmt=".3g"):
        return format(m[name]["value"], fmt) if name in m else "–"
    q = m["qp_over_qviscD"]
    window = "–".join(f"{t:.2f}" for t in q.get("window", [])) or "–"
    return (f"| {label} | {window} | {v('phi_pois')} | {q['value']:.3g} ({q['reference']:.3g}, "
            f"{q['value'] / q['reference']:.2f}×) | {v('hm_over_dp')} "
            f"({m['hm_over_dp']['reference']:.3g}) | {v('eps_bed_abs')} | {v('hf_over_dp')} "
            f"| {v('h_star_over_hf_abs')} | {v('drag_clear_fluid_fraction_abs', '.2g')} |")


def main(out, *pairs):
    lines = [COLUMNS, "|" + "|".join("---" for _ in range(COLUMNS.count("|") - 1)) + "|"]
    for pair in pairs:
        label, _, path = pair.partition("=")
        lines.append(row(label, json.loads(Path(path).read_text())))
    Path(out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main(*sys.argv[1:])
