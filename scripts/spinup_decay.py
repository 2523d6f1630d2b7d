"""Whether a spin-up's turbulence holds: per block of its record, the driving gradient
(the bed and wall stress), and at mid-depth of the clear fluid the rms of the streamwise
and wall-normal velocity and the largest Reynolds shear stress -<u'v'> over the depth
(from output/spinup_fluid.h5's plane means; with --coupled, output/fluid.h5's, the coupled
run's, whose layout is the same).

    python scripts/spinup_decay.py RUN_DIR OUT.json [blocks] [--coupled]
"""
import json
import sys
from pathlib import Path

import h5py
import numpy as np

from sedflow.coupling.layout import FLUID, PAIRS, SPINUP_FLUID


def decay(run: Path, blocks: int = 8, record=SPINUP_FLUID) -> dict:
    with h5py.File(record.path(run)) as f:
        t, U, UU, y = f[record.time][:], f[record.U][:], f[record.UU][:], f[record.y][:]
        tg, G = f[record.driving_time][:], f[record.driving_gradient][:]
        eps = f[record.eps_s][:]
    # fluctuations from the plane-mean products (columns in the order of PAIRS)
    uu, vv, uv = (UU[..., PAIRS.index((a, b))] - U[..., a] * U[..., b] for a, b in ((0, 0), (1, 1), (0, 1)))
    bed_top = y[eps[0] > 0.1].max()
    mid = np.argmin(np.abs(y - 0.5 * (bed_top + y[-1])))
    edges = np.linspace(t[0], t[-1], blocks + 1)
    rows = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m, mg = (t >= lo) & (t <= hi), (tg >= lo) & (tg <= hi)
        rows.append({"t": [float(lo), float(hi)], "driving_gradient": float(G[mg].mean()),
                     "u_rms_mid": float(np.sqrt(max(uu[m, mid].mean(), 0))),
                     "v_rms_mid": float(np.sqrt(max(vv[m, mid].mean(), 0))),
                     "max_reynolds_shear": float((-uv[m]).max(axis=1).mean())})
    return {"y_mid": float(y[mid]), "bed_top": float(bed_top), "blocks": rows}


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--coupled"]
    out = decay(Path(args[0]), *(int(a) for a in args[2:3]), record=FLUID if "--coupled" in sys.argv else SPINUP_FLUID)
    Path(args[1]).write_text(json.dumps(out, indent=2) + "\n")
    for r in out["blocks"]:
        print(f"{r['t'][0]:.2f}-{r['t'][1]:.2f} s: G {r['driving_gradient']:.4f} m/s^2, u_rms {r['u_rms_mid']:.4f}, "
              f"v_rms {r['v_rms_mid']:.4f} m/s, -u'v' max {r['max_reynolds_shear']:.2e} m^2/s^2")
