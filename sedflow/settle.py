"""`sedflow settle RUN`: the initial bed (paper §4.1): grains fall from random positions
under gravity, with collisions and no fluid, in LIGGGHTS on its own, until every grain
is slower than `placement.settle_speed`; the lowest `frozen_layers` diameters become the
rough fixed bottom (type 3). A `bed_shape` is then carved into the flat bed and the
rest settles again (dem/reshape.in). Writes dem/bed.data, which dem/in.liggghts reads, and
dem/bed.json (steps, grains, the bed's packing eps_bed and its height hb)."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from sedflow.bed import FROZEN, frozen_types, write_data
from sedflow.config import load_case
from sedflow.coupling.dem import make_transport

CHUNK = 2000    # DEM steps between checks


def packing(y: np.ndarray, r: np.ndarray, dp: float, size) -> dict:
    """The bed's solid fraction (Eq. 8, 3-6 dp) and hb (<eps_s> = 0.10) of the exact
    spheres: the packing the settling gave, which the flowing bed keeps."""
    from sedflow.analysis.profiles import bed_height, bed_solid_fraction, slab_edges, solid_fraction_profile
    lx, ly, lz = size
    edges = slab_edges(ly, dp / 10)      # the slabs of case1-metrics' profiles
    eps = solid_fraction_profile(y, r, edges, lx, lz)
    return {"eps_bed": bed_solid_fraction(y, r, dp, lx, lz),
            "hb": bed_height(0.5 * (edges[1:] + edges[:-1]), eps)}


def settled_speed(speed: np.ndarray, quantile: float) -> float:
    """The speed that `quantile` of the grains are at or below (1: the fastest grain's):
    the bed is settled when it is below settle_speed."""
    k = math.ceil(quantile * speed.size - 1e-9) - 1      # the slowest ceil(q n) grains
    return float(np.partition(speed, k)[k])


def _settle(cfg, dem_dir: Path, script: str, log: str):
    """Run a LIGGGHTS input in chunks until every grain (or settle_quantile of them) is
    slower than settle_speed."""
    pl = cfg.particles.placement
    with make_transport("files", dem_dir / script, dem_dir, dem_dir / log, cfg.coupling.timeout, CHUNK) as dem:
        dem.start()
        steps = 0
        while True:
            dem.advance(CHUNK)
            steps += CHUNK
            st = dem.state()
            speed = np.linalg.norm(st.v, axis=1)
            vmax = float(speed.max())
            slow = settled_speed(speed, pl.settle_quantile)
            print(f"[{cfg.name} {Path(script).stem}] step {steps}  grains {st.ids.size}  "
                  f"max speed {vmax:.2e} m/s" + (f" ({pl.settle_quantile:g} of them below {slow:.2e})"
                                                  if pl.settle_quantile < 1 else ""), flush=True)
            if slow < pl.settle_speed:
                return st, steps, vmax
            if steps >= pl.settle_max_steps:
                raise RuntimeError(f"bed of {cfg.name} still moving after {steps} steps "
                                   f"(max speed {vmax:.3g} m/s); see {dem_dir / log}")


def carve(x: np.ndarray, r: np.ndarray, shape, dp: float, size) -> np.ndarray:
    """Mask of the grains a flat bed keeps under the profile of `shape`: the crest at
    the flat bed's eps_s interface, the troughs shape.height below it; a grain stays
    where its centre is below the surface."""
    from sedflow.analysis.dunes import bed_profile
    top = float(bed_profile(x, r, size, dp)[1].mean())
    surface = top - shape.height * (1 - shape.profile(x[:, 0]))
    return x[:, 1] < surface


def settle(run_dir: Path) -> dict:
    run_dir = Path(run_dir)
    cfg = load_case(run_dir / "case.yaml")
    p = cfg.particles
    dem_dir = run_dir / "dem"
    st, steps, vmax = _settle(cfg, dem_dir, "settle.in", "log.settle")
    if st.ids.size != p.count:
        raise RuntimeError(f"only {st.ids.size} of {p.count} grains were inserted; enlarge "
                           f"particles.placement.region (log: {dem_dir / 'log.settle'})")
    shape, info = p.placement.bed_shape, {}
    if shape is not None:
        # shaped as by hand: the grains above the profile go, the rest settle again
        keep = carve(st.x, st.radius, shape, p.diameter, cfg.domain.size)
        write_data(dem_dir / "carved.data", cfg.domain.size, st.x[keep], 2 * st.radius[keep],
                   np.full(int(keep.sum()), p.density), frozen_types(st.x[keep, 1], p.diameter, p.frozen_layers))
        st, more, vmax = _settle(cfg, dem_dir, "reshape.in", "log.reshape")
        from sedflow.analysis.dunes import shape_measures
        info = {"removed": int((~keep).sum()), "reshape_steps": more,
                "shape": shape_measures(st.x, st.radius, cfg.domain.size, p.diameter)}
    types = frozen_types(st.x[:, 1], p.diameter, p.frozen_layers)
    write_data(dem_dir / "bed.data", cfg.domain.size, st.x, 2 * st.radius,
               np.full(st.ids.size, p.density), types)
    info = {"steps": steps, "grains": int(st.ids.size), "frozen": int((types == FROZEN).sum()),
            "max_speed": vmax, "bed_top": float(np.percentile(st.x[:, 1] + st.radius, 99)),
            **packing(st.x[:, 1], st.radius, p.diameter, cfg.domain.size), **info}
    (dem_dir / "bed.json").write_text(json.dumps(info, indent=2))
    return info
