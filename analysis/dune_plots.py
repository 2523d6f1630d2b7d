"""The dune figures of one run (Sun & Xiao 2016 Fig. 7, 8, 9):
- Fig. 7: space-time plot of h'(x, t)/dp, with the crest track the measured migration
  speed gives (x_crest(t0) + c (t - t0), wrapped into the periodic box) drawn on it;
- Fig. 8: a side view of one wavelength centred on the crest, zoomed to the bed (4 dp
  below the trough to 4 dp above the crest) with the vertical scale exaggerated so the
  form reads; grains drawn at their true size in data units (ellipses under the
  exaggeration), coloured by u_x; the eps_s = 0.1 interface on top;
- Fig. 9: Q-criterion iso-surfaces of a fluid snapshot and the bed surface (eps_s = 0.3),
  rendered off-screen with pyvista;
- the growth record: the bed's amplitude (sqrt2 rms h' and crest to trough), the Fourier
  modes of the box's longest wavelengths (log scale: an instability is a straight line)
  and the flux q*, each against t ub/H from the record's start.
Each `*_plot` returns the matplotlib figure (tests read its axes); `*_figure` saves it.
"""
from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

__all__ = ["crest_track", "growth_record_figure", "growth_record_plot", "q_criterion_figure",
           "side_view_figure", "side_view_plot", "space_time_figure", "space_time_plot"]


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def crest_track(x0: float, c: float, t: np.ndarray, lx: float) -> tuple[np.ndarray, np.ndarray]:
    """(x, t) of a crest moving at c from x0 at t[0], wrapped into [0, lx): NaN between
    the two sides of a wrap so that no line crosses the box."""
    x = np.mod(x0 + c * (t - t[0]), lx)
    jump = np.nonzero(np.abs(np.diff(x)) > lx / 2)[0] + 1
    return np.insert(x, jump, np.nan), np.insert(t.astype(float), jump, np.nan)


def space_time_plot(x, t, h, dp: float, lx: float, t_start: float | None = None, ub: float | None = None):
    """Fig. 7 of one run: h'/dp over (x/dp, t), the measured migration line on it."""
    from sedflow.analysis.dune_metrics import crest_positions, migration
    from sedflow.analysis.dunes import wavelengths
    from sedflow.analysis.windows import steady_mask
    plt = _plt()
    hp = h - h.mean(axis=1, keepdims=True)
    sel = steady_mask(t, t_start)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    lim = max(np.abs(hp).max() / dp, 1e-9)
    im = ax.pcolormesh(x / dp, t, hp / dp, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="nearest")
    fig.colorbar(im, ax=ax, label=r"$h'/d_p$")
    if sel.sum() >= 3:
        mig = migration(hp[sel], t[sel], lx, wavelengths(hp[sel], lx)[0])
        xl, tl = crest_track(crest_positions(x, h[sel][:1], lx)[0], mig["speed"], t[sel], lx)
        speed = f"{mig['speed'] / ub:.2g} $u_b$" if ub else f"{mig['speed'] * 1e3:.3g} mm/s"
        ax.plot(xl / dp, tl, "k--", lw=1.2, label=f"migration {speed}")
        ax.legend(fontsize=7, loc="upper right")
    ax.set(xlabel=r"$x/d_p$", ylabel="t (s)", xlim=(0, lx / dp))
    return fig


def space_time_figure(h5_path: Path, out_png: Path) -> Path:
    """Fig. 7 from a dunes.h5 (its window's start and ub where it has them)."""
    from sedflow.analysis.figures import save
    with h5py.File(h5_path) as f:
        x, t, h, a = f["x"][:], f["time"][:], f["h"][:], dict(f.attrs)
    fig = space_time_plot(x, t, h, float(a["dp"]), float(a["Lx"]), a.get("t_start"), a.get("ub"))
    return save(fig, Path(out_png).parent, Path(out_png).stem)


