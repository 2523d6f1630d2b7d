"""Case 2 and regime figures against Sun & Xiao (2016): Fig. 2 (regime map), Fig. 7
(space-time plots of h'), Fig. 10 (transport rate against Phi) and Table 3 side by side,
from results/case2*/{dunes.h5,metrics.json} and results/regime_map/regime.json. Works with
any subset; a reduced run is labelled so on every figure."""
from __future__ import annotations

import shutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from sedflow.analysis.dune_plots import space_time_figure  # noqa: E402
from sedflow.analysis.figures import save, table_figure  # noqa: E402
from sedflow.analysis.table3 import dune_cases, table3_rows  # noqa: E402
from sedflow.analysis.transport import laminar_bedload, meyer_peter_mueller, wong_parker  # noqa: E402

__all__ = ["FIGURES", "fig10", "fig7", "load_dune_results", "make_dune_figures", "panels", "table3_comparison",
           "table3_figure"]

FIGURES = {
    "fig2_regime_map": ("Every bed case of the catalogue in the (Re_bulk, Ga) plane; marker: the "
                        "regime the run's own results show (rules in analysis/regime.py), colour: "
                        "the regime the paper states; grey: threshold of motion.",
                        "Sun & Xiao (2016) Fig. 2 (after Ouriemi et al. 2009); threshold "
                        "Phi_Pois = 0.12 +- 0.03 (Eq. 7, Aussillous et al. 2013)."),
    "fig7_space_time": ("Space-time plot of the interface fluctuation h'(x, t)/dp (span-averaged "
                        "eps_s = 0.1), one panel per dune case; dashed: the crest track of the "
                        "migration speed measured over the analysed window.",
                        "Sun & Xiao (2016) Fig. 7; Kidanemariam & Uhlmann (2014a)."),
    "fig10_transport": ("Transport rate q* = qp/(ug dp) of the dune cases against the bed's Shields "
                        "number Phi = tau_b/(rho ug^2), tau_b from the fluid's momentum loss to the "
                        "grains.",
                        "Sun & Xiao (2016) Fig. 10: Meyer-Peter & Mueller 8 (Phi - 0.047)^1.5, "
                        "Wong & Parker (2006) 3.97 (Phi - 0.0495)^1.5."),
    "fig8_side_view": ("One wavelength of the bed seen from the side at the end of each dune run, "
                       "zoomed to the bed with the vertical scale exaggerated (stated on each panel), "
                       "grains coloured by their streamwise speed, the eps_s = 0.1 interface on top.",
                       "Sun & Xiao (2016) Fig. 8; Ouriemi et al. (2009)."),
    "fig9_q_criterion": ("Iso-surface of the Q-criterion (0.2 of its 99th percentile) of the last "
                         "fluid snapshot, coloured by Ux, and the bed (eps_s = 0.3, tan) (pyvista, "
                         "off-screen).",
                         "Sun & Xiao (2016) Fig. 9: vortex shedding behind the vortex dune."),
    "table3": ("Dune height, wavelength and migration speed of sedflow's seeded runs (a dune carved "
               "into the bed: labelled seeded, and reduced where cut; never a formation run) beside "
               "the paper's CFD-DEM, the interface-resolved DNS and the experiments.",
               "Sun & Xiao (2016) Table 3."),
}

def load_dune_results(results_dir: Path) -> list[dict]:
    """Every dune case with a dunes.h5: table3.dune_cases plus h5 and reduced."""
    return [{**c, "h5": Path(results_dir) / c["name"] / "dunes.h5", "reduced": c["label"].endswith("reduced")}
            for c in dune_cases(results_dir) if (Path(results_dir) / c["name"] / "dunes.h5").exists()]


def _label(c) -> str:
    return f"{c['name']} ({c['label']})"


