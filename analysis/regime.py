"""The regime map (Sun & Xiao 2016, Fig. 2): every case of the catalogue in the (Re, Ga)
plane of Ouriemi et al. (2009), with the threshold of motion from Eq. 7, and each
simulated case marked with the regime its own results show.

Where a case sits:
- Ga = ug dp / nu, ug = sqrt((rho_p/rho_f - 1) |g| dp), from the case's settings;
- Re_bulk = 2 H ub / nu with H = hf/2 in a closed channel (top wall: Case 1, 2a) and
  H = hf in an open one (free-slip top: 2b, 3) (REFERENCE §4); ub hf = Ubar Ly (the
  catalogue's mean_velocity is the domain average meanVelocityForce holds), or the run's
  measured `re_bulk` (qf / nu) where it has one. hf = Ly - hb:
  measured (the case's `hf_over_dp` metric) where the case ran, else estimated from the
  settings with the bed's solid fraction 0.6 (hb = N Vp / (Lx Lz 0.6));
- Phi_Pois = 6 Re_bulk / Ga^2 (dp / hf)^2 (Eq. 7); the threshold of motion is
  Phi_Pois = 0.12 +- 0.03 (Aussillous et al. 2013), i.e. Re = Phi Ga^2 (hf/dp)^2 / 6, drawn
  for the hf/dp of each plotted family of cases.

The regime a run shows, by these rules in this order (REGIME_RULES, from the case's own
metrics.json):
1. suspended: the suspended share of the grain flux (`suspended_fraction`) >= 0.1;
2. vortex dune: the dune height sqrt(2) rms(h') (`dune_height_over_dp`) >= 4 dp;
3. small dune: the dune height >= 1 dp;
4. flat bed in motion: a grain flux qp/qvisc,D >= 1e-4 (the Case 1 regression at the
   experimental threshold Phi 0.12 gives 2.5e-3: this is 25 times below it);
5. no motion otherwise.
No experimental regime boundaries are drawn: only Eq. 7's threshold band, whose numbers
the paper states; Ouriemi et al.'s measured points are not in the sources at hand.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

from sedflow.config import REGIMES

PHI_CRITICAL = (0.12, 0.03)
BED_SOLID_FRACTION = 0.6
REGIME_RULES = [
    ("suspended", "suspended_fraction", 0.1),
    ("vortex dune", "dune_height_over_dp", 4.0),
    ("small dune", "dune_height_over_dp", 1.0),
    ("flat bed in motion", "qp_over_qviscD", 1e-4),
]


def observed_regime(metrics: dict) -> str | None:
    """The regime a run's metrics show (REGIME_RULES), or None if they show none of the
    quantities the rules read."""
    values = {k: v["value"] for k, v in metrics.items() if isinstance(v, dict) and "value" in v}
    if not any(key in values for _, key, _ in REGIME_RULES):
        return None
    for regime, key, threshold in REGIME_RULES:
        if values.get(key, -math.inf) >= threshold:
            return regime
    return "no motion"


def galileo(cfg: dict) -> float:
    p, f = cfg["particles"], cfg["fluid"]
    g = math.hypot(*cfg.get("gravity", (0.0, -9.81, 0.0)))
    ug = math.sqrt((p["density"] / f["rho"] - 1) * g * p["diameter"])
    return ug * p["diameter"] / f["nu"]


def estimated_bed_height(cfg: dict) -> float:
    p, (lx, _, lz) = cfg["particles"], cfg["domain"]["size"]
    return p["count"] * math.pi / 6 * p["diameter"] ** 3 / (lx * lz * BED_SOLID_FRACTION)


def place(cfg: dict, metrics: dict | None = None) -> dict:
    """The case's point on the map: Re_bulk, Ga, Phi_Pois, hf/dp (and where hf came from),
    the regime the paper states (`regime` in the catalogue) and the one the run shows."""
    dp, ly = cfg["particles"]["diameter"], cfg["domain"]["size"][1]
    nu, ubar = cfg["fluid"]["nu"], cfg["fluid"].get("mean_velocity")
    measured = (metrics or {}).get("hf_over_dp")
    hf = measured["value"] * dp if measured else ly - estimated_bed_height(cfg)
    if ubar is None or hf <= 0:
        return {}
    ub = ubar * ly / hf
    open_channel = cfg["fluid"].get("top", "wall") == "slip"
    re = 2 * (hf if open_channel else hf / 2) * ub / nu
    if "re_bulk" in (metrics or {}):    # the run's own flux where it measured it
        re = metrics["re_bulk"]["value"]
    ga = galileo(cfg)
    return {"Re": re, "Ga": ga, "phi_pois": 6 * re / ga ** 2 * (dp / hf) ** 2, "hf_over_dp": hf / dp,
            "hf_source": "measured" if measured else "estimated", "open_channel": open_channel,
            "paper_regime": cfg.get("regime"), "regime": observed_regime(metrics) if metrics else None}


def threshold_re(ga: float, hf_over_dp: float, phi: float = PHI_CRITICAL[0]) -> float:
    """Re_bulk at the threshold Phi_Pois = phi (Eq. 7 solved for Re)."""
    return phi * ga ** 2 * hf_over_dp ** 2 / 6


def regime_map(catalogue: dict[str, dict], results: Path) -> dict[str, dict]:
    """Every bed case of the resolved catalogue placed; `results/<case>/metrics.json` where
    the case ran."""
    out = {}
    for name, cfg in catalogue.items():
        if name.startswith("_") or cfg.get("particles", {}).get("placement", {}).get("kind") != "bed":
            continue
        mpath = Path(results) / name / "metrics.json"
        metrics = json.loads(mpath.read_text()) if mpath.exists() else None
        point = place(cfg, metrics)
        if point:
            out[name] = point
    return out


MARKERS = {None: "x", "no motion": "o", "flat bed in motion": "s", "small dune": "^",
           "vortex dune": "D", "suspended": "*"}


def regime_figure(points: dict[str, dict], out_png: Path) -> Path:
    """Fig. 2: (Re, Ga) with the threshold band; marker = regime shown (x: not run),
    colour = regime the paper states."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    colours = dict(zip(REGIMES, plt.cm.viridis(np.linspace(0, 0.9, len(REGIMES)))))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ga = np.logspace(-0.5, 2, 100)
    # the threshold depends on hf/dp: one band per family of depths (to the nearest 10 dp)
    for hf in sorted({max(10, 10 * round(p["hf_over_dp"] / 10)) for p in points.values()}):
        lo, hi = (threshold_re(ga, hf, PHI_CRITICAL[0] + s * PHI_CRITICAL[1]) for s in (-1, 1))
        ax.fill_betweenx(ga, lo, hi, color="0.85", alpha=0.5, lw=0)
        ax.plot(threshold_re(ga, hf), ga, color="0.5", lw=0.8)
        g_label = math.sqrt(6 * 2e4 / PHI_CRITICAL[0]) / hf     # where the line crosses Re 2e4
        if ga[0] < g_label < ga[-1]:
            ax.annotate(f"hf = {hf} dp", (2e4, g_label), fontsize=6, color="0.4", rotation=25)
    for name, p in points.items():
        edge = {} if p["regime"] is None else {"edgecolor": "k", "lw": 0.4}
        ax.scatter(p["Re"], p["Ga"], marker=MARKERS[p["regime"]], s=40,
                   color=colours.get(p["paper_regime"], "k"), zorder=3, **edge)
        if "_" not in name or name.endswith("_laptop"):     # variants sit on their base case
            ax.annotate(name.replace("case", ""), (p["Re"], p["Ga"]), fontsize=6,
                        xytext=(3, 3), textcoords="offset points")
    for r in REGIMES:
        ax.scatter([], [], marker="s", color=colours[r], label=f"paper: {r}")
    for r, m in MARKERS.items():
        ax.scatter([], [], marker=m, color="k" if r is None else "w", label=f"shown: {r or 'not run'}",
                   **({} if r is None else {"edgecolor": "k"}))
    ax.set(xscale="log", yscale="log", xlabel=r"$Re_{bulk}$", ylabel="Ga",
           xlim=(10, 1e5), ylim=(ga[0], ga[-1]))
    ax.legend(fontsize=6, loc="lower right", ncol=2)
    ax.set_title(r"threshold of motion: $\Phi_{Pois}$ = 0.12 $\pm$ 0.03 (grey)", fontsize=8)
    from sedflow.analysis.figures import save
    return save(fig, Path(out_png).parent, Path(out_png).stem)


def write_regime_map(catalogue_path: Path, results: Path, out_dir: Path) -> dict:
    from sedflow.config import load_catalogue
    points = regime_map(load_catalogue(Path(catalogue_path)), Path(results))
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "regime.json").write_text(json.dumps(points, indent=2) + "\n")
    regime_figure(points, out_dir / "fig2_regime_map.png")
    return points


if __name__ == "__main__":      # python -m sedflow.analysis.regime CATALOGUE RESULTS_DIR OUT_DIR
    import sys
    for name, p in write_regime_map(*sys.argv[1:4]).items():
        print(f"{name}: Re {p['Re']:.4g}, Ga {p['Ga']:.3g}, shown {p['regime']}, paper {p['paper_regime']}")
