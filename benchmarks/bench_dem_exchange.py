"""Per-exchange overhead of the DEM transports for ~10k particles.

overhead = wall time of state() + set_forces() + advance(N) minus LIGGGHTS's own
time in the run (transport.compute_seconds). Usage:
    python benchmarks/bench_dem_exchange.py [--exchanges 30] [--steps 20]
This machine drifts in speed: compare numbers from one invocation only.
"""

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from sedflow.coupling.dem.files import FilesTransport  # noqa: E402
from sedflow.coupling.dem.library import LibraryTransport  # noqa: E402

# 9477 beads (d = 0.5 mm) on a 0.6 mm lattice in 16 x 16 x 8 mm, falling under gravity.
BED = """units si
atom_style granular
atom_modify map array
boundary p f p
newton off
communicate single vel yes
region box block 0 0.016 0 0.016 0 0.008 units box
create_box 1 box
neighbor 0.0002 bin
neigh_modify delay 0
fix m1 all property/global kn peratomtypepair 1 20.0
fix m2 all property/global kt peratomtypepair 1 20.0
fix m3 all property/global gamman peratomtypepair 1 11190.0
fix m4 all property/global gammat peratomtypepair 1 11190.0
fix m5 all property/global coefficientFriction peratomtypepair 1 0.4
pair_style gran model hooke/stiffness tangential history
pair_coeff * *
timestep 4e-6
fix gravi all gravity 9.81 vector 0.0 -1.0 0.0
fix wbot all wall/gran model hooke/stiffness tangential history primitive type 1 yplane 0.0
fix wtop all wall/gran model hooke/stiffness tangential history primitive type 1 yplane 0.016
lattice sc 0.0006 origin 0.5 0.5 0.5
create_atoms 1 box
set group all diameter 0.0005 density 2500
fix integr all nve/sphere
run 1
"""


def bench(cls, tmp: Path, exchanges: int, nsteps: int, warmup: int = 3) -> tuple[int, float, float]:
    script = tmp / "bed.in"
    script.write_text(BED)
    wd = tmp / cls.name
    with cls(script, wd, wd / "log.liggghts", steps_per_exchange=nsteps) as t:
        t.start()
        wall = 0.0
        for k in range(warmup + exchanges):
            if k == warmup:
                wall, c0 = 0.0, t.compute_seconds
            t0 = time.perf_counter()
            st = t.state()
            t1 = time.perf_counter()
            forces = -1e-4 * st.v + np.array([0.0, 1e-6, 0.0])  # driver's work: not counted
            t2 = time.perf_counter()
            t.set_forces(st.ids, forces)
            t.advance(nsteps)
            wall += (t1 - t0) + (time.perf_counter() - t2)
        compute = t.compute_seconds - c0
    return len(st.ids), wall / exchanges, compute / exchanges


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--exchanges", type=int, default=30)
    ap.add_argument("--steps", type=int, default=20)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        for cls in (LibraryTransport, FilesTransport):
            n, per, comp = bench(cls, Path(tmp), args.exchanges, args.steps)
            over = per - comp
            print(f"{cls.name}: {over:.4f} s/exchange overhead ({100 * over / comp:.0f}% of compute "
                  f"{comp:.4f} s; {n} particles, {args.steps} steps/exchange)")


if __name__ == "__main__":
    main()
