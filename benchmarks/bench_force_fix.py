"""What the per-atom fluid force costs LIGGGHTS, by mechanism: the files transport's
`fix addforce` of atom-style variables (F = a - k v) against the library transport's
`fix couple/cfd/force/implicit` (F = Ksl (uf - v) + dragforce from per-atom arrays),
on a dense lattice bed of 16,384 touching grains (contacts everywhere, as in a settled
bed), 1000 DEM steps each, LIGGGHTS alone (no coupling); the variants interleaved,
best of 3 (the machine is noisy).

    python benchmarks/bench_force_fix.py

Prints the loop time of each and the force's extra cost per step and per grain-step.
This machine drifts in speed: compare numbers from one invocation only.
"""
import re
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from sedflow.coupling.dem.files import FORCE_CMDS  # noqa: E402
from sedflow.coupling.dem.library import FORCE_FIX  # noqa: E402
from bench_dem_exchange import BED  # noqa: E402

STEPS = 1000
DENSE = BED.replace("lattice sc 0.0006", "lattice sc 0.0005").replace("run 1\n", "run 200\n")
VARIANTS = {
    "no fluid force": [],
    "addforce, atom variables (files)": [*(f"variable sedflow_a{c} atom 1e-9" for c in "xyz"),
                                         "variable sedflow_k atom 1e-6", *FORCE_CMDS],
    "couple/cfd/force/implicit (library)": ["fix sedflow_cfd all couple/cfd couple_every 0 mpi", FORCE_FIX],
}


def loop_time(tmp: Path, name: str, cmds: list[str]) -> tuple[int, float]:
    script = tmp / f"{len(name)}.in"
    script.write_text(DENSE + "\n".join(cmds) + f"\nrun 0\nrun {STEPS}\n")
    log = script.with_suffix(".log")
    subprocess.run(["liggghts", "-in", str(script), "-log", str(log)], cwd=tmp, check=True,
                   stdout=subprocess.DEVNULL)
    m = re.findall(rf"Loop time of ([0-9.e+-]+) on \d+ procs for {STEPS} steps with (\d+) atoms", log.read_text())
    return int(m[-1][1]), float(m[-1][0])


def main() -> None:
    times = {}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(3):
            for name, cmds in VARIANTS.items():
                n, t = loop_time(Path(tmp), name, cmds)
                times[name] = (n, min(t, times.get(name, (n, t))[1]))
    n, base = times["no fluid force"]
    for name, (_, t) in times.items():
        extra = (t - base) / STEPS
        print(f"{name:38s} {1e3 * t / STEPS:6.3f} ms/step  force: {1e3 * extra:6.3f} ms/step, "
              f"{1e9 * extra / n:5.1f} ns/grain-step")
    files, library = (times[k][1] for k in list(VARIANTS)[1:])
    print(f"{n} grains: a DEM step with the library's force fix takes {library / files:.2f} of one "
          f"with the atom variables ({(library - base) / (files - base):.2f} of their extra cost)")

if __name__ == "__main__":
    main()
