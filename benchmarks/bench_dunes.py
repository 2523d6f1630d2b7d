"""The dune benchmark: two reduced Case 2a beds, each settled once, a short coupled run
(0.02 s) in each row's scheme and arrangement of the two cores, one after the other in
this process (the machine drifts: compare within one run), each beside LIGGGHTS alone on
the same bed, DEM steps and ranks:
- `bench_dunes`: the bed every session before measured (case2a_laptop's old set-up: 15,000
  grains, 90 x 50 x 2 cells, 6 DEM steps per exchange), so the figures compare across
  sessions;
- `bench_dunes_faithful`: today's case2a_laptop (3,750 grains on a 39 mm box, 22 x 72 x 2
  cells graded to 0.4 dp at the bed), the set-up a formation run uses.
Rows: the default (model A, explicit drag, 6 DEM steps per exchange) on 1+1 ranks (DEM +
fluid) sequential, pipelined (`coupling.order`: the fluid's step alongside the grains'
interval) and 2+2; the implicit_b scheme (model B, implicit drag) with the fluid every
30 DEM steps on 1+1 and 2+2.

    python benchmarks/bench_dunes.py config/cases.yaml runs/bench_dunes results/bench_dunes/timing.json

Prints each row's fluid, DEM and coupler shares, the overhead ratio, the wall over
LIGGGHTS alone and the wall per simulated second, and each row's wall per simulated
second over its bed's default 1+1 row; writes the old bed's default 1+1 row to
timing.json (as before) and every row to table.md and rows.json beside it.
"""
import json
import sys
from pathlib import Path

from common import line, liggghts_alone, settled_run, summary, table_head, table_row

from sedflow.config import load_case
from sedflow.coupling.supervisor import run_case

LIMIT = 1.10
BEDS = [("old bed", "bench_dunes"), ("faithful", "bench_dunes_faithful")]
FAST = {"scheme": "implicit_b", "dem_steps_per_exchange": 30}
# (label, DEM ranks, fluid ranks, coupling overrides); the first is each bed's reference
ROWS = [("1+1", 1, 1, {}), ("1+1 pipelined", 1, 1, {"order": "pipelined"}), ("2+2", 2, 2, {}),
        ("implicit_b 30 steps 1+1", 1, 1, FAST), ("implicit_b 30 steps 2+2", 2, 2, FAST)]


def main(catalogue: str, run_dir: str, out: str) -> None:
    rows, table, base = {}, [], None
    for bed, case in BEDS:
        first = None        # each bed is settled once, in its first row's folder
        for i, (arrangement, dem_ranks, fluid_ranks, coupling) in enumerate(ROWS):
            label = f"{bed}, {arrangement}"
            slug = arrangement.replace(" ", "_").replace("+", "p")
            # the old bed's first row in the folder the pipeline settled (run_dir)
            run = Path(run_dir) if (case, i) == ("bench_dunes", 0) else Path(run_dir).with_name(f"{case}_{slug}")
            run = settled_run(catalogue, case, run, {"dem": {"ranks": dem_ranks}, "fluid": {"ranks": fluid_ranks},
                                                     "coupling": coupling}, bed_from=first)
            first = first or run
            cfg = load_case(run / "case.yaml")
            t = run_case(run, "library", fresh=True)
            steps = t["exchanges"] * cfg.coupling.dem_steps_per_exchange
            s = {**t, **summary(t, liggghts_alone(run, steps, dem_ranks), steps),
                 "wall_per_simulated_second": t["loop_wall_seconds"] / (t["exchanges"] * cfg.exchange_interval)}
            ref = rows.get(f"{bed}, 1+1", s)
            s["over_default"] = s["wall_per_simulated_second"] / ref["wall_per_simulated_second"]
            rows[label] = s
            base = base or s
            table.append(table_row(label, t, s) + f" {s['wall_per_simulated_second']:.0f} | {s['over_default']:.3f} |")
            print(line(label, s, LIMIT) + f", {s['wall_per_simulated_second']:.0f} s wall per simulated s "
                  f"({s['over_default']:.3f} of the default 1+1; target <= 0.25)", flush=True)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(base, indent=2))
    (out.parent / "rows.json").write_text(json.dumps(rows, indent=2) + "\n")
    head = table_head("wall s per simulated s", "over the bed's default 1+1")
    (out.parent / "table.md").write_text(head + "\n".join(table) + "\n")


if __name__ == "__main__":
    main(*sys.argv[1:4])
