"""Case 1, 'flat bed in motion' (Sun & Xiao 2016, §4.1-4.2, Table 2, Figs. 3-5), and any
case of the user's own whose regime is a flat bed in motion.

Coordinates: x streamwise, y vertical (bottom wall y = 0, top wall y = Ly), x and z
periodic. Every time average is over the steady window of the record (windows.py: by
default its second half; for the paper's 3 s runs 1.5-3 s, the choice checked in
docs/validation/README.md, Case 1); the standard errors come from 5 block averages of
that window, and qp_drift (last block minus first, over the mean) says how stationary
the window was.

What is measured from a run folder runs/<case>/ (see `analyse_case1`):
- qp(t), Eq. 9: particle volume flux per unit width, m^2/s;
- <eps_s>(y) from the particles (exact sphere-slab volumes), hb, hf = Ly - hb, eps_bed (Eq. 8);
  hb also from the averaged eps_s field (the paper's definition; bandwidth-dependent, reported);
- qf, Re_bulk (Eq. 6) and Phi_Pois (Eq. 7) from output/fluid.h5;
- the mobile layer thickness hm and the velocity-profile scales Um_f and h*.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np
import yaml

from sedflow.analysis.metrics import metric
from sedflow.analysis.mobile_layer import mobile_layer
from sedflow.analysis.numbers import galileo_number, gravity, q_visc_d, q_visc_h, shields_poiseuille
from sedflow.analysis.profiles import (bed_height, bed_solid_fraction, bed_top_excess, clear_fluid_drag_fraction,
                                       fluid_flow_rate, sediment_flux, slab_edges, solid_fraction_profile,
                                       velocity_maximum)
from sedflow.analysis.references import CASE1_DURATION, H_STAR_OVER_HF, hm_regression, qp_regression, table2_row
from sedflow.analysis.windows import block_stats, steady_mask, steady_stats
from sedflow.bed import FROZEN
from sedflow.coupling.layout import FLUID, PARTICLES

__all__ = ["ARRAYS", "analyse_case1", "case1_metrics", "metrics_from_analysis", "read_case", "read_particles",
           "read_series", "write_case1", "write_series"]


# ---------------------------------------------------------------- run folder
def read_case(run_dir: Path) -> dict:
    """The few case.yaml entries the analysis needs (plain YAML: no schema coupling)."""
    c = yaml.safe_load((Path(run_dir) / "case.yaml").read_text())
    lx, ly, lz = c["domain"]["size"]
    p, f = c["particles"], c["fluid"]
    return {"lx": lx, "ly": ly, "lz": lz, "dp": p["diameter"], "rho_p": p["density"],
            "rho_f": f["rho"], "nu": f["nu"], "g": gravity(c)}


def read_particles(path: Path, t_start: float | None = None, t_end: float | None = None) -> dict:
    """particles.h5: time and up,x of the mobile grains for every record (for qp(t)); x, v
    of the steady records; radius; the mobile mask (not frozen: FROZEN grains are bed)."""
    with h5py.File(path) as h5:
        t = h5[PARTICLES.time][:]
        idx = np.nonzero(steady_mask(t, t_start, t_end))[0]
        steady = slice(idx[0], idx[-1] + 1)
        mobile = h5[PARTICLES.type][:] != FROZEN
        v = h5[PARTICLES.v]
        return {"time": t, "vx_mobile": v[:, :, 0][:, mobile], "x": h5[PARTICLES.x][steady],
                "v": v[steady], "radius": h5[PARTICLES.radius][:], "mobile": mobile}


def analyse_case1(run_dir: Path, t_start: float | None = None, bin_width: float | None = None,
                  t_end: float | None = None) -> dict:
    """Every Case 1 quantity of one run folder: arrays (series, profiles) and scalars (SI).
    bin_width: slab thickness of the particle profiles, default dp/10."""
    run_dir = Path(run_dir)
    c = read_case(run_dir)
    dp, lx, ly, lz, nu = c["dp"], c["lx"], c["ly"], c["lz"], c["nu"]
    p = read_particles(PARTICLES.path(run_dir), t_start, t_end)
    t, r, mob = p["time"], p["radius"], p["mobile"]
    qp = sediment_flux(p["vx_mobile"], dp, lx, lz)
    window = steady_mask(t, t_start, t_end)
    qp_mean, qp_std = steady_stats(t, qp, t_start, t_end)
    _, qp_err, qp_blocks = block_stats(t, qp, t_start, t_end=t_end)

    edges = slab_edges(ly, bin_width or dp / 10)
    yc = 0.5 * (edges[1:] + edges[:-1])
    heights = p["x"][:, :, 1]           # all grains, frozen ones too: they are bed
    eps = np.mean([solid_fraction_profile(yk, r, edges, lx, lz) for yk in heights], axis=0)
    eps_bed = float(np.mean([bed_solid_fraction(yk, r, dp, lx, lz) for yk in heights]))
    hb = bed_height(yc, eps)
    hf = ly - hb
    # no definition of hm reaches below the deepest bottom of a grain that can move (the
    # frozen layers' top): hm's largest value in this bed
    hm_bound = hb - float(np.min(heights[:, mob] - r[mob]))

    with h5py.File(FLUID.path(run_dir)) as h5:
        tf, y_f, y_edges = h5[FLUID.time][:], h5[FLUID.y][:], h5[FLUID.y_edges][:]
        sel = steady_mask(tf, t_start, t_end)
        eps_f, ux = h5[FLUID.eps_s][:][sel].mean(axis=0), h5[FLUID.Ux][:][sel].mean(axis=0)
        drag = h5[FLUID.drag_x][:][sel].mean(axis=0) if FLUID.drag_x in h5 else np.full_like(ux, np.nan)
    qf = fluid_flow_rate(y_edges, eps_f, ux)
    # the paper's own hb: <eps_s> = 0.10 of the averaged (smoothed) field the fluid sees
    hb_field = bed_height(y_f, eps_f)
    um, y_max = velocity_maximum(y_f, ux)
    ga = galileo_number(dp, c["rho_p"], c["rho_f"], nu, c["g"])
    ml = mobile_layer(p["x"], p["v"], r, mob, edges, lx, lz, um, hb)
    re_bulk = qf / nu
    return {
        "time": t, "qp": qp,
        "y": yc, "eps_s": eps, "eps_s_moving": ml["eps_s_moving"], "up_x": ml["up_x"],
        "y_fluid": y_f, "Ux": ux, "eps_s_fluid": eps_f, "drag_x": drag,
        "scalars": {
            "dp": dp, "Lx": lx, "Ly": ly, "Lz": lz, "nu": nu, "Ga": ga,
            "t_start": float(t[window][0]), "t_end": float(t[window][-1]), "t_record_end": float(t[-1]),
            "qp_mean": qp_mean, "qp_std": qp_std, "qp_err": qp_err,
            "qp_drift": float((qp_blocks[-1] - qp_blocks[0]) / qp_mean) if qp_mean else 0.0,
            **{k: ml[k] for k in ("hm", "hm_err", "hm_ku2014", "hm_ku2014_err")}, "hm_bound": hm_bound,
            "drag_clear_fluid_fraction": clear_fluid_drag_fraction(y_edges, drag, yc, eps),
            "hb": hb, "hf": hf, "eps_bed": eps_bed,
            "hb_excess": bed_top_excess(hb, r, lx, lz, eps_bed),
            "hb_eps_field": hb_field, "hf_eps_field": ly - hb_field,
            "qf": qf, "re_bulk": re_bulk, "phi_pois": shields_poiseuille(re_bulk, ga, dp, hf),
            "q_visc_D": q_visc_d(ga, nu), "q_visc_h": q_visc_h(ga, nu, dp, hf),
            "Um_f": um, "h_star": ly - y_max,
        },
    }


def metrics_from_analysis(a: dict, row: dict | None) -> dict:
    """The Case 1 metrics (metric shape) from `analyse_case1` output and a TABLE2 row. A
    case without one (the user's own flat bed) is held to what holds for any flat bed in
    motion: the DNS regressions at its measured Phi_Pois, h*/hf and no drag in clear
    fluid; its eps_bed is reported against Table 2's mean (0.60)."""
    s = a["scalars"]
    dp, phi = s["dp"], s["phi_pois"]
    qvd = s["q_visc_D"]
    bound = {"bound": s["hm_bound"] / dp} if "hm_bound" in s else {}     # series of before it: none
    out = {
        **({"phi_pois": metric(phi, row["phi_pois"], 0.25, "-", report_only=True)} if row else {}),
        "simulated_time": metric(s["t_record_end"], CASE1_DURATION[0], 0.01, "s",
                                 reference_source=CASE1_DURATION[1]),
        "qp_over_qviscD": metric(s["qp_mean"] / qvd, float(qp_regression(phi)), 0.25, "-",
                                 std=s["qp_std"] / qvd, stderr=s["qp_err"] / qvd,
                                 window=[s["t_start"], s["t_end"]], phi_pois=phi,
                                 reference_source="1.66 Phi_Pois^3.08 at the measured Phi_Pois"),
        "hm_over_dp": metric(s["hm"] / dp, float(hm_regression(phi)), 0.25, "-", phi_pois=phi,
                             stderr=s["hm_err"] / dp, **bound,
                             reference_source="38.01 Phi_Pois^2.03 at the measured Phi_Pois"),
        "hm_over_dp_ku2014": metric(s["hm_ku2014"] / dp, float(hm_regression(phi)), 0.25, "-",
                                    phi_pois=phi, stderr=s["hm_ku2014_err"] / dp, report_only=True, **bound,
                                    reference_source="38.01 Phi_Pois^2.03; hm of <up,x>(y), mobile_layer"),
        "eps_bed_abs": metric(s["eps_bed"], row["eps_bed"] if row else 0.60, 0.03, "-", absolute=True,
                              **({} if row else {"report_only": True})),
        **({"hf_over_dp": metric(s["hf"] / dp, row["hf_over_dp"], 0.05, "-"),
            # hb where the smoothed field (the paper's eps_s) is 0.10: it depends on the
            # averaging bandwidth, so it is reported, not held to Table 2
            "hf_over_dp_eps_field": metric(
                s["hf_eps_field"] / dp, row["hf_over_dp"], 0.05, "-", report_only=True,
                reference_source="Table 2, hb from the averaged eps_s field (the paper's §4.1)"),
            "re_bulk": metric(s["re_bulk"], row["Re"], 0.1, "-")} if row else {}),
        "h_star_over_hf_abs": metric(s["h_star"] / s["hf"], *H_STAR_OVER_HF, "-", absolute=True,
                                     reference_source="Fig. 5d: 0.5-0.7"),
    }
    if math.isfinite(s["drag_clear_fluid_fraction"]):     # runs that recorded drag_x
        out["drag_clear_fluid_fraction_abs"] = metric(
            s["drag_clear_fluid_fraction"], 0.0, 1e-6, "-", absolute=True,
            reference_source="no drag where there are no grains")
    return out


def case1_metrics(run_dir: Path, reference_row: dict, t_start: float | None = None,
                  t_end: float | None = None) -> dict:
    """Metrics of one Case 1 run against its Table 2 row (see `metrics_from_analysis`)."""
    return metrics_from_analysis(analyse_case1(run_dir, t_start, t_end=t_end), reference_row)


# ---------------------------------------------------------------- files
ARRAYS = ("time", "qp", "y", "eps_s", "eps_s_moving", "up_x", "y_fluid", "Ux", "eps_s_fluid", "drag_x")


def write_series(path: Path, a: dict, case: str, table2_key: str) -> None:
    """series.h5: datasets time, qp (m^2/s), y, eps_s, eps_s_moving, up_x (m/s) (particle
    profiles on slab centres), y_fluid, Ux, eps_s_fluid, drag_x (steady-mean fluid profiles,
    drag_x the x-momentum the fluid loses to the grains, N/m^3); root attributes:
    every scalar of `analyse_case1` (SI) plus case and table2 (e.g. '1a')."""
    with h5py.File(path, "w") as h5:
        for name in ARRAYS:
            h5[name] = np.asarray(a[name], dtype=float)
        for k, val in a["scalars"].items():
            h5.attrs[k] = val
        h5.attrs["case"], h5.attrs["table2"] = case, table2_key


def read_series(path: Path) -> dict:
    """Inverse of `write_series`: arrays at the top level, attributes under 'scalars'."""
    with h5py.File(path) as h5:
        out = {name: h5[name][:] for name in ARRAYS if name in h5}
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in h5.attrs.items()}
    out["case"], out["table2"] = str(attrs.pop("case")), str(attrs.pop("table2"))
    out["scalars"] = {k: float(v) for k, v in attrs.items()}
    return out


def write_case1(run_dir: Path, out_dir: Path, case_name: str | None = None,
                t_start: float | None = None, t_end: float | None = None) -> dict:
    """Analyse runs/<case>/ and write out_dir/metrics.json and out_dir/series.h5.
    case_name (default: the run folder's name) picks the Table 2 row, e.g. 'case1a_smoke' -> 1a."""
    run_dir, out_dir = Path(run_dir), Path(out_dir)
    case_name = case_name or run_dir.name
    key, row = table2_row(case_name)
    a = analyse_case1(run_dir, t_start, t_end=t_end)
    m = metrics_from_analysis(a, row)
    out_dir.mkdir(parents=True, exist_ok=True)
    write_series(out_dir / "series.h5", a, case_name, key)
    (out_dir / "metrics.json").write_text(json.dumps(m, indent=2) + "\n")
    return m
