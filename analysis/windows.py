"""The statistics window of a record: every time average is over its steady part,
t_start <= t <= t_end, by default the second half of the record (a run settles into its
steady state in the first half); standard errors from consecutive blocks of the window."""
from __future__ import annotations

import math

import numpy as np

__all__ = ["STEADY_DRIFT", "block_indices", "block_stats", "flux_trend", "steady_mask", "steady_stats"]


def steady_mask(t: np.ndarray, t_start: float | None = None, t_end: float | None = None) -> np.ndarray:
    """Records of the steady part: t_start <= t <= t_end, by default the second half of the
    record (t_end: a window that leaves out what follows, e.g. a burst of a transitional flow)."""
    t = np.asarray(t, dtype=float)
    if t_start is None:
        t_start = t[0] + 0.5 * (t[-1] - t[0])
    mask = (t >= t_start) & (t <= (np.inf if t_end is None else t_end))
    if not mask.any():
        raise ValueError(f"no record in the window {t_start}..{t_end} (record {t[0]}..{t[-1]})")
    return mask


def steady_stats(t: np.ndarray, series: np.ndarray, t_start: float | None = None,
                 t_end: float | None = None) -> tuple[float, float]:
    """(mean, standard deviation) of a time series over its steady part."""
    s = np.asarray(series, dtype=float)[steady_mask(t, t_start, t_end)]
    return float(s.mean()), float(s.std())


def block_stats(t: np.ndarray, series: np.ndarray, t_start: float | None = None,
                n_blocks: int = 5, t_end: float | None = None) -> tuple[float, float, np.ndarray]:
    """(mean, standard error, block means) of a series over its steady part, cut into
    n_blocks consecutive blocks of equal length; the error is std(block means)/sqrt(n - 1),
    which holds while a block is longer than the series' correlation time."""
    s = np.asarray(series, dtype=float)
    idx = block_indices(t, t_start, t_end, n_blocks)
    blocks = np.array([s[i].mean() for i in idx])
    err = float(blocks.std(ddof=0) / math.sqrt(max(blocks.size - 1, 1)))
    return float(s[np.concatenate(idx)].mean()), err, blocks


def block_indices(t: np.ndarray, t_start: float | None = None, t_end: float | None = None,
                  n_blocks: int = 5) -> list[np.ndarray]:
    """The record indices of each of block_stats' blocks (the steady window cut in n)."""
    return [b for b in np.array_split(np.nonzero(steady_mask(t, t_start, t_end))[0], n_blocks) if b.size]


# a window is steady when the line fitted to it moves the series by at most this share
# of its mean from its start to its end (issue 32: a flux still drifting is not compared)
STEADY_DRIFT = 0.2


def flux_trend(t: np.ndarray, series: np.ndarray, t_start: float | None = None,
               t_end: float | None = None) -> dict:
    """The least-squares line through the series over its steady part: `drift` is its
    change across the window over the window's mean, `steady` whether |drift| <=
    STEADY_DRIFT."""
    t = np.asarray(t, dtype=float)
    m = steady_mask(t, t_start, t_end)
    tw, sw = t[m], np.asarray(series, dtype=float)[m]
    mean = float(sw.mean())
    slope = float(np.polyfit(tw, sw, 1)[0]) if tw.size > 1 else 0.0
    drift = slope * float(tw[-1] - tw[0]) / mean if mean else 0.0
    return {"slope": slope, "drift": drift, "steady": bool(abs(drift) <= STEADY_DRIFT)}
