"""Which wavelengths a bed lets grow (issue 33, step 4): the seeded-sinusoid runs of one
set-up (catalogue sweep `growth2a`), each analysed by `sedflow dune-metrics`, as one table
of the seeded mode's growth rate (d ln A / dt in ub/H, with its uncertainty), its
amplitude at the window's first and last record and its migration speed.

    python -m sedflow.analysis.growth OUT_DIR RESULT_DIR ...

writes OUT_DIR/table.md and OUT_DIR/growth.json. A mode grows (or decays) where its rate
is more than two uncertainties from zero; otherwise it is "steady within the noise".
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

__all__ = ["growth_rows", "main", "verdict"]


def verdict(rate: float, uncertainty: float) -> str:
    if rate > 2 * uncertainty:
        return "grows"
    if rate < -2 * uncertainty:
        return "decays"
    return "steady within the noise"


def growth_rows(result_dirs) -> list[dict]:
    """One row per result folder (its metrics.json of a seeded run), by wavelength."""
    rows = []
    for d in map(Path, result_dirs):
        m = json.loads((d / "metrics.json").read_text())
        g, mig = m["amplitude_growth_rate"], m["migration_speed_over_ub"]
        rows.append({"run": d.name, "wavelength_dp": g["seeded_mode_wavelength_dp"],
                     "rate": g["seeded_mode_rate"], "uncertainty": g["seeded_mode_uncertainty"],
                     "amplitude_first_dp": g["seeded_mode_amplitude_first_dp"],
                     "amplitude_last_dp": g["seeded_mode_amplitude_last_dp"],
                     "speed_over_ub": mig["seeded_mode_speed"], "speed_uncertainty": mig["seeded_mode_uncertainty"],
                     "window": m["crest_travel_dp"]["window"],
                     "verdict": verdict(g["seeded_mode_rate"], g["seeded_mode_uncertainty"])})
    return sorted(rows, key=lambda r: -r["wavelength_dp"])


def main(out: str, *result_dirs: str) -> None:
    rows = growth_rows(result_dirs)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "growth.json").write_text(json.dumps(rows, indent=2) + "\n")
    lines = ["| run | wavelength / dp | seeded mode's growth rate (ub/H) | amplitude first → last (dp) | "
             "mode speed / ub | window (s) | |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['run']} | {r['wavelength_dp']:.0f} | {r['rate']:+.4f} ± {r['uncertainty']:.4f} | "
                     f"{r['amplitude_first_dp']:.3f} → {r['amplitude_last_dp']:.3f} | "
                     f"{r['speed_over_ub']:.4f} ± {r['speed_uncertainty']:.4f} | "
                     f"{r['window'][0]:.2f}–{r['window'][1]:.2f} | {r['verdict']} |")
    (out / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main(*sys.argv[1:])
