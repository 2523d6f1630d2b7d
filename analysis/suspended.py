"""Turbulent flow over the bed and suspended load (Sun & Xiao 2016 section 4.4, Figs. 11-18),
and the clear-water LES check of the spin-up stage.

From the layer statistics of fluid.h5 (or the spin-up's spinup_fluid.h5: plane means of U
and of U_i U_j per cell layer, see sedflow/coupling/layout.py) over the steady window:
- Reynolds stresses <u_i' u_j'> = <U_i U_j> - <U_i><U_j> (x, z homogeneous; Fig. 13);
- the resolved total shear stress tau/rho = nu dU/dy - <u'v'>, linear in a channel at
  steady state; its straight-line fit over the outer flow, extrapolated to the bed height
  hb, gives u_tau^2 (the bed's shear stress, whatever the bed's roughness);
- the velocity against the law of the wall, u+ = ln(y+)/kappa + B (kappa 0.41, B 5.2
  smooth) or, for a bed of grains, the rough wall u/u_tau = ln((y - hb)/ks)/kappa + 8.5
  with ks = dp (Nikuradse's sand roughness of uniform spheres);
- Cf = u_tau^2 / <u>^2 (Eq. 12, <u> the eps_f-weighted mean), against Nikuradse's
  rough-channel value (kappa / ln(11 h / ks))^2.
From the grains: q* = qp/(ug dp) against Phi = u_tau^2/ug^2 (Fig. 11a, with Nielsen, MPM,
Wong-Parker), and the suspended share of the flux (ux > 3 u_term, or above eps_s = 0.1).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np
import yaml

from sedflow.analysis.metrics import metric
from sedflow.analysis.numbers import galileo, gravity, q_star, shields, ug_of
from sedflow.analysis.profiles import bed_height, crossing_height, sediment_flux
from sedflow.analysis.references import CASE3_DURATION, LOG_LAW
from sedflow.analysis.settling import schiller_naumann_terminal_velocity
from sedflow.analysis.transport import split_by_velocity, transport_metric
from sedflow.analysis.windows import flux_trend, steady_mask
from sedflow.coupling.layout import FLUID, PAIRS, PARTICLES, SPINUP_FLUID

__all__ = ["flow_over_bed", "friction_coefficient", "les_check_metrics", "log_law", "log_law_deviation",
           "nikuradse_cf", "reynolds_stresses", "suspended_fraction", "suspended_metrics", "total_shear_stress",
           "u_tau_from_stress", "write_flow_metrics"]

KAPPA, B_SMOOTH, B_ROUGH = LOG_LAW["kappa"], LOG_LAW["B_smooth"], LOG_LAW["B_rough"]


def reynolds_stresses(U: np.ndarray, UU: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Time means over the records given: <U> (ny, 3) and <u_i' u_j'> (ny, 6: xx yy zz xy
    xz yz) from plane means U (m, ny, 3) and UU (m, ny, 6)."""
    Um = U.mean(axis=0)
    R = UU.mean(axis=0) - np.column_stack([Um[:, i] * Um[:, j] for i, j in PAIRS])
    return Um, R


def total_shear_stress(y: np.ndarray, ux: np.ndarray, uv: np.ndarray, nu: float) -> np.ndarray:
    """Resolved tau/rho = nu dU/dy - <u'v'> at the layer centres (the SGS part is left out:
    small where the LES resolves the outer flow, which is where the fit below looks)."""
    return nu * np.gradient(ux, y) - uv


def u_tau_from_stress(y: np.ndarray, tau: np.ndarray, hb: float, top: float,
                      fit: tuple[float, float] = (0.2, 0.8)) -> float:
    """u_tau from the straight line through tau/rho over hb + fit * (top - hb), evaluated
    at the bed height hb."""
    h = top - hb
    sel = (y > hb + fit[0] * h) & (y < hb + fit[1] * h)
    slope, intercept = np.polyfit(y[sel], tau[sel], 1)
    return math.sqrt(max(slope * hb + intercept, 0.0))


def log_law(y_above: np.ndarray, u_tau: float, nu: float, ks: float | None = None) -> np.ndarray:
    """The law of the wall at distances y_above from the wall (bed) in m/s: smooth
    (ks None) or fully rough with roughness ks."""
    if ks is None:
        return u_tau * (np.log(y_above * u_tau / nu) / KAPPA + B_SMOOTH)
    return u_tau * (np.log(y_above / ks) / KAPPA + B_ROUGH)


def log_law_deviation(y: np.ndarray, ux: np.ndarray, hb: float, top: float, u_tau: float,
                      nu: float, ks: float | None = None, band: tuple[float, float] = (0.1, 0.3)) -> float:
    """Largest |U - law| / law over the log region hb + band * (top - hb)."""
    h = top - hb
    sel = (y > hb + band[0] * h) & (y < hb + band[1] * h)
    law = log_law(y[sel] - hb, u_tau, nu, ks)
    return float(np.max(np.abs(ux[sel] - law) / law))


