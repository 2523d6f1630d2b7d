"""When does the bed start to move deep down, run by run (issue 22, 1d's implicit drag)?

Per block of `--block` s of each run's records: the rms streamwise velocity of the grains
in a band of heights (`--band`, in dp above the bottom wall; 1d's default 8-12 dp is 6-10 dp
under its bed surface), and, with --hm, the held hm/dp, the KU2014b-reading hm/dp and
qp/qvisc,D of that block alone (`analyse_case1` on the block). A 0.25 s window of such a
flow compares the onset of the agitation, not a steady state, when it falls inside it.

    python scripts/agitation_blocks.py OUT.json RUN_DIR... [--block 0.05] [--band 8,12] [--hm]
"""
import json
import sys
from pathlib import Path

import h5py
import numpy as np

from sedflow.analysis.case1 import analyse_case1
from sedflow.coupling.layout import PARTICLES

RECORDS_PER_BLOCK = 8          # the rms is a mean over this many records of each block


def band_rms(run: Path, edges: np.ndarray, band: tuple[float, float], dp: float) -> list[float]:
    """rms of up,x (m/s) of the grains whose centre lies in the band, per block."""
    out = []
    with h5py.File(PARTICLES.path(run)) as f:
        t = f[PARTICLES.time][:]
        for a, b in zip(edges[:-1], edges[1:]):
            ks = np.nonzero((t >= a) & (t < b))[0]
            if ks.size == 0:
                out.append(float("nan"))
                continue
            vals = []
            for k in ks[:: max(1, ks.size // RECORDS_PER_BLOCK)]:
                y, vx = f[PARTICLES.x][k, :, 1] / dp, f[PARTICLES.v][k, :, 0]
                inside = (y > band[0]) & (y < band[1])
                vals.append(float(np.sqrt(np.mean(vx[inside] ** 2))))
            out.append(float(np.mean(vals)))
    return out


def block_metrics(run: Path, edges: np.ndarray, t_last: float) -> dict:
    rows = {"hm_over_dp": [], "hm_over_dp_ku2014": [], "qp_over_qviscD": []}
    for a, b in zip(edges[:-1], edges[1:]):
        if a >= t_last:
            for v in rows.values():
                v.append(float("nan"))
            continue
        s = analyse_case1(run, a, t_end=b)["scalars"]
        rows["hm_over_dp"].append(s["hm"] / s["dp"])
        rows["hm_over_dp_ku2014"].append(s["hm_ku2014"] / s["dp"])
        rows["qp_over_qviscD"].append(s["qp_mean"] / s["q_visc_D"])
    return rows


def option(argv: list[str], name: str, default: str) -> str:
    if name in argv:
        i = argv.index(name)
        value = argv[i + 1]
        del argv[i:i + 2]
        return value
    return default


def main(argv: list[str]) -> None:
    block = float(option(argv, "--block", "0.05"))
    band = tuple(float(v) for v in option(argv, "--band", "8,12").split(","))
    with_hm = "--hm" in argv
    argv = [a for a in argv if a != "--hm"]
    out_path, runs = Path(argv[0]), [Path(a) for a in argv[1:]]
    result = {"block_s": block, "band_dp": list(band), "runs": {}}
    for run in runs:
        with h5py.File(PARTICLES.path(run)) as f:
            t_last = float(f[PARTICLES.time][-1])
            dp = float(2 * f[PARTICLES.radius][0])
        edges = np.arange(0.0, t_last + block, block)
        row = {"block_start": edges[:-1].tolist(), "band_rms_vx": band_rms(run, edges, band, dp)}
        if with_hm:
            row.update(block_metrics(run, edges, t_last))
        result["runs"][run.name] = row
        print(f"{run.name:24s} rms vx (mm/s): " + " ".join(f"{1e3 * v:5.2f}" for v in row["band_rms_vx"]), flush=True)
    out_path.write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main(sys.argv[1:])
