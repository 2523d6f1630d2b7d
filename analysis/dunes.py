"""Bed forms (Sun & Xiao 2016 §4.3, Table 3, Fig. 7; Kidanemariam & Uhlmann 2014a, 2017).

From the grains of each record, in one pass (a paper-scale record does not fit in memory
whole):
- the span-averaged solid fraction eps_s(x, y) on an (nx, ny) grid, by the coupler's own
  `sphere` weights (each grain's exact volume per layer in y, linear in x), so the bed the
  analysis sees is the bed the fluid saw;
- the interface h(x, t): per column, the topmost height where eps_s crosses 0.1;
  h'(x, t) = h - its mean over x;
- the bed's solid fraction 1 - n under the interface (`bed_fraction`);
- the grain flux q(x, t) and the streamwise velocity sums: of all grains, of those off the
  bed (centre more than 2 dp above the local interface: a saltating grain hops about
  1 dp, Sun & Xiao 2016 Fig. 6) and of the fast ones (u_x above a given speed).
Over the analysed window: amplitude sqrt(2) rms(h') and crest to trough (window means);
wavelength: the dominant wavelength of the spectrum of h' (the box is periodic, so only
Lx/n can occur), and twice the lag of the first minimum of the two-point correlation of
h'; migration, growth and Exner: analysis/dune_metrics.py; the metrics, the flow behind
the crest (analysis/dune_flow.py) and the figures (analysis/dune_plots.py): write_dunes.
Heights and lengths are reported over dp, the speed over ub.
"""
from __future__ import annotations

import numpy as np

from sedflow.analysis.dune_metrics import column_of, grain_flux, migration
from sedflow.analysis.profiles import crossing_height
from sedflow.analysis.references import INTERFACE_SOLID_FRACTION
from sedflow.analysis.settling import schiller_naumann_terminal_velocity
from sedflow.analysis.windows import steady_mask
from sedflow.coupling.averaging import Averaging
from sedflow.coupling.mesh import Grid

__all__ = ["FAST", "LEVEL", "LIFTED", "amplitude", "analyse_dunes", "bed_fraction", "bed_profile", "bins",
           "column_grid", "fast_speed", "frame_measures", "interface", "lee_slope", "measures_of_frames",
           "profile_measures", "shape_measures", "solid_fraction_field", "solid_fraction_xy", "wavelengths"]

LEVEL = INTERFACE_SOLID_FRACTION   # the interface: where the span-averaged eps_s falls through 0.1
LIFTED = 2.0   # a grain whose centre is this many dp above the local interface is off the bed
FAST = 3.0     # a grain moving faster than this many terminal velocities counts as suspended


def fast_speed(dp: float, rho_p: float, rho_f: float, nu: float, g: float) -> float:
    """The streamwise speed above which a grain counts as suspended (FAST u_term)."""
    return FAST * schiller_naumann_terminal_velocity(dp, rho_p, rho_f, nu, g)


def column_grid(lx: float, ly: float, lz: float, nx: int, ny: int) -> Grid:
    """A (nx, ny, 1) rectilinear grid, periodic in x and z, for span-averaged fields."""
    ex, ey = np.linspace(0, lx, nx + 1), np.linspace(0, ly, ny + 1)
    cx, cy = 0.5 * (ex[1:] + ex[:-1]), 0.5 * (ey[1:] + ey[:-1])
    Y, X = np.meshgrid(cy, cx, indexing="ij")
    centres = np.stack([X.ravel(), Y.ravel(), np.full(X.size, lz / 2)], axis=1)
    volume = np.full(X.size, (lx / nx) * (ly / ny) * lz)
    return Grid.from_cells(centres, volume, (0, 0, 0), (lx, ly, lz), (True, False, True))


def solid_fraction_xy(x: np.ndarray, r: np.ndarray, grid: Grid) -> np.ndarray:
    """eps_s (nx, ny) of spheres at x (n, 3), radii r, span-averaged over z."""
    avg = Averaging(grid, "sphere")
    eps = avg.deposit(avg.weights(x, r), (4 / 3 * np.pi * r ** 3)[:, None])[:, 0]
    return eps[grid.cell_id[:, :, 0]]


def interface(eps_xy: np.ndarray, y: np.ndarray, level: float = LEVEL) -> np.ndarray:
    """h(x): per column, the topmost height where eps_s falls through `level`."""
    return np.array([crossing_height(y, col, level) for col in eps_xy])


