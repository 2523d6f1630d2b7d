"""The mobile layer of Case 1 (Sun & Xiao 2016 §4.2, Fig. 4a), two definitions side by side.

hm_over_dp (held to the regression): `mobile_layer_thickness`, hm = hb - y_m, y_m where,
going down from the bed surface hb, the time-mean solid fraction of the grains with
|up| > 0.005 Um_f falls below 0.01 (our cut-off; the paper prints none).

hm_over_dp_ku2014 (reported only): `mobile_layer_thickness_ku2014`, the reading of
Kidanemariam & Uhlmann (2014b) that the sources we could read support. 2014b is their
"Interface-resolved direct numerical simulation of the erosion of a sediment bed sheared
by laminar channel flow" (Int. J. Multiphase Flow 67, 174-188; arXiv:1409.0339): the
paper's Case 1 is its case BL24, and its abstract has the 24 laminar cases, the flux
cubic in the Shields number and "the thickness of the mobile particle layer (normalized
with the height of the clear fluid region)". Its body text (where hm is defined) was not
to be had; Sun & Xiao say "the averaged height of moving particles hm ... the threshold
value 0.005 Um_f, where Um_f is the maximum flow velocity", "streamwise particle motion
under the particle-fluid interface". A layer thickness below the interface, compared
with the PIV velocity profiles of Aussillous et al. (2013), is read off an averaged
particle velocity profile: y_m is where the phase-averaged streamwise particle velocity
<up,x>(y) (all grains of a slab, weighted by their volume in it, averaged over the steady
records) first falls below 0.005 Um_f going down from hb; hm = hb - y_m. It needs the
grains' records, or the up_x profile of series.h5.
"""
from __future__ import annotations

import math

import numpy as np

from sedflow.analysis.metrics import metric
from sedflow.analysis.profiles import solid_fraction_profile
from sedflow.analysis.references import MOVING_THRESHOLD, REGRESSIONS, hm_regression

__all__ = ["HM_EXPONENT_TOLERANCE", "case1_series_metrics", "fit_exponent", "mobile_layer",
           "mobile_layer_thickness", "mobile_layer_thickness_ku2014", "moving_fraction_profile",
           "particle_velocity_profile", "velocity_decay_length"]

# the fitted exponent of hm against Phi_Pois is held to the regression's 2.03 within 20 %
# (+-0.41): the scaling 2.0 +- 0.4, not the prefactor, is what a flat bed must reproduce
HM_EXPONENT_TOLERANCE = 0.2


def _slab_profile(x: np.ndarray, r: np.ndarray, edges: np.ndarray, lx: float, lz: float,
                  weights: np.ndarray | None = None) -> np.ndarray:
    return solid_fraction_profile(x[:, 1], r, edges, lx, lz, weights=weights)


def moving_fraction_profile(x: np.ndarray, v: np.ndarray, r: np.ndarray, edges: np.ndarray,
                            lx: float, lz: float, u_threshold: float) -> np.ndarray:
    """Time-mean solid fraction of the moving grains (|up| > u_threshold) per slab.
    x, v: (m, n, 3) records of the steady part."""
    rows = [_slab_profile(xk, r, edges, lx, lz, weights=np.linalg.norm(vk, axis=1) > u_threshold)
            for xk, vk in zip(x, v)]
    return np.mean(rows, axis=0)


