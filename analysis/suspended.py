"""Turbulent flow over the bed and suspended load (Sun & Xiao 2016 section 4.4, Figs. 11-18),
and the clear-water LES check of the spin-up stage.

From the layer statistics of fluid.h5 (or the spin-up's spinup_fluid.h5: plane means of U
and of U_i U_j per cell layer, see sedflow/coupling/record.py) over the steady window:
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

import math

import numpy as np

KAPPA, B_SMOOTH, B_ROUGH = 0.41, 5.2, 8.5


def reynolds_stresses(U: np.ndarray, UU: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Time means over the records given: <U> (ny, 3) and <u_i' u_j'> (ny, 6: xx yy zz xy
    xz yz) from plane means U (m, ny, 3) and UU (m, ny, 6)."""
    from sedflow.coupling.record import PAIRS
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
