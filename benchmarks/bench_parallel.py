"""Both solvers on MPI ranks, at the settings the cases use: Case 1a's settled bed, default
scheme, 10 DEM steps per exchange (`bench_overhead`), with (DEM ranks, fluid ranks) =
(1, 1), (2, 1), (1, 2) and (2, 2), library and files, and (1, 1) and (2, 1) library in the
pipelined order (`coupling.order`: the fluid's step alongside the grains' interval, so
one rank each keeps both cores busy), one after the other in this process (the machine
drifts: compare within one run); each beside LIGGGHTS alone on the same bed and DEM ranks.

    python benchmarks/bench_parallel.py config/cases.yaml runs/bench_parallel results/bench_parallel

Writes metrics.json (sedflow metric shape): overhead_ratio of (1, 1) library sequential
(target 1.10) and speedup_two_cores = wall of (1, 1) library sequential, which keeps one
core busy at a time, over the best arrangement on two cores (target 1.6); and table.md,
one row per arrangement. The pipelined order overlaps the solvers, so its ratio of loop
wall to their summed compute may be below 1.
"""
import json
import sys
from pathlib import Path

from common import liggghts_alone, settled_run, summary, table_head, table_row

from sedflow.analysis.metrics import metric
from sedflow.config import load_case
from sedflow.coupling.supervisor import run_case

CASE = "bench_overhead"
LIMIT, SPEEDUP = 1.10, 1.6
# (label, transport, DEM ranks, fluid ranks, coupling.order)
ARRANGEMENTS = [("1+1 library", "library", 1, 1, "sequential"), ("1+1 files", "files", 1, 1, "sequential"),
                ("2+1 library", "library", 2, 1, "sequential"), ("2+1 files", "files", 2, 1, "sequential"),
                ("1+2 library", "library", 1, 2, "sequential"), ("2+2 library", "library", 2, 2, "sequential"),
                ("2+2 files", "files", 2, 2, "sequential"),
                ("1+1 library pipelined", "library", 1, 1, "pipelined"),
                ("2+1 library pipelined", "library", 2, 1, "pipelined")]
ONE_CORE = ("1+1 library", "1+1 files")     # one solver computes at a time


def main(catalogue: str, runs: str, out: str) -> None:
    rows, walls, first = [], {}, None
    for label, transport, dem_ranks, fluid_ranks, order in ARRANGEMENTS:
        run = Path(runs) / label.replace(" ", "_").replace("+", "p")
        run = settled_run(catalogue, CASE, run, {"dem": {"transport": transport, "ranks": dem_ranks},
                                                 "fluid": {"ranks": fluid_ranks},
                                                 "coupling": {"order": order}}, bed_from=first)
        first = first or run
        t = run_case(run, transport, fresh=True)
        steps = t["exchanges"] * load_case(run / "case.yaml").coupling.dem_steps_per_exchange
        s = summary(t, liggghts_alone(run, steps, dem_ranks), steps)
        walls[label] = t["loop_wall_seconds"]
        rows.append(table_row(label, t, s))
        print(rows[-1], flush=True)
        if label == "1+1 library":
            ratio = t["overhead_ratio"]
    two_core = {k: v for k, v in walls.items() if k not in ONE_CORE}
    best = min(two_core, key=two_core.get)
    speedup = walls["1+1 library"] / two_core[best]
    print(f"overhead ratio {ratio:.3f} ({ratio / LIMIT:.3f} of the {LIMIT} limit); "
          f"speedup on two cores {speedup:.2f} ({best}; {speedup / SPEEDUP:.3f} of the {SPEEDUP} target)")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    m = {"overhead_ratio": metric(ratio, LIMIT, 0.0, "-", upper_limit=True),
         "speedup_two_cores": metric(speedup, SPEEDUP, 0.0, "-", best=best)}
    m["overhead_ratio"]["pass"] = ratio <= LIMIT
    m["speedup_two_cores"]["pass"] = speedup >= SPEEDUP
    (out / "metrics.json").write_text(json.dumps(m, indent=2) + "\n")
    (out / "table.md").write_text(table_head() + "\n".join(rows) + "\n")


if __name__ == "__main__":
    main(*sys.argv[1:4])