def particle_velocity_profile(x: np.ndarray, v: np.ndarray, r: np.ndarray, edges: np.ndarray,
                              lx: float, lz: float) -> np.ndarray:
    """<up,x>(y): the phase-averaged streamwise particle velocity per slab over the records,
    sum over records and grains of V_slab,i up,x,i / sum of V_slab,i (V_slab,i: the volume of
    grain i inside the slab), i.e. <eps_s up,x> / <eps_s>; NaN in slabs no grain reached.
    x, v: (m, n, 3) records."""
    flux = np.mean([_slab_profile(xk, r, edges, lx, lz, weights=vk[:, 0]) for xk, vk in zip(x, v)], axis=0)
    eps = np.mean([_slab_profile(xk, r, edges, lx, lz) for xk in x], axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(eps > 0, flux / eps, np.nan)


def _depth_below(y: np.ndarray, profile: np.ndarray, hb: float, level: float) -> float:
    """hb - y_m, y_m where `profile` first falls below `level` going down from hb (linear
    interpolation between samples; NaN samples, where no grain was, left out); 0 when it is
    below level at hb, hb - y[0] when it never falls below it."""
    y, p = np.asarray(y, dtype=float), np.asarray(profile, dtype=float)
    y, p = y[np.isfinite(p)], p[np.isfinite(p)]
    if np.interp(hb, y, p) < level:
        return 0.0
    below = np.nonzero((y < hb) & (p < level))[0]
    if below.size == 0:
        return float(hb - y[0])
    k = below[-1]                       # highest sample under hb below the level
    y_m = y[k] + (level - p[k]) * (y[k + 1] - y[k]) / (p[k + 1] - p[k])
    return float(hb - y_m)


def mobile_layer_thickness(y: np.ndarray, eps_moving: np.ndarray, hb: float,
                           eps_min: float = 0.01) -> float:
    """hm = hb - y_m: the thickness of the layer of moving grains below the bed surface.

    Grains count as moving when |up| > 0.005 Um_f (Sun & Xiao 2016 §4.2, after
    Kidanemariam & Uhlmann 2014b). y_m is where, going down from hb, the time-mean solid
    fraction of moving grains `eps_moving` first falls below eps_min (default 0.01, i.e.
    ~2 % of the grains of a bed at eps_s ~ 0.6 are moving), linearly interpolated. The
    0.01 cut-off is our choice (the paper prints no number); hm = 0 when fewer moving
    grains than that sit at hb."""
    return _depth_below(y, eps_moving, hb, eps_min)


def mobile_layer_thickness_ku2014(y: np.ndarray, up_x: np.ndarray, hb: float, um: float,
                                  threshold: float = MOVING_THRESHOLD) -> float:
    """hm = hb - y_m, y_m where the phase-averaged streamwise particle velocity up_x(y)
    (`particle_velocity_profile`) first falls below threshold * Um_f going down from the
    fluid-bed interface hb (the module's docstring says why this reading); 0 when the
    grains at hb are slower than that on average."""
    return _depth_below(y, up_x, hb, threshold * um)


def velocity_decay_length(y: np.ndarray, up_x: np.ndarray, hb: float, level: float,
                          skip: float = 0.0) -> float:
    """The e-folding depth of <up,x> under the bed surface: -1/slope of the least-squares
    line of ln up_x against depth hb - y, over the samples from `skip` below hb down to
    where up_x first falls below `level` (the KU2014b reading's 0.005 Um_f). If
    up_x = U exp(-(hb - y)/lam) there, hm_ku2014 = lam ln(U / level): how deep the shear
    reaches into the bed (lam) and how fast its top moves (U) are the two factors of hm.
    With skip 0 (the whole layer) lam ln(U / level) gives the Case 1 runs' hm_ku2014 within
    8 %. NaN with fewer than two samples."""
    y, u = np.asarray(y, dtype=float), np.asarray(up_x, dtype=float)
    depth = hb - y
    bottom = _depth_below(y, u, hb, level)      # the KU2014b reading's hm
    ok = np.isfinite(u) & (depth >= skip) & (depth <= bottom) & (u > 0)
    if ok.sum() < 2:
        return float("nan")
    return float(-1.0 / np.polyfit(depth[ok], np.log(u[ok]), 1)[0])


def mobile_layer(x: np.ndarray, v: np.ndarray, r: np.ndarray, mobile: np.ndarray,
                 edges: np.ndarray, lx: float, lz: float, um: float, hb: float,
                 n_blocks: int = 5) -> dict:
    """Both mobile layers of the steady records x, v (m, n, 3), radii r, `mobile` the grains
    that may move (not frozen): profiles eps_s_moving and up_x on the slab centres (up_x over
    all grains: the frozen ones are bed at rest), hm and hm_ku2014 (m), and the standard
    errors of their values over n_blocks consecutive blocks of records."""
    yc = 0.5 * (edges[1:] + edges[:-1])
    thr = MOVING_THRESHOLD * um

    def both(xb, vb):
        eps_moving = moving_fraction_profile(xb[:, mobile], vb[:, mobile], r[mobile], edges, lx, lz, thr)
        up_x = particle_velocity_profile(xb, vb, r, edges, lx, lz)
        return (eps_moving, up_x, mobile_layer_thickness(yc, eps_moving, hb),
                mobile_layer_thickness_ku2014(yc, up_x, hb, um))

    eps_moving, up_x, hm, hm_ku = both(x, v)
    blocks = np.array([both(xb, vb)[2:] for xb, vb in zip(np.array_split(x, n_blocks),
                                                          np.array_split(v, n_blocks)) if len(xb)])
    err = np.std(blocks, axis=0) / math.sqrt(max(len(blocks) - 1, 1))
    return {"eps_s_moving": eps_moving, "up_x": up_x, "hm": hm, "hm_err": float(err[0]),
            "hm_ku2014": hm_ku, "hm_ku2014_err": float(err[1])}


# ---------------------------------------------------------------- the Case 1 series
def fit_exponent(phi, hm_over_dp) -> float:
    """b of the least-squares fit log hm = log a + b log Phi over the points with hm > 0;
    NaN with fewer than two distinct Phi among them."""
    phi, hm = np.asarray(phi, dtype=float), np.asarray(hm_over_dp, dtype=float)
    ok = (hm > 0) & (phi > 0)
    if np.unique(phi[ok]).size < 2:
        return float("nan")
    return float(np.polyfit(np.log(phi[ok]), np.log(hm[ok]), 1)[0])


def case1_series_metrics(cases: list[dict]) -> dict:
    """Metrics of a Case 1 series as a whole, from the `read_series` outputs of its cases:
    hm_over_dp_fit_exponent (the held hm, against the regression's 2.03, +-20 %), and
    hm_over_dp_ku2014_fit_exponent (reported only) where every case has it. Each carries
    the cases it fits, and `regression_beyond_bed`, the cases whose regression value exceeds
    their hm_bound (where every case has it); none with fewer than two distinct Phi_Pois."""
    names = [c["name"] if "name" in c else c["case"] for c in cases]
    phi = [c["scalars"]["phi_pois"] for c in cases]
    out = {}
    # the cases whose regression value lies deeper than any grain can move (hm_bound):
    # no thickness under the interface reaches it there
    beyond = ({"regression_beyond_bed": [n for n, p, c in zip(names, phi, cases)
                                          if hm_regression(p) * c["scalars"]["dp"] > c["scalars"]["hm_bound"]]}
              if cases and all("hm_bound" in c["scalars"] for c in cases) else {})
    for key, name, only in (("hm", "hm_over_dp_fit_exponent", False),
                            ("hm_ku2014", "hm_over_dp_ku2014_fit_exponent", True)):
        if not cases or not all(key in c["scalars"] for c in cases):
            continue
        b = fit_exponent(phi, [c["scalars"][key] / c["scalars"]["dp"] for c in cases])
        if math.isfinite(b):
            out[name] = metric(b, REGRESSIONS["hm_over_dp"]["exponent"], HM_EXPONENT_TOLERANCE, "-",
                               cases=names, report_only=only, **beyond,
                               reference_source="38.01 Phi_Pois^2.03 (K&U 2014b): least squares "
                                                "of log hm/dp on log Phi_Pois")
    return out