def growth_record_plot(t, h, qp, dp: float, lx: float, h_over_ub: float, ug: float, modes: int = 4):
    """The bed's growth from the record's start: amplitude, the `modes` longest Fourier
    modes (2 |h_n|, as dune_metrics.mode_rates) and q* = qp / (ug dp), over t ub/H."""
    plt = _plt()
    hp = h - h.mean(axis=1, keepdims=True)
    tau = t / h_over_ub
    coeffs = np.abs(np.fft.rfft(hp, axis=1)) * 2 / hp.shape[1]
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(6, 7), sharex=True)
    a1.plot(tau, np.sqrt(2) * hp.std(axis=1) / dp, label=r"$\sqrt{2}$ rms $h'$")
    a1.plot(tau, (hp.max(axis=1) - hp.min(axis=1)) / dp, label="crest to trough")
    a1.set(ylabel=r"height / $d_p$", ylim=(0, None))
    a1.legend(fontsize=7)
    for n in range(1, min(modes, coeffs.shape[1] - 1) + 1):
        a2.semilogy(tau, np.maximum(coeffs[:, n], 1e-12) / dp, lw=0.9, label=f"{lx / n / dp:.0f} $d_p$")
    a2.set(ylabel=r"mode amplitude $2|\hat h_n|/d_p$")
    a2.legend(fontsize=7, ncol=modes)
    a3.plot(tau, qp / (ug * dp), lw=0.9)
    a3.set(xlabel=r"$t\,u_b/H$", ylabel=r"$q^* = q_p/(u_g d_p)$", ylim=(0, None))
    fig.tight_layout()
    return fig


def growth_record_figure(h5_path: Path, out_png: Path) -> Path:
    """The growth record from a dunes.h5 (its H, ub, ug, dp and Lx)."""
    from sedflow.analysis.figures import save
    with h5py.File(h5_path) as f:
        t, h, qp, a = f["time"][:], f["h"][:], f["qp"][:], dict(f.attrs)
    fig = growth_record_plot(t, h, qp, float(a["dp"]), float(a["Lx"]), float(a["H"]) / float(a["ub"]), float(a["ug"]))
    return save(fig, Path(out_png).parent, Path(out_png).stem)


def side_view_plot(x: np.ndarray, vx: np.ndarray, r: np.ndarray, xc: np.ndarray, h: np.ndarray, dp: float,
                   lx: float, t: float, wavelength: float | None = None, exaggeration: float | None = None):
    """Fig. 8: one wavelength of the bed seen from the side (grains at every z, the
    nearest drawn last), coloured by u_x."""
    from matplotlib.collections import EllipseCollection
    plt = _plt()
    lam = min(wavelength or lx, lx)
    x0 = xc[int(np.argmax(h))] - lam / 2                  # the crest in the middle
    xw, hw = np.mod(x[:, 0] - x0, lx) - lam / 2, np.mod(xc - x0, lx) - lam / 2
    ylo, yhi = h.min() - 4 * dp, h.max() + 4 * dp
    keep = (np.abs(xw) <= lam / 2) & (x[:, 1] + r > ylo) & (x[:, 1] - r < yhi)
    ve = exaggeration or max(1, round(lam / 3.5 / (yhi - ylo)))
    idx = np.nonzero(keep)[0][np.argsort(x[keep, 2])]
    fig, ax = plt.subplots(figsize=(10, 3.6))
    d = 2 * r[idx] / dp
    coll = EllipseCollection(d, d, np.zeros(idx.size), units="xy", offsets=np.column_stack([xw[idx], x[idx, 1]]) / dp,
                             offset_transform=ax.transData, cmap="viridis", linewidths=0)
    coll.set_rasterized(True)                      # tens of thousands of grains: a raster in the SVG
    coll.set_array(vx[idx])
    coll.set_clim(0.0, max(float(np.percentile(vx[idx], 99.5)) if idx.size else 0.0, 1e-6))
    ax.add_collection(coll)
    fig.colorbar(coll, ax=ax, label=r"$u_{p,x}$ (m/s)", pad=0.01)
    o = np.argsort(hw)
    ax.plot(hw[o] / dp, h[o] / dp, "k-", lw=0.8, label=r"$\varepsilon_s$ = 0.1 interface")
    ax.set(xlim=(-lam / 2 / dp, lam / 2 / dp), ylim=(ylo / dp, yhi / dp), aspect=ve,
           xlabel=r"$(x - x_{crest})/d_p$", ylabel=r"$y/d_p$",
           title=f"t = {t:.3g} s: one wavelength ({lam / dp:.0f} $d_p$), vertical scale x{ve:g}")
    ax.legend(fontsize=7, loc="upper right")
    return fig


