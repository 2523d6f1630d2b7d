"""`sedflow settle RUN`: the initial bed (paper §4.1): grains fall from random positions
under gravity, with collisions and no fluid, in LIGGGHTS on its own, until every grain
is slower than `placement.settle_speed`; the lowest `frozen_layers` diameters become the
rough fixed bottom (type 3). Writes dem/bed.data, which dem/in.liggghts reads, and
dem/bed.json (steps, grains, the bed's packing eps_bed and its height hb)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from sedflow.bed import FROZEN, frozen_types, write_data
from sedflow.config import load_case
from sedflow.coupling.dem import make_transport

CHUNK = 2000    # DEM steps between checks


def packing(y: np.ndarray, r: np.ndarray, dp: float, size) -> dict:
    """The bed's solid fraction (Eq. 8, 3-6 dp) and hb (<eps_s> = 0.10) of the exact
    spheres: the packing the settling gave, which the flowing bed keeps."""
    from sedflow.analysis.case1 import bed_height, bed_solid_fraction, slab_edges, solid_fraction_profile
    lx, ly, lz = size
    edges = slab_edges(ly, dp / 10)      # the slabs of case1-metrics' profiles
    eps = solid_fraction_profile(y, r, edges, lx, lz)
    return {"eps_bed": bed_solid_fraction(y, r, dp, lx, lz),
            "hb": bed_height(0.5 * (edges[1:] + edges[:-1]), eps)}


def settle(run_dir: Path) -> dict:
    run_dir = Path(run_dir)
    cfg = load_case(run_dir / "case.yaml")
    p = cfg.particles
    dem_dir = run_dir / "dem"
    with make_transport("files", dem_dir / "settle.in", dem_dir, dem_dir / "log.settle",
                        cfg.coupling.timeout, CHUNK) as dem:
        dem.start()
        steps = 0
        while True:
            dem.advance(CHUNK)
            steps += CHUNK
            st = dem.state()
            vmax = float(np.linalg.norm(st.v, axis=1).max())
            print(f"[{cfg.name} settle] step {steps}  grains {st.ids.size}  max speed {vmax:.2e} m/s",
                  flush=True)
            if vmax < p.placement.settle_speed:
                break
            if steps >= p.placement.settle_max_steps:
                raise RuntimeError(f"bed of {cfg.name} still moving after {steps} steps "
                                   f"(max speed {vmax:.3g} m/s); see {dem_dir / 'log.settle'}")
    if st.ids.size != p.count:
        raise RuntimeError(f"only {st.ids.size} of {p.count} grains were inserted; enlarge "
                           f"particles.placement.region (log: {dem_dir / 'log.settle'})")
    types = frozen_types(st.x[:, 1], p.diameter, p.frozen_layers)
    write_data(dem_dir / "bed.data", cfg.domain.size, st.x, 2 * st.radius,
               np.full(st.ids.size, p.density), types)
    info = {"steps": steps, "grains": int(st.ids.size), "frozen": int((types == FROZEN).sum()),
            "max_speed": vmax, "bed_top": float(np.percentile(st.x[:, 1] + st.radius, 99)),
            **packing(st.x[:, 1], st.radius, p.diameter, cfg.domain.size)}
    (dem_dir / "bed.json").write_text(json.dumps(info, indent=2))
    return info
