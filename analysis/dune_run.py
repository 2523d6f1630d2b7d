"""`sedflow dune-metrics RUN OUT --kind small_dune|vortex_dune`: one dune run analysed into
OUT/metrics.json, OUT/dunes.h5 and Fig. 7-9 (fig7_space_time, fig8_side_view,
fig9_q_criterion).

The analysed window: the second half of the record for a run from a flat bed (a form has
to grow first); from 10 % of the record on for a seeded one (`bed_shape`: the flow takes
a few H/ub to adjust to the carved form, the crest has to travel as far as it can).
Scales (numbers.py): ub = Ubar Ly / hf (mean_velocity is the domain average) with hf = Ly
- the mean interface height; H = hf/2 in a closed channel (2a), hf in an open one
(free-slip top, 2b).
A run is reduced when it is shorter than its reference duration (formation: the paper's
35 / 50 s; seeded: the paper-scale seeded entries' 10 s) or its box is smaller than
Table 1's; a reduced run's metrics are reported only (report_only), never passed or
failed against the paper.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np

from sedflow.analysis.dune_flow import reattachment
from sedflow.analysis.dune_metrics import (crest_positions, exner, growth, lee_front_positions, line_fit,
                                           mode_rates, seeded_mode)
from sedflow.analysis.dune_plots import growth_record_figure, q_criterion_figure, side_view_figure, space_time_figure
from sedflow.analysis.dunes import FAST, analyse_dunes, bed_profile, measures_of_frames, profile_measures
from sedflow.analysis.metrics import is_reduced, metric
from sedflow.analysis.numbers import (bulk_velocity, channel_scale, galileo, gravity, shields,
                                      shields_poiseuille, ug_of)
from sedflow.analysis.profiles import sediment_flux
from sedflow.analysis.references import CASE2_DURATION, REATTACHMENT, TABLE1_BOX, TABLE3, TABLE3_SOURCE
from sedflow.analysis.regime import estimated_bed_height
from sedflow.analysis.settling import schiller_naumann_terminal_velocity
from sedflow.analysis.transport import transport_metric
from sedflow.analysis.windows import flux_trend, steady_mask
from sedflow.coupling.layout import BED, FLUID, PARTICLES

__all__ = ["MIN_TRAVEL_DP", "SEEDED_DURATION", "SEEDED_WINDOW", "dune_metrics", "reattachment_metric",
           "reductions", "refresh_from_profiles", "scales", "transport_stage", "window_start", "write_dunes"]

SEEDED_DURATION = 10.0     # s: the paper-scale seeded entries (case2a_seeded, case2b_seeded)
SEEDED_WINDOW = 0.1        # a seeded run's window starts at 10 % of the record
# a seeded run must move its crest at least this far (dp) for its migration to be measured:
# a few bins of the profile, beyond a shift the grains' noise could make
MIN_TRAVEL_DP = 3.0


def window_start(t: np.ndarray, seeded: bool) -> float:
    return float(t[0] + (SEEDED_WINDOW if seeded else 0.5) * (t[-1] - t[0]))


def reductions(size, kind: str, t_end: float, duration: float) -> list[str]:
    """What makes a run reduced: its box smaller than Table 1's, its time shorter."""
    out = [f"box {size[i] * 1e3:g} mm < Table 1's {TABLE1_BOX[kind][i] * 1e3:g} mm in {ax}"
           for i, ax in enumerate("xyz") if size[i] < 0.99 * TABLE1_BOX[kind][i]]
    if t_end < 0.99 * duration:
        out.append(f"{t_end:.3g} s < {duration:g} s")
    return out


def scales(mean_height: float, ly: float, fluid: dict) -> dict:
    """hf, ub = Ubar Ly / hf and H (hf/2 closed, hf open channel)."""
    hf = ly - mean_height
    return {"hf": hf, "ub": bulk_velocity(fluid["mean_velocity"], ly, hf),
            "H": channel_scale(hf, fluid.get("top", "wall") == "slip")}


