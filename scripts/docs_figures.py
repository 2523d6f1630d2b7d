"""Figures of the docs/validation pages that no analysis makes, from committed files only:
  figures/fig_convergence.png     convergence/convergence.json: Case 1's study, each run's
                                  flux and hm over its 10-step explicit run (numerics.md)
  figures/fig_bench_parallel.png  bench_parallel/table.md: loop wall per arrangement (performance.md)
  figures/fig_bench_scaling.png   bench_scaling/table.md: cost per grain-step (performance.md)
Usage: python scripts/docs_figures.py [docs/validation]   (also run by publish_validation.py)"""
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def md_rows(path: Path) -> list[dict]:
    """The rows of the first Markdown table in path, by header."""
    lines = [ln for ln in path.read_text().splitlines() if ln.startswith("|")]
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    return [dict(zip(head, (c.strip() for c in ln.strip("|").split("|")))) for ln in lines[2:]]


def _save(fig, out: Path, name: str) -> Path:
    """out/name.png at 120 dpi, the figure closed."""
    fig.tight_layout()
    png = out / f"{name}.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png


def _label(r: dict) -> str:
    parts = [r["drag"], f"{r['dem_steps']} DEM steps"]
    if r["cfd_steps"] > 1:
        parts.append(f"{r['cfd_steps']} CFD steps")
    if r["ny"] != 100:
        parts.append(f"Ny {r['ny']}")
    if r.get("variant"):
        parts.append(r["variant"])
    return ", ".join(parts)


def convergence(folder: Path, out: Path) -> Path:
    runs = [r for r in json.loads((folder / "convergence" / "convergence.json").read_text())
            if r["status"] == "run" and r.get("vs_reference")]
    flows = sorted({r["flow"] for r in runs})
    fig, axes = plt.subplots(1, len(flows), figsize=(5.8 * len(flows), 3.8), squeeze=False)
    for ax, flow in zip(axes[0], flows):
        mine = [r for r in runs if r["flow"] == flow]
        y = range(len(mine))
        ax.axvspan(0.95, 1.05, color="0.9", label="±5 %")
        ax.axvline(1.0, color="0.5", lw=0.8)
        ax.scatter([r["vs_reference"]["qp_over_qviscD"] for r in mine], y, marker="o", label="flux qp/qvisc,D")
        ax.scatter([r["vs_reference"]["hm_over_dp"] for r in mine], y, marker="s", label="mobile layer hm/dp")
        ax.set_yticks(list(y), [_label(r) for r in mine], fontsize=8)
        ax.set_xlabel("over the explicit run at 10 DEM steps per exchange", fontsize=9)
        ax.set_title(f"Case {flow}, 1 s (reduced), statistics 0.5–1 s", fontsize=10)
        ax.invert_yaxis()
    axes[0][-1].legend(fontsize=7, loc="upper right")
    return _save(fig, out, "fig_convergence")


def bench_parallel(folder: Path, out: Path) -> Path:
    rows = md_rows(folder / "bench_parallel" / "table.md")
    names = [r["arrangement"] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 3.6))
    y = range(len(rows))
    ax.barh(y, [float(r["loop wall s"]) for r in rows], color="#7a9cc6", label="coupled loop wall")
    ax.scatter([float(r["LIGGGHTS alone s"]) for r in rows], y, color="k", marker="|", s=200,
               label="LIGGGHTS alone, same ranks")
    ax.set_yticks(list(y), names, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("wall time for 698 exchanges of Case 1a's bed (s)")
    ax.set_title("DEM + fluid ranks, transport (bench_parallel)", fontsize=10)
    ax.legend(fontsize=7, loc="lower right")
    return _save(fig, out, "fig_bench_parallel")


def bench_scaling(folder: Path, out: Path) -> Path:
    rows = md_rows(folder / "bench_scaling" / "table.md")
    grains = [float(r["grains"].replace(",", "")) for r in rows]
    cost = [float(r["us/grain-step"]) for r in rows]
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    ax.plot(grains, cost, "o-", label="measured")
    ax.axhspan(cost[0], cost[0] * 1.2, color="0.9", label="target: within 20 % of the smallest")
    ax.set_xscale("log")
    ax.set_xlabel("grains")
    ax.set_ylabel("µs per grain-step")
    ax.set_title("Cost per grain-step (bench_scaling)", fontsize=10)
    ax.legend(fontsize=7)
    return _save(fig, out, "fig_bench_scaling")


def main(folder="docs/validation") -> list[Path]:
    folder = Path(folder)
    out = folder / "figures"
    out.mkdir(parents=True, exist_ok=True)
    made = [convergence(folder, out), bench_parallel(folder, out), bench_scaling(folder, out)]
    for png in made:
        print(f"wrote {png}")
    return made


if __name__ == "__main__":
    main(*sys.argv[1:])