def panels(cases, pngs, out_dir: Path, name: str, vertical: bool = False) -> Path:
    """One figure of each case's own plot, side by side (or one above the other)."""
    import matplotlib.image as mpimg
    shape = (len(cases), 1) if vertical else (1, len(cases))
    size = (9, 3 * len(cases)) if vertical else (5 * len(cases), 4)
    fig, axes = plt.subplots(*shape, figsize=size, squeeze=False)
    for ax, c, png in zip(axes.ravel(), cases, pngs):
        ax.imshow(mpimg.imread(png))
        ax.set_title(_label(c), fontsize=9)
        ax.axis("off")
    return save(fig, out_dir, name)


def fig7(cases, out_dir: Path) -> Path:
    """One space-time panel per dune case."""
    pngs = [space_time_figure(c["h5"], out_dir / f"fig7_{c['name']}.png") for c in cases]
    return panels(cases, pngs, out_dir, "fig7_space_time")


def fig10(cases, out_dir: Path) -> Path:
    fig, ax = plt.subplots(figsize=(5, 4))
    phi = np.linspace(0.0, 0.6, 200)
    ax.plot(phi, meyer_peter_mueller(phi), "k--", label="Meyer-Peter & Mueller")
    ax.plot(phi, wong_parker(phi), "k:", label="Wong & Parker (2006)")
    # the laminar small dune is held to the laminar bedload law at its Phi_Pois (§4.3),
    # which depends on Ga: one line per Ga among the cases shown
    rates = [c["metrics"].get("transport_rate_q_star") or {} for c in cases]
    for ga in sorted({q["Ga"] for q in rates if q.get("law") == "laminar" and q.get("Ga")}):
        ax.plot(phi, laminar_bedload(phi, ga), "k-", lw=0.8, label=f"laminar bedload at Ga {ga:.2g}")
    for c in cases:
        q = c["metrics"].get("transport_rate_q_star")
        if q:
            x = q["phi_pois"] if q.get("law") == "laminar" and q.get("phi_pois") else q["phi"]
            ax.scatter(x, q["value"], marker="^" if c["kind"] == "small_dune" else "D",
                       facecolor="none" if c["reduced"] else "C0", edgecolor="C0", label=_label(c))
    ax.set(xlabel=r"$\Phi$ ($\Phi_{Pois}$ for the laminar law)", ylabel=r"$q^* = q_p/(u_g d_p)$", yscale="symlog")
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.legend(fontsize=7)
    return save(fig, out_dir, "fig10_transport")


def table3_comparison(results_dir: Path) -> pd.DataFrame:
    return pd.DataFrame(table3_rows(results_dir))


def table3_figure(table: pd.DataFrame, out_dir: Path) -> Path:
    return table_figure(table, out_dir, "table3", width=14)


def make_dune_figures(results_dir: Path, out_dir: Path) -> dict[str, Path]:
    """The figures whose inputs are present in results_dir; name -> PNG."""
    results_dir, out_dir = Path(results_dir), Path(out_dir)
    out = {}
    regime_png = results_dir / "regime_map" / "fig2_regime_map.png"
    if regime_png.exists():
        out_dir.mkdir(parents=True, exist_ok=True)
        out["fig2_regime_map"] = Path(shutil.copy2(regime_png, out_dir / "fig2_regime_map.png"))
    cases = load_dune_results(results_dir)
    if cases:
        out.update(fig7_space_time=fig7(cases, out_dir), fig10_transport=fig10(cases, out_dir))
        if len(table := table3_comparison(results_dir)):
            out["table3"] = table3_figure(table, out_dir)
        # Fig. 8 and 9 are made by the dune analysis from the run (grains, fluid VTK)
        for name in ("fig8_side_view", "fig9_q_criterion"):
            have = [c for c in cases if (c["h5"].parent / f"{name}.png").exists()]
            if have:
                out[name] = panels(have, [c["h5"].parent / f"{name}.png" for c in have], out_dir, name,
                                   vertical=True)
    return out