def transport_stage(run_dir: Path, c: dict, qp: float, t_start: float) -> dict:
    """The bed's Shields number beside the grain flux qp (m^2/s) of the window:
    Phi = u_tau^2 / ug^2 with the bed shear stress tau_b = rho u_tau^2 the x-momentum the
    fluid loses to the grains per unit bed area (output/fluid.h5 `drag_x` integrated over
    y): in a periodic channel at steady state that is the bed's whole share of the
    driving force, whatever the bed's shape."""
    ug = ug_of(c)
    out = {"qp": qp, "ug": ug}
    fluid_h5 = FLUID.path(run_dir)
    if fluid_h5.exists():
        with h5py.File(fluid_h5) as h:
            tf, drag, edges = h[FLUID.time][:], h[FLUID.drag_x][:], h[FLUID.y_edges][:]
        tau_b = float((drag[steady_mask(tf, t_start)] * np.diff(edges)).sum(axis=1).mean())
        out.update(tau_b=tau_b, phi=shields(tau_b / c["fluid"]["rho"], ug))
    return out


def dune_metrics(a: dict, s: dict, kind: str, reduced: bool, shape: dict | None = None) -> tuple[dict, dict | None]:
    """The metrics of `analyse_dunes` (or `profile_measures`) output a and the run's
    scalars s (ub, H; with grain velocities: solid_fraction, suspended_fraction, u_term;
    with a fluid record: qp, ug, phi): Table 3's height, wavelength and migration speed,
    the crest travel, the amplitude growth, the lee slope; the Exner ratio and the
    suspended share where a holds the grain flux q. shape: the seeded bed_shape, if any.
    Returns (metrics, the Exner measures or None). The reference_source texts are those of
    the committed metrics.json, kept so that a re-analysis reproduces them: "issue 21" is the
    project's task that set the 3 dp travel and the +-30 % Exner targets, "REFERENCE §9" its
    notes on dune morphodynamics (the Exner relation)."""
    dp, ub, lx, sel = s["dp"], s["ub"], s["Lx"], a["window"]
    t, mig, paper = a["time"][sel], a["migration"], TABLE3[kind]
    only = {"report_only": True} if reduced else {}
    c_ub, (lo, hi) = mig["speed"] / ub, paper["migration"]["experiment"]
    crest = crest_positions(a["x"], a["h"][sel], lx)
    front = lee_front_positions(a["x"], a["h"][sel], lx)
    front_fit = line_fit(t, front)
    g = growth(a["amplitudes"][:, 0], t, s["H"] / ub)
    seeded = {"seeded": shape["height"] / dp} if shape else {}
    mode_mig, mode_growth = {}, {}
    if shape:       # the seeded wavelength's own mode: its speed and growth
        mode = seeded_mode(a["h"][sel] - a["h"][sel].mean(axis=1, keepdims=True), lx, shape["wavelength"])
        fit, mg = line_fit(t, mode["displacement"]), growth(mode["amplitude"], t, s["H"] / ub)
        mode_mig = {"seeded_mode_speed": fit["slope"] / ub, "seeded_mode_uncertainty": fit["uncertainty"] / ub,
                    "seeded_mode_travel_dp": float(mode["displacement"][-1] / dp)}
        mode_growth = {"seeded_mode_rate": mg["rate"], "seeded_mode_uncertainty": mg["uncertainty"],
                       "seeded_mode_wavelength_dp": shape["wavelength"] / dp,
                       "seeded_mode_amplitude_first_dp": float(mode["amplitude"][0] / dp),
                       "seeded_mode_amplitude_last_dp": float(mode["amplitude"][-1] / dp)}
    m = {
        "dune_height_over_dp": metric(s["amplitude_rms"] / dp, paper["height"]["paper CFD-DEM"], 0.5, "-",
                                      crest_to_trough=s["crest_to_trough"] / dp, definition="sqrt(2) rms h'",
                                      **seeded, **only),
        "wavelength_over_dp": metric(s["wavelength_spectrum"] / dp, paper["wavelength"]["paper CFD-DEM"], 0.25, "-",
                                     correlation=s["wavelength_correlation"] / dp, **only),
        "migration_speed_over_ub": metric(
            c_ub, paper["migration"]["paper CFD-DEM"], 0.5, "-", uncertainty=mig["uncertainty"] / ub,
            stderr=mig["stderr"] / ub, block_spread=mig["block_spread"] / ub, speed=mig["speed"],
            dns=paper["migration"]["DNS"], experiment=[lo, hi], within_experiment=bool(lo <= c_ub <= hi),
            method="slope of the cross-correlation displacement of h'(x, t) fitted over the window",
            lee_front_speed=front_fit["slope"] / ub, lee_front_uncertainty=front_fit["uncertainty"] / ub,
            reference_source=TABLE3_SOURCE, **mode_mig, **only),
        "crest_travel_dp": metric(mig["travel"] / dp, MIN_TRAVEL_DP, 0.0, "-", at_least=True,
                                  fitted=mig["speed"] * (t[-1] - t[0]) / dp,
                                  highest_point=float(crest[-1] - crest[0]) / dp, lee_front=float(front[-1] - front[0]) / dp,
                                  window=[float(t[0]), float(t[-1])],
                                  reference_source="a seeded run moves its crest at least 3 dp (issue 21)", **only),
        "amplitude_growth_rate": metric(
            g["rate"], 0.0, 2 * g["uncertainty"], "ub/H", absolute=True, report_only=True,
            uncertainty=g["uncertainty"], per_second=g["per_second"], H=s["H"],
            e_folding_H_over_ub=1 / g["rate"] if g["rate"] > 0 else None,
            amplitude_first_dp=float(a["amplitudes"][0, 0] / dp), amplitude_last_dp=float(a["amplitudes"][-1, 0] / dp),
            comparison="steady within 2 uncertainties", reference_source="no published rate: 0 keeps the amplitude",
            **mode_growth),
        "lee_slope_deg": metric(float(np.mean(a["lee"])), shape.get("lee_angle", 30.0) if shape else 30.0, 0.2, "deg",
                                uncertainty=float(np.std(a["lee"]) / math.sqrt(max(len(a["lee"]) - 1, 1))),
                                last=float(a["lee"][-1]), report_only=True if kind == "small_dune" else reduced,
                                reference_source="the angle of repose (~30 deg for friction-0.4 spheres; the seeded lee)"),
    }
    if not shape:   # from a flat bed: which wavelengths grow (down to 4 dp: 4 bins of the profile)
        hp = a["h"][sel] - a["h"][sel].mean(axis=1, keepdims=True)
        modes = mode_rates(hp, t, lx, s["H"] / ub, 4 * dp, ub)
        fast = max(modes, key=lambda mo: mo["rate"])
        m["fastest_mode_growth_rate"] = metric(
            fast["rate"], 0.0, 2 * fast["uncertainty"], "ub/H", absolute=True, report_only=True,
            uncertainty=fast["uncertainty"], wavelength_dp=fast["wavelength"] / dp,
            amplitude_first_dp=fast["amplitude_first"] / dp, amplitude_last_dp=fast["amplitude_last"] / dp,
            growing=[mo["wavelength"] / dp for mo in modes if mo["rate"] > 2 * mo["uncertainty"]],
            modes=[{k: (v / dp if k.startswith(("wavelength", "amplitude")) else v) for k, v in mo.items()}
                   for mo in modes],
            comparison="a mode grows where its rate exceeds 2 uncertainties",
            reference_source="no published rate; Table 3: a 156 dp dune forms in ~1000 H/ub")
    ex = None
    if "q" in a:
        ex = exner(a["h"][sel], a["q"][sel], a["x"], mig["displacement"], lx, mig["speed"], mig["uncertainty"],
                   s["solid_fraction"])
        m["exner_ratio"] = metric(ex["ratio"], 1.0, 0.3, "-", uncertainty=ex["uncertainty"], fit_ratio=ex["fit_ratio"],
                                  q_crest=ex["q_crest"], q_trough=ex["q_trough"], solid_fraction=s["solid_fraction"],
                                  height_dp=ex["height"] / dp, celerity=mig["speed"],
                                  reference_source="Exner: c (1 - n) H_d = q_crest - q_trough for a form that "
                                                   "keeps its shape (REFERENCE §9); target +-30 % (issue 21)", **only)
        m["suspended_fraction"] = metric(s["suspended_fraction"], 0.1, 0.0, "-", at_least=True, report_only=True,
                                         by_velocity=s["suspended_by_velocity"], u_term=s["u_term"],
                                         definition="the share of the grain flux carried more than 2 dp above the "
                                                    "local interface (by_velocity: by grains with ux > 3 u_term)",
                                         reference_source="the suspended regime: >= 10 % of the flux")
    if "phi" in s:
        m["transport_rate_q_star"] = transport_metric(s, kind, reduced)
    return m, ex


