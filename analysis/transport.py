"""Transport rates and the bedload/suspended split (Sun & Xiao 2016 §4.4, Figs. 11-16).

Dimensionless rate q* = qp / (ug dp), ug = sqrt((rho_p/rho_f - 1) |g| dp), against the
Shields number Phi, with the empirical formulas the paper compares with; the split of
the grains into bedload and suspended load by the paper's two criteria; the Bagnold
criterion for suspension (u_tau above the fall velocity).
"""
from __future__ import annotations

import math

import numpy as np


def _excess(phi, critical):
    return np.clip(np.asarray(phi, dtype=float) - critical, 0.0, None)


def meyer_peter_mueller(phi):
    """Meyer-Peter & Mueller (1948): q* = 8 (Phi - 0.047)^1.5 (0 below 0.047)."""
    return 8.0 * _excess(phi, 0.047) ** 1.5


def wong_parker(phi):
    """Wong & Parker (2006), the corrected MPM: q* = 3.97 (Phi - 0.0495)^1.5."""
    return 3.97 * _excess(phi, 0.0495) ** 1.5


def nielsen(phi):
    """Nielsen (1992): q* = 12 Phi^0.5 (Phi - 0.05) (0 below 0.05)."""
    phi = np.asarray(phi, dtype=float)
    return 12.0 * np.sqrt(np.clip(phi, 0.0, None)) * _excess(phi, 0.05)


FORMULAS = {"meyer_peter_mueller": meyer_peter_mueller, "wong_parker": wong_parker,
            "nielsen": nielsen}


def dimensionless_rate(qp: float, dp: float, rho_p: float, rho_f: float, g: float = 9.81) -> float:
    """q* = qp / (ug dp) for a volume flux per unit width qp (m^2/s)."""
    return qp / (math.sqrt((rho_p / rho_f - 1.0) * g * dp) * dp)


def shields(u_tau: float, dp: float, rho_p: float, rho_f: float, g: float = 9.81) -> float:
    """Phi = u_tau^2 / ug^2."""
    return u_tau ** 2 / ((rho_p / rho_f - 1.0) * g * dp)


def split_by_velocity(vx: np.ndarray, u_term: float, factor: float = 3.0) -> np.ndarray:
    """True for suspended grains: streamwise velocity above factor x the terminal
    velocity (the paper's first criterion, 3 u_term)."""
    return np.asarray(vx) > factor * u_term


def split_by_solid_fraction(y: np.ndarray, y_profile: np.ndarray, eps_profile: np.ndarray,
                            level: float) -> np.ndarray:
    """True for suspended grains: above the topmost height where the mean solid
    fraction falls through `level` (the paper's second criterion, 0.1 or 0.3)."""
    from sedflow.analysis.case1 import crossing_height
    return np.asarray(y) > crossing_height(y_profile, eps_profile, level)


def bagnold_suspends(u_tau: float, fall_velocity: float) -> bool:
    """Bagnold's criterion: grains go into suspension when u_tau exceeds the fall velocity."""
    return u_tau > fall_velocity
