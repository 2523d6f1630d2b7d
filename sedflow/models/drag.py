"""Drag laws, chosen by name in the case config (`coupling.drag`).

Convention (one for all laws, so they can be swapped):
    f_drag,i = K_i (U_f(x_i) - u_i),   K_i in kg/s,
the "model A" drag (Gidaspow 1994; Zhou et al. 2010): the force of the fluid on particle
i *excluding* the pressure-gradient force -V_p grad(p), which is applied apart while the
fluid momentum equation carries eps_f grad(p). With an exchange coefficient beta per
unit volume (MFIX's F_gs), K_A = V_p beta / eps_s. The coupler turns it into the model B
drag K_B = K_A / eps_f when `coupling.model: B` (pressure gradient inside the drag). Every law below returns
K per particle from the slip speed |U_f - u|, the particle diameter d, the fluid
fraction eps_f at the particle and the fluid's rho and nu. Re = |U_f - u| d / nu (no
eps_f inside) unless a law says otherwise.

Sources:
- Schiller & Naumann (1933): Cd Re = 24 (1 + 0.15 Re^0.687), Cd = 0.44 for Re > 1000;
  single particle, no eps_f dependence.
- Syamlal & O'Brien (1993), as in the MFIX theory guide (DOE/METC-94/1004) and SediFoam:
  beta = 3/4 Cd eps_s eps_f rho |ur| / (Vr^2 d), Cd = (0.63 + 4.8 sqrt(Vr/Re))^2, so
  K_A = Vp beta / eps_s = Vp * 3/4 Cd eps_f rho |ur| / (Vr^2 d) (eps_s cancels: finite for
  an isolated particle). The paper's Eq. 3, f = Vp/(eps_f eps_s) beta ur, is K_A / eps_f,
  i.e. the model B drag, which goes with its Eq. 2b (-grad p on the fluid); SediFoam
  multiplies Eq. 3 by eps_f again and applies -Vp grad p: model A. Vr -> 1 as
  eps_f -> 1 (Dallavalle's single-particle Cd); as Re -> 0, K -> 3 pi mu d * 0.96.
"""
from __future__ import annotations

import math

import numpy as np

from sedflow.models.forces import volume
from sedflow.models.registry import registrar

DRAG_LAWS: dict[str, type["DragLaw"]] = {}

register = registrar(DRAG_LAWS)


def make(name: str) -> "DragLaw":
    return DRAG_LAWS[name]()


class DragLaw:
    name = "?"

    def coefficient(self, slip: np.ndarray, d: np.ndarray, eps_f: np.ndarray,
                    rho: float, nu: float, vp: np.ndarray | None = None) -> np.ndarray:
        """K (kg/s) for each particle (vp: their volumes, if known)."""
        raise NotImplementedError


def _reynolds(slip, d, nu):
    # A tiny floor keeps Re^-x finite for a particle at rest relative to the fluid.
    return np.maximum(np.asarray(slip, float) * d / nu, 1e-12)


@register("schiller_naumann")
class SchillerNaumann(DragLaw):
    def coefficient(self, slip, d, eps_f, rho, nu, vp=None):
        re = _reynolds(slip, d, nu)
        stokes = 3 * math.pi * rho * nu * d                      # Cd Re / 24 = 1
        cd_re_24 = np.where(re < 1000, 1 + 0.15 * re ** 0.687, 0.44 * re / 24)
        return stokes * cd_re_24


@register("syamlal_obrien")
class SyamlalOBrien(DragLaw):
    def coefficient(self, slip, d, eps_f, rho, nu, vp=None):
        re = _reynolds(slip, d, nu)
        e = np.asarray(eps_f, float)
        a = e ** 4.14
        dense = e <= 0.85          # each power only where it is taken (a bed: nearly all)
        b = np.empty(np.shape(e))
        b[dense] = 0.8 * e[dense] ** 1.28
        b[~dense] = e[~dense] ** 2.65
        vr = 0.5 * (a - 0.06 * re + np.sqrt((0.06 * re) ** 2 + 0.12 * re * (2 * b - a) + a ** 2))
        cd = (0.63 + 4.8 * np.sqrt(vr / re)) ** 2
        vp = volume(d) if vp is None else vp
        # 3/4 Cd rho |ur| / (Vr^2 d) * Vp, written with Re to stay finite at zero slip
        return vp * 0.75 * cd * e * rho * (re * nu / d) / (vr ** 2 * d)


@register("di_felice")
class DiFelice(DragLaw):
    """Di Felice (1994) as in CFDEMcoupling's DiFeliceDrag: Re = d eps_f |ur| / nu,
    Cd = (0.63 + 4.8/sqrt(Re))^2, chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2),
    F = 1/8 Cd rho pi d^2 eps_f^(2 - chi) |ur| ur."""

    def coefficient(self, slip, d, eps_f, rho, nu, vp=None):
        e = np.asarray(eps_f, float)
        re = _reynolds(e * slip, d, nu)
        cd = (0.63 + 4.8 / np.sqrt(re)) ** 2
        chi = 3.7 - 0.65 * np.exp(-0.5 * (1.5 - np.log10(re)) ** 2)
        return 0.125 * cd * rho * math.pi * d ** 2 * e ** (2 - chi) * (re * nu / (e * d))


@register("gidaspow")
class Gidaspow(DragLaw):
    """Gidaspow (1994), MFIX form: Ergun below eps_f = 0.8,
    beta = 150 eps_s^2 mu / (eps_f d^2) + 1.75 eps_s rho |ur| / d; Wen & Yu above,
    beta = 3/4 Cd eps_s eps_f rho |ur| eps_f^-2.65 / d with the Schiller-Naumann Cd at
    Re = eps_f |ur| d / nu. K_A = Vp beta / eps_s."""

    def coefficient(self, slip, d, eps_f, rho, nu, vp=None):
        e = np.asarray(eps_f, float)
        slip = np.asarray(slip, float)
        vp = volume(d) if vp is None else vp
        ergun = vp * (150 * (1 - e) * rho * nu / (e * d ** 2) + 1.75 * rho * slip / d)
        re = _reynolds(e * slip, d, nu)
        cd_re = np.where(re < 1000, 24 * (1 + 0.15 * re ** 0.687), 0.44 * re)
        # 3/4 Cd eps_f^-1.65 rho |ur| / d * Vp, with Cd |ur| = (Cd Re) nu / (eps_f d)
        wen_yu = vp * 0.75 * cd_re * nu / (e * d) * e ** -1.65 * rho / d
        return np.where(e < 0.8, ergun, wen_yu)