def friction_coefficient(u_tau: float, ux: np.ndarray, eps_f: np.ndarray, dy: np.ndarray) -> float:
    """Eq. 12: Cf = u_tau^2 / <u>^2, <u> = int eps_f U dV / int eps_f dV (layers of width dy)."""
    mean = float((eps_f * ux * dy).sum() / (eps_f * dy).sum())
    return u_tau ** 2 / mean ** 2


def nikuradse_cf(depth: float, ks: float) -> float:
    """Rough-channel friction coefficient (kappa / ln(11 h / ks))^2 (Keulegan's form of
    Nikuradse's law), h the flow depth."""
    return (KAPPA / math.log(11 * depth / ks)) ** 2


def suspended_fraction(vx: np.ndarray, suspended: np.ndarray) -> float:
    """The share of the streamwise grain flux carried by the grains marked suspended."""
    total = vx.sum()
    return float(vx[suspended].sum() / total) if total > 0 else 0.0


# ---------------------------------------------------------------- run analyses
def _layers(h5_path, t_start=None) -> dict:
    """Window means of a fluid record (fluid.h5 or spinup_fluid.h5)."""
    with h5py.File(h5_path) as f:
        t = f[FLUID.time][:]
        sel = steady_mask(t, t_start)
        Um, R = reynolds_stresses(f[FLUID.U][sel], f[FLUID.UU][sel])
        out = {"time": t, "window": (float(t[sel][0]), float(t[-1])), "y": f[FLUID.y][:],
               "y_edges": f[FLUID.y_edges][:], "U": Um, "R": R, "eps_s": f[FLUID.eps_s][sel].mean(axis=0)}
        if FLUID.drag_x in f:
            out["drag_x"] = f[FLUID.drag_x][sel].mean(axis=0)
    return out


def flow_over_bed(h5_path, cfg: dict, t_start=None) -> dict:
    """The flow's scalars over the window: bed height hb (eps_s = 0.1), u_tau from the
    extrapolated stress and from the fluid's momentum loss to the grains, the log-law
    deviation (rough, ks = dp), Cf and Nikuradse's Cf, with the profiles."""
    L = _layers(h5_path, t_start)
    dp, nu = cfg["particles"]["diameter"], cfg["fluid"]["nu"]
    top = cfg["domain"]["size"][1]
    hb = bed_height(L["y"], L["eps_s"])
    tau = total_shear_stress(L["y"], L["U"][:, 0], L["R"][:, 3], nu)
    u_tau = u_tau_from_stress(L["y"], tau, hb, top)
    dy = np.diff(L["y_edges"])
    out = {"hb": hb, "u_tau": u_tau, "tau": tau, "layers": L, "re_tau": u_tau * (top - hb) / nu,
           "log_law_deviation": log_law_deviation(L["y"], L["U"][:, 0], hb, top, u_tau, nu, ks=dp),
           "cf": friction_coefficient(u_tau, L["U"][:, 0], 1 - L["eps_s"], dy),
           "cf_nikuradse": nikuradse_cf(top - hb, dp)}
    if "drag_x" in L:
        out["u_tau_drag"] = math.sqrt(max(float((L["drag_x"] * dy).sum()) / cfg["fluid"]["rho"], 0.0))
    return out


def les_check_metrics(run_dir, t_start=None) -> dict:
    """The clear-water LES check: the spin-up's flow over the frozen bed against the rough
    law of the wall (within 10 % over 0.1-0.3 of the depth), and its u_tau from the stress
    against the one the bed's drag gives (10 %): the LES path checked before grains move."""
    run_dir = Path(run_dir)
    cfg = yaml.safe_load((run_dir / "case.yaml").read_text())
    f = flow_over_bed(SPINUP_FLUID.path(run_dir), cfg, t_start)
    m = {"log_law_deviation_abs": metric(f["log_law_deviation"], 0.0, 0.10, "-", absolute=True,
                                         reference_source="u/u_tau = ln((y-hb)/dp)/0.41 + 8.5, 0.1-0.3 h"),
         "u_tau_stress_over_drag": metric(f["u_tau"] / f["u_tau_drag"], 1.0, 0.10, "-",
                                          u_tau=f["u_tau"], u_tau_drag=f["u_tau_drag"], re_tau=f["re_tau"]),
         "cf_over_nikuradse": metric(f["cf"] / f["cf_nikuradse"], 1.0, 0.5, "-", report_only=True)}
    return m