def reattachment_metric(flow: dict, height: float, reduced: bool) -> dict:
    lo, hi = REATTACHMENT["subaqueous"]
    return metric(flow["length"] / height, 0.5 * (lo + hi), (hi - lo) / (lo + hi), "-",
                  range=[lo, hi], cfd_range=list(REATTACHMENT["cfd"]), separated=flow["separated"],
                  reattached=flow["reattached"], snapshots=flow["snapshots"],
                  cell_length_over_height=flow["cell_length"] / height,
                  separation_over_height=None if flow["separation"] is None else flow["separation"] / height,
                  reference_source=REATTACHMENT["source"], **({"report_only": True} if reduced else {}))


def write_dunes(run_dir: Path, out_dir: Path, kind: str, reduced: bool = False,
                t_start: float | None = None) -> dict:
    """Analyse run_dir/output/particles.h5 (every grain, the frozen ones are bed too; the
    profiles from output/bed.h5 where the run wrote one, its last grains for Fig. 8) and
    the fluid snapshots; write out_dir/metrics.json, dunes.h5 and the figures."""
    import yaml
    run_dir, out_dir = Path(run_dir), Path(out_dir)
    c = yaml.safe_load((run_dir / "case.yaml").read_text())
    size, p, fl = c["domain"]["size"], c["particles"], c["fluid"]
    dp, shape = p["diameter"], (p.get("placement") or {}).get("bed_shape")
    u_term = schiller_naumann_terminal_velocity(dp, p["density"], fl["rho"], fl["nu"], gravity(c))
    a = None
    if BED.path(run_dir).exists():           # the run's own bed record: every frame since t = 0
        with h5py.File(BED.path(run_dir)) as b:
            t, exchange = b[BED.time][:], b[BED.exchange][:]
            t_start = window_start(t, bool(shape)) if t_start is None else t_start
            a = measures_of_frames(b[BED.x][:], t, b[BED.h][:], b[BED.solid][:], dp, size[0], t_start,
                                   b[BED.q][:], b[BED.sums][:])
    with h5py.File(PARTICLES.path(run_dir)) as f:
        r = f[PARTICLES.radius][:]
        if a is None:                        # from the grains' records
            t = f[PARTICLES.time][:]
            exchange = f[PARTICLES.exchange][:] if PARTICLES.exchange in f else None
            t_start = window_start(t, bool(shape)) if t_start is None else t_start
            a = analyse_dunes(f[PARTICLES.x], t, r, size, dp, t_start=t_start, v=f[PARTICLES.v],
                              u_fast=FAST * u_term)
        x_last, vx_last = f[PARTICLES.x][-1], f[PARTICLES.v][-1, :, 0]
    s, sel = a["scalars"], a["window"]
    total = a["vsum"][sel].sum()
    lifted, fast = (float(a[k][sel].sum() / total) if total > 0 else 0.0 for k in ("vlifted", "vfast"))
    s.update(scales(s["mean_height"], size[1], fl), u_term=u_term, suspended_fraction=lifted,
             suspended_by_velocity=fast)
    qp = sediment_flux(a["vsum"][:, None], dp, size[0], size[2])        # qp(t), Eq. 9, every record
    trend = flux_trend(t, qp, t_start)
    s.update(transport_stage(run_dir, c, float(qp[sel].mean()), t_start), flux_drift=trend["drift"],
             flux_steady=trend["steady"], Ga=galileo(c))
    # Eq. 7 at the bed's mean height: Re_bulk = ub hf / nu (the flow rate over the bed)
    s["phi_pois"] = shields_poiseuille(s["ub"] * s["hf"] / fl["nu"], s["Ga"], dp, s["hf"])
    duration = SEEDED_DURATION if shape else CASE2_DURATION[kind]
    why = reductions(size, kind, float(t[-1]), duration) + (["--reduced"] if reduced else [])
    m, ex = dune_metrics(a, s, kind, bool(why), shape)
    bed = run_dir / "dem" / "bed.json"
    if shape and bed.exists():                       # the seeded form as it settled, before the flow
        settled = json.loads(bed.read_text()).get("shape", {})
        m["dune_height_over_dp"]["settled"] = settled.get("crest_to_trough_dp")
        m["lee_slope_deg"]["settled"] = settled.get("lee_slope_deg")
    mig = a["migration"]
    flow = reattachment(run_dir, (s["t_start"], s["t_end"]), lambda tt: mig["intercept"] + mig["speed"] * tt,
                        ex["x_crest"], size[0], exchange, t) if kind == "vortex_dune" else None
    if flow:
        m["reattachment_over_height"] = reattachment_metric(flow, ex["height"], bool(why))
    m["hf_over_dp"] = metric(s["hf"] / dp, (size[1] - estimated_bed_height(c)) / dp, 0.1, "-", report_only=True,
                             reference_source="estimated from the grain count at solid fraction 0.6 (regime map)")
    # the time in the run's own flow units (formation takes ~1000 H/ub): its H and ub, not the paper's
    m["simulated_time"] = metric(float(t[-1]), duration, 0.01, "s", start="seeded" if shape else "formation",
                                 kind=kind, reduced=bool(why), reductions=why, H_over_ub=s["H"] / s["ub"],
                                 in_H_over_ub=float(t[-1]) * s["ub"] / s["H"])
    s.update(exner_ratio=ex["ratio"], growth_rate=m["amplitude_growth_rate"]["value"])
    out_dir.mkdir(parents=True, exist_ok=True)
    with h5py.File(out_dir / "dunes.h5", "w") as f:
        for name in ("x", "time", "h"):
            f[name] = a[name]
        f["qp"] = qp
        f["displacement"], f["h_moving_frame"], f["q_moving_frame"] = mig["displacement"], ex["h_mean"], ex["q_mean"]
        if flow:
            f["u_near_bed_moving_frame"], f["x_fluid"] = flow["u_near_bed"], flow["x"]
        for k, v in s.items():
            f.attrs[k] = v
    (out_dir / "metrics.json").write_text(json.dumps(m, indent=2) + "\n")
    space_time_figure(out_dir / "dunes.h5", out_dir / "fig7_space_time.png")
    growth_record_figure(out_dir / "dunes.h5", out_dir / "growth_record.png")
    xc, h_last = bed_profile(x_last, r, size, dp)
    side_view_figure(x_last, vx_last, r, xc, h_last, dp, size[0], float(t[-1]), out_dir / "fig8_side_view.png",
                     s["wavelength_spectrum"])
    snapshots = sorted((run_dir / "output" / "vtk").glob("fluid_*.vtu"))
    if snapshots and kind == "vortex_dune":          # Fig. 9: shedding behind the vortex dune
        q_criterion_figure(snapshots[-1], out_dir / "fig9_q_criterion.png")
    return m