def bins(size, dp: float, nx: int | None = None, ny: int | None = None) -> tuple[int, int]:
    """The analysis bins: nx = Lx/dp (the lee of a 2 dp dune at 30 degrees spans ~3.5 of
    them), ny = Ly/(dp/5), unless given."""
    return nx or max(4, int(round(size[0] / dp))), ny or max(10, int(round(size[1] / (dp / 5))))


def solid_fraction_field(x: np.ndarray, r: np.ndarray, size, dp: float, nx: int | None = None,
                         ny: int | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(bin centres in x, in y, eps_s (nx, ny)) of one set of grains, span-averaged."""
    lx, ly, lz = size
    grid = column_grid(lx, ly, lz, *bins(size, dp, nx, ny))
    centre = [0.5 * (e[1:] + e[:-1]) for e in grid.edges[:2]]
    return centre[0], centre[1], solid_fraction_xy(x, r, grid)


def bed_profile(x: np.ndarray, r: np.ndarray, size, dp: float, nx: int | None = None,
                ny: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(bin centres in x, h(x)) of one set of grains: the interface of the span-averaged
    eps_s field (bins: `bins`)."""
    xc, y, eps = solid_fraction_field(x, r, size, dp, nx, ny)
    return xc, interface(eps, y)


def bed_fraction(eps: np.ndarray, y: np.ndarray, h: np.ndarray, dp: float) -> float:
    """The bed's solid fraction 1 - n: the mean eps_s of the bins from 3 dp above the
    bottom (Eq. 8's y1, above the wall's layering) to 2 dp below the local interface
    (below its transition layer); NaN if the bed is too thin anywhere for both."""
    inside = (y[None, :] >= 3 * dp) & (y[None, :] <= h[:, None] - 2 * dp)
    return float(eps[inside].mean()) if inside.any() else float("nan")


def lee_slope(xc: np.ndarray, h: np.ndarray, lx: float) -> float:
    """Lee slope (degrees) of a periodic profile h(xc): from the deepest trough, walking
    upstream (-x) to where h first rises through 20 % and then 80 % of the crest-to-trough
    height (the trough's foot and the crest's rounding left out; crossings interpolated
    between bins), the mean slope between the two. Walking up from the trough finds the
    lee however noisy the flat crest upstream of it is."""
    n, dx = h.size, lx / h.size
    hh = np.roll(h, -(int(np.argmin(h)) + 1))       # the trough last
    drop = float(hh.max() - hh[-1])
    if drop <= 1e-9 * dx:                         # flat to rounding: no lee
        return 0.0

    def crossing(level: float) -> float:
        i = n - 1
        while hh[i] < level:
            i -= 1
        return i + (hh[i] - level) / (hh[i] - hh[i + 1])

    run = (crossing(hh[-1] + 0.2 * drop) - crossing(hh[-1] + 0.8 * drop)) * dx
    return float(np.degrees(np.arctan(0.6 * drop / run)))


def shape_measures(x: np.ndarray, r: np.ndarray, size, dp: float) -> dict:
    """The shape of a bed (a settled, shaped one or a record of a run), in dp and
    degrees, from its eps_s interface on 1 dp bins in x."""
    xc, h = bed_profile(x, r, size, dp)
    hp = h - h.mean()
    rms, c2t = amplitude(hp)
    return {"crest_to_trough_dp": c2t / dp, "amplitude_rms_dp": rms / dp, "mean_height_dp": float(h.mean() / dp),
            "lee_slope_deg": lee_slope(xc, h, size[0]), "x": xc.tolist(), "h": h.tolist()}


def amplitude(hp: np.ndarray) -> tuple[float, float]:
    """(sqrt(2) rms, crest-to-trough) of one profile h'(x)."""
    return float(np.sqrt(2.0) * np.sqrt(np.mean(hp ** 2))), float(hp.max() - hp.min())


def wavelengths(hp: np.ndarray, lx: float) -> tuple[float, float]:
    """(dominant spectral wavelength, twice the first-minimum lag of the two-point
    correlation) of profiles hp (m, nx), averaged over the m records."""
    nx = hp.shape[1]
    power = (np.abs(np.fft.rfft(hp, axis=1)) ** 2).mean(axis=0)
    k = int(np.argmax(power[1:]) + 1)
    corr = np.mean([np.fft.irfft(np.abs(np.fft.rfft(h)) ** 2, n=nx) for h in hp], axis=0)
    half = corr[: nx // 2 + 1]
    dips = np.nonzero((half[1:-1] < half[:-2]) & (half[1:-1] <= half[2:]))[0]
    lag = (dips[0] + 1) if dips.size else nx // 2
    return lx / k, 2 * lag * lx / nx


def profile_measures(xc: np.ndarray, t: np.ndarray, h: np.ndarray, dp: float, lx: float,
                     t_start: float | None = None) -> dict:
    """The window's measures of profiles h (m, nx) at times t: amplitudes, wavelengths,
    migration, lee slopes and the scalars in SI."""
    hp = h - h.mean(axis=1, keepdims=True)
    sel = steady_mask(t, t_start)
    amps = np.array([amplitude(p) for p in hp[sel]])
    lam_spec, lam_corr = wavelengths(hp[sel], lx)
    mig = migration(hp[sel], t[sel], lx, lam_spec)
    return {"x": xc, "time": t, "h": h, "window": sel, "amplitudes": amps, "migration": mig,
            "lee": np.array([lee_slope(xc, hk, lx) for hk in h[sel]]),
            "scalars": {"dp": dp, "Lx": lx, "t_start": float(t[sel][0]), "t_end": float(t[sel][-1]),
                        "amplitude_rms": float(amps[:, 0].mean()),
                        "crest_to_trough": float(amps[:, 1].mean()),
                        "wavelength_spectrum": lam_spec, "wavelength_correlation": lam_corr,
                        "migration_speed": mig["speed"], "migration_uncertainty": mig["uncertainty"],
                        "mean_height": float(h[sel].mean())}}


def frame_measures(x: np.ndarray, r: np.ndarray, size, dp: float, vx: np.ndarray | None = None,
                   u_fast: float | None = None, nx: int | None = None, ny: int | None = None) -> dict:
    """The bed of one record of grains x (n, 3) (and their u_x, vx): bin centres xc,
    interface h(x), the bed's solid fraction; with vx the grain flux q(x) and the sums of
    u_x over all grains, those off the bed and the fast ones (`sums`). The coupled run's
    bed record (output/bed.h5) is these, every output.bed_interval exchanges."""
    lx, _, lz = size
    xc, y, eps = solid_fraction_field(x, r, size, dp, nx, ny)
    h = interface(eps, y)
    out = {"xc": xc, "h": h, "solid": bed_fraction(eps, y, h, dp)}
    if vx is not None:
        lifted = x[:, 1] > h[column_of(x, lx, xc.size)] + LIFTED * dp
        out["q"] = grain_flux(x, vx, r, lx, lz, xc.size)
        out["sums"] = np.array([vx.sum(), vx[lifted].sum(), vx[vx > u_fast].sum() if u_fast else np.nan])
    return out


def measures_of_frames(xc: np.ndarray, t: np.ndarray, h: np.ndarray, solid: np.ndarray, dp: float, lx: float,
                       t_start: float | None = None, q: np.ndarray | None = None,
                       sums: np.ndarray | None = None) -> dict:
    """`profile_measures` of the records' profiles h (m, nx), with the bed's solid fraction
    over the window and, where given, q(x, t) and the velocity sums (m, 3) as vsum,
    vlifted, vfast."""
    out = profile_measures(xc, t, h, dp, lx, t_start)
    out["scalars"]["solid_fraction"] = float(np.nanmean(np.asarray(solid)[out["window"]]))
    if q is not None:
        out.update(q=np.asarray(q), **dict(zip(("vsum", "vlifted", "vfast"), np.asarray(sums).T)))
    return out


def analyse_dunes(x, t: np.ndarray, r: np.ndarray, size, dp: float, nx: int | None = None,
                  ny: int | None = None, t_start: float | None = None, v=None,
                  u_fast: float | None = None) -> dict:
    """Bed-form measures from grain records x (m, n, 3) at times t (m,) (an array or an
    h5py dataset, read a record at a time), and their velocities v where given: the
    profiles, per-record series and scalars in SI (`measures_of_frames`). `u_fast`: the
    speed above which a grain counts as suspended."""
    frames = [frame_measures(np.asarray(x[k]), r, size, dp, None if v is None else np.asarray(v[k])[:, 0],
                             u_fast, nx, ny) for k in range(len(t))]
    column = {key: np.array([f[key] for f in frames]) for key in frames[0]}
    return measures_of_frames(frames[0]["xc"], t, column["h"], column["solid"], dp, size[0], t_start,
                              column.get("q"), column.get("sums"))
