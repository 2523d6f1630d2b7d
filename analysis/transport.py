"""Transport rates and the bedload/suspended split (Sun & Xiao 2016 §4.4, Figs. 11-16).

The paper's law for each bed regime (`transport_metric`); the empirical formulas for the dimensionless rate q* = qp / (ug dp) against the Shields
number Phi that the paper compares with (their constants: references.TRANSPORT_FORMULAS;
q* and Phi themselves: numbers.py); the split of the grains into bedload and suspended
load by the paper's two criteria; the Bagnold criterion for suspension (u_tau above the
fall velocity).
"""
from __future__ import annotations

import math

import numpy as np

from sedflow.analysis.metrics import metric
from sedflow.analysis.numbers import q_star
from sedflow.analysis.profiles import crossing_height
from sedflow.analysis.references import TRANSPORT_FORMULAS, qp_regression

__all__ = ["BED_LAWS", "FORMULAS", "LAW_TOLERANCE", "REGIME_LAW", "bagnold_suspends", "bed_law_q_star",
           "laminar_bedload", "meyer_peter_mueller", "nielsen", "split_by_solid_fraction", "split_by_velocity", "transport_metric", "wong_parker"]


def _excess(phi, critical):
    return np.clip(np.asarray(phi, dtype=float) - critical, 0.0, None)


def _excess_power(name: str, phi):
    f = TRANSPORT_FORMULAS[name]
    return f["coefficient"] * _excess(phi, f["critical"]) ** f["exponent"]


def meyer_peter_mueller(phi):
    """Meyer-Peter & Mueller (1948): q* = 8 (Phi - 0.047)^1.5 (0 below 0.047)."""
    return _excess_power("meyer_peter_mueller", phi)


def wong_parker(phi):
    """Wong & Parker (2006), the corrected MPM: q* = 3.97 (Phi - 0.0495)^1.5."""
    return _excess_power("wong_parker", phi)


def nielsen(phi):
    """Nielsen (1992): q* = 12 Phi^0.5 (Phi - 0.05) (0 below 0.05)."""
    f = TRANSPORT_FORMULAS["nielsen"]
    phi = np.asarray(phi, dtype=float)
    return f["coefficient"] * np.sqrt(np.clip(phi, 0.0, None)) * _excess(phi, f["critical"])


def laminar_bedload(phi_pois, ga):
    """Laminar bedload (Aussillous et al. 2013) in the viscous scaling that Case 1's DNS
    regression follows: qp/qvisc,D = 1.66 Phi_Pois^3.08, and qvisc,D = Ga ug dp, so
    q* = Ga 1.66 Phi_Pois^3.08."""
    return ga * qp_regression(phi_pois)


FORMULAS = {"meyer_peter_mueller": meyer_peter_mueller, "wong_parker": wong_parker,
            "nielsen": nielsen}

# the law the paper holds each bed regime's flux to (§4.3, §4.4, Figs. 10, 11): the
# laminar small dune (2a) to the laminar bedload data, the turbulent vortex dune (2b) to
# Wong-Parker, the suspended case (3) to Nielsen; (source, q*(Phi_Pois, Phi, Ga))
BED_LAWS = {
    "laminar": ("1.66 Phi_Pois^3.08 in qp/qvisc,D (laminar bedload, Aussillous et al. 2013; "
                "Case 1's DNS regression)", lambda phi_pois, phi, ga: laminar_bedload(phi_pois, ga)),
    "wong_parker": ("Wong & Parker (2006) 3.97 (Phi - 0.0495)^1.5", lambda phi_pois, phi, ga: wong_parker(phi)),
    "nielsen": ("Nielsen (1992) 12 Phi^0.5 (Phi - 0.05)", lambda phi_pois, phi, ga: nielsen(phi)),
}
REGIME_LAW = {"small_dune": "laminar", "vortex_dune": "wong_parker", "suspended": "nielsen"}


def bed_law_q_star(law: str, phi_pois: float, phi: float, ga: float) -> float:
    """q* of BED_LAWS[law] at the run's Phi_Pois (Eq. 7), Phi (u_tau^2/ug^2) and Ga."""
    return float(BED_LAWS[law][1](phi_pois, phi, ga))


def split_by_velocity(vx: np.ndarray, u_term: float, factor: float = 3.0) -> np.ndarray:
    """True for suspended grains: streamwise velocity above factor x the terminal
    velocity (the paper's first criterion, 3 u_term)."""
    return np.asarray(vx) > factor * u_term


def split_by_solid_fraction(y: np.ndarray, y_profile: np.ndarray, eps_profile: np.ndarray,
                            level: float) -> np.ndarray:
    """True for suspended grains: above the topmost height where the mean solid
    fraction falls through `level` (the paper's second criterion, 0.1 or 0.3)."""
    return np.asarray(y) > crossing_height(y_profile, eps_profile, level)


def bagnold_suspends(u_tau: float, fall_velocity: float) -> bool:
    """Bagnold's criterion: grains go into suspension when u_tau exceeds the fall velocity."""
    return u_tau > fall_velocity


# the paper's tolerance on each law (issue 32: the laminar 2a within +-30 %, the turbulent
# ones within +-50 %)
LAW_TOLERANCE = {"laminar": 0.3, "wong_parker": 0.5, "nielsen": 0.5}


def transport_metric(s: dict, kind: str, reduced: bool) -> dict:
    """The window's q* against the law the paper holds the regime to (transport.REGIME_LAW)
    at the run's own Phi_Pois / Phi. A window whose flux still drifts (s["flux_steady"]
    false) is reported, not compared."""
    law = REGIME_LAW[kind]
    q_ref = bed_law_q_star(law, s.get("phi_pois", math.nan), s["phi"], s["Ga"])
    steady = bool(s.get("flux_steady", True))
    return metric(q_star(s["qp"], s["ug"], s["dp"]), q_ref, LAW_TOLERANCE[law] if q_ref > 0 else 1e-3, "-",
                  absolute=not q_ref > 0, report_only=reduced or not steady, phi=s["phi"],
                  phi_pois=s.get("phi_pois"), Ga=s["Ga"], law=law, flux_drift=s.get("flux_drift"), steady=steady,
                  **({} if steady else {"comparison": "not compared: the flux drifts "
                                                      f"{s['flux_drift']:+.0%} over the window"}),
                  reference_source=f"{BED_LAWS[law][0]} at the measured "
                                   + ("Phi_Pois" if law == "laminar" else "Phi"))