def side_view_figure(x, vx, r, xc, h, dp, lx, t, out_png: Path, wavelength=None) -> Path:
    from sedflow.analysis.figures import save
    return save(side_view_plot(x, vx, r, xc, h, dp, lx, t, wavelength), Path(out_png).parent, Path(out_png).stem)


def q_criterion_figure(vtu: Path, out_png: Path, level: float = 0.2, box=None,
                       view=(1.0, 0.8, 1.5), title: str = "") -> Path | None:
    """Fig. 9: iso-surface of the Q-criterion Q = (|Omega|^2 - |S|^2)/2 of a fluid VTK
    snapshot at `level` times its 99th percentile, and the bed (eps_s = 0.3), rendered
    off-screen with pyvista; box (x0, x1, y0, y1), m: only that part of the box (e.g.
    behind a crest), the view zoomed to it; view: the direction the camera looks from;
    title: a line written above the figure.
    In a process of its own: Debian's libliggghts links Debian's VTK, and pip's VTK
    loaded next to it (a process that ran LIGGGHTS in-process) crashes. None if it could
    not draw."""
    import subprocess
    import sys
    args = ["" if box is None else ",".join(repr(float(b)) for b in box), ",".join(repr(float(v)) for v in view)]
    res = subprocess.run([sys.executable, "-c", "import sys; from sedflow.analysis.dune_plots import _render_q; "
                          "num = lambda a: tuple(map(float, a.split(','))) if a else None; "
                          "_render_q(sys.argv[1], sys.argv[2], float(sys.argv[3]), num(sys.argv[4]), num(sys.argv[5]), "
                          "sys.argv[6])", str(vtu), str(out_png), str(level), *args, title],
                         capture_output=True, text=True)
    if res.returncode != 0 or not Path(out_png).exists():
        print(f"Fig. 9 not drawn: {res.stderr.strip().splitlines()[-1:] or res.returncode}")
        return None
    return Path(out_png)


def _render_q(vtu: str, out_png: str, level: float, box=None, view=(1.0, 0.8, 1.5), title: str = "") -> None:
    import pyvista as pv
    mesh = pv.read(vtu)
    if box is not None:
        b = mesh.bounds
        mesh = mesh.clip_box((box[0], box[1], box[2], box[3], b[4], b[5]), invert=False, crinkle=True)
    mesh = mesh.cell_data_to_point_data()
    q = mesh.compute_derivative(scalars="U", qcriterion=True, preference="point")
    qv = np.asarray(q["qcriterion"])
    positive = qv[qv > 0]
    if positive.size == 0:
        raise SystemExit("no positive Q anywhere")
    surf = q.contour([level * float(np.percentile(positive, 99))], scalars="qcriterion")
    p = pv.Plotter(off_screen=True, window_size=(1000, 500))
    p.add_mesh(mesh.outline(), color="k")
    if "eps_s" in mesh.array_names and float(np.max(mesh["eps_s"])) > 0.3:
        p.add_mesh(mesh.contour([0.3], scalars="eps_s"), color="tan", opacity=0.7)
    if surf.n_points:
        p.add_mesh(surf, scalars=np.asarray(surf["U"])[:, 0] if "U" in surf.array_names else None,
                   cmap="coolwarm", scalar_bar_args={"title": "Ux (m/s)"})
    p.view_vector(view, viewup=(0, 1, 0))     # y is up
    if box is not None:
        p.camera.zoom(1.4)                    # the part shown fills the frame
    if title:
        p.add_text(title, position="upper_left", font_size=10, color="k")
    Path(out_png).parent.mkdir(parents=True, exist_ok=True)
    p.screenshot(out_png)
    p.close()