def refresh_from_profiles(out_dir: Path, kind: str, case: dict) -> dict:
    """Recompute the profile metrics of a dune result folder from its dunes.h5 alone (a
    run whose grain records are gone; case: its resolved catalogue entry). The Exner
    ratio, the suspended share and the flow behind the crest need the run's grains and
    fluid and are left out; the transport rate and the simulated time are kept; entries
    no longer written are dropped."""
    out_dir = Path(out_dir)
    old = json.loads((out_dir / "metrics.json").read_text())
    with h5py.File(out_dir / "dunes.h5") as f:
        x, t, h, attrs = f["x"][:], f["time"][:], f["h"][:], dict(f.attrs)
    a = profile_measures(x, t, h, float(attrs["dp"]), float(attrs["Lx"]), float(attrs["t_start"]))
    s = {**a["scalars"], **scales(a["scalars"]["mean_height"], case["domain"]["size"][1], case["fluid"])}
    m, _ = dune_metrics(a, s, kind, is_reduced(old))
    shape = (case["particles"].get("placement") or {}).get("bed_shape")
    m.update({k: old[k] for k in ("transport_rate_q_star", "simulated_time") if k in old})
    m["simulated_time"].update(start="seeded" if shape else "formation", kind=kind, reduced=is_reduced(old))
    (out_dir / "metrics.json").write_text(json.dumps(m, indent=2) + "\n")
    with h5py.File(out_dir / "dunes.h5", "a") as f:
        if "celerity" in f.attrs:
            del f.attrs["celerity"]
        for k, v in s.items():
            f.attrs[k] = v
    return m