def suspended_metrics(run_dir, t_start=None) -> tuple[dict, dict]:
    """Case 3 metrics (and the profiles) from a coupled run's fluid.h5 and particles.h5:
    eps_s near the bottom (0.6), the law of the wall, Cf against Nikuradse, q* against
    Nielsen at the measured Phi (u_tau from the bed's drag), the suspended share of the
    flux by ux > 3 u_term (u_term from Schiller-Naumann) and by eps_s thresholds 0.1/0.3.
    A run shorter than the paper's is reported, not held against it."""
    run_dir = Path(run_dir)
    cfg = yaml.safe_load((run_dir / "case.yaml").read_text())
    (lx, _, lz), p, fl = cfg["domain"]["size"], cfg["particles"], cfg["fluid"]
    dp = p["diameter"]
    flow = flow_over_bed(FLUID.path(run_dir), cfg, t_start)
    L = flow["layers"]
    with h5py.File(PARTICLES.path(run_dir)) as f:
        t = f[PARTICLES.time][:]
        sel = steady_mask(t, t_start)
        vx_all = f[PARTICLES.v][:, :, 0]
        x, vx = f[PARTICLES.x][sel], vx_all[sel]
    ug = ug_of(cfg)
    qp = sediment_flux(vx_all, dp, lx, lz)                  # qp(t), Eq. 9 (frozen grains add 0)
    trend = flux_trend(t, qp, t_start)
    qp_mean = float(qp[sel].mean())
    rate = q_star(qp_mean, ug, dp)
    phi = shields(flow.get("u_tau_drag", flow["u_tau"]) ** 2, ug)
    u_term = schiller_naumann_terminal_velocity(dp, p["density"], fl["rho"], fl["nu"], gravity(cfg))
    split = {"velocity": suspended_fraction(vx, split_by_velocity(vx, u_term))}
    for level in (0.1, 0.3):
        above = x[:, :, 1] > crossing_height(L["y"], L["eps_s"], level)
        split[f"eps_{level}"] = suspended_fraction(vx, above)
    # streamwise grain flux per unit height, all grains and those with ux > 3 u_term, on the
    # fluid's layers (Fig. 17); the eps_s = 0.1 and 0.3 heights for Fig. 18
    edges = L["y_edges"]
    vol = math.pi / 6 * dp ** 3 / (lx * lz * np.diff(edges))
    fast = split_by_velocity(vx, u_term)
    flux_y = np.stack([np.histogram(x[:, :, 1].ravel(), edges, weights=w.ravel())[0]
                       for w in (vx, np.where(fast, vx, 0.0))]) * vol / x.shape[0]
    levels = [crossing_height(L["y"], L["eps_s"], level) for level in (0.1, 0.3)]
    reduced = float(t[-1]) < 0.99 * CASE3_DURATION
    only = {"report_only": True} if reduced else {}
    bottom = (L["y"] > dp) & (L["y"] < 3 * dp)
    m = {"simulated_time": metric(float(t[-1]), CASE3_DURATION, 0.01, "s"),
         "eps_s_bottom_abs": metric(float(L["eps_s"][bottom].mean()), 0.6, 0.05, "-", absolute=True, **only),
         "log_law_deviation_abs": metric(flow["log_law_deviation"], 0.0, 0.15, "-", absolute=True, **only),
         "cf_over_nikuradse": metric(flow["cf"] / flow["cf_nikuradse"], 1.0, 0.0, "-", at_least=True, **only,
                                     reference_source="Cf above Nikuradse's rough-channel value (ks = dp)"),
         "transport_rate_q_star": transport_metric(
             {"qp": qp_mean, "ug": ug, "dp": dp, "phi": phi, "Ga": galileo(cfg),
              "flux_drift": trend["drift"], "flux_steady": trend["steady"]}, "suspended", reduced),
         "suspended_fraction": metric(split["velocity"], 0.1, 0.0, "-", at_least=True, **only,
                                      reference_source="the suspended regime: >= 10 % of the flux with ux > 3 u_term",
                                      by_eps_0_1=split["eps_0.1"], by_eps_0_3=split["eps_0.3"],
                                      u_term=u_term, u_tau_over_u_term=flow["u_tau"] / u_term)}
    profiles = {"y": L["y"], "U": L["U"], "R": L["R"], "eps_s": L["eps_s"], "tau": flow["tau"], "time": t, "qp": qp,
                "flux_y": flux_y[0], "flux_y_suspended": flux_y[1],
                "scalars": {"hb": flow["hb"], "u_tau": flow["u_tau"], "phi": phi, "q_star": rate,
                            "u_term": u_term, "re_tau": flow["re_tau"], "dp": dp,
                            "y_eps_0_1": levels[0], "y_eps_0_3": levels[1], "flux_drift": trend["drift"]}}
    return m, profiles


def write_flow_metrics(run_dir, out_dir, kind: str, t_start=None) -> dict:
    """`kind` suspended (Case 3: metrics.json + profiles.h5) or les_check (the spin-up)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if kind == "les_check":
        m = les_check_metrics(run_dir, t_start)
    else:
        m, prof = suspended_metrics(run_dir, t_start)
        with h5py.File(out_dir / "profiles.h5", "w") as f:
            for k, v in prof.items():
                if k != "scalars":
                    f[k] = v
            f.attrs.update(prof["scalars"])
    (out_dir / "metrics.json").write_text(json.dumps(m, indent=2) + "\n")
    return m
