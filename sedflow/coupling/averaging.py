"""Particle <-> mesh transfer as an adjoint pair, so momentum balances exactly.

Deposition (particles -> intensive cell fields) is  P = S Wᵀ / V  and sampling
(cell fields -> particles) is its adjoint  Q = W Sᵀ,  where
- W (n_particles x n_cells) holds each particle's weights on cells: one 1 in its own
  cell (`cell`) or trilinear weights on the 8 surrounding cell centres (`trilinear`;
  weights past a wall fold into the wall cell, so nothing leaves the domain);
- S is the diffusion smoothing of Sun & Xiao (2015): the deposited field is diffused,
  d(phi)/d(tau) = div(D grad phi), to tau = b^2/4 (a Gaussian kernel exp(-r^2/b^2)),
  with bandwidth b per axis, periodic where the mesh is periodic and no flux at walls,
  in `steps` implicit (backward Euler) pseudo-time steps. Each step solves
  (V - dtau L) phi_new = V phi_old with L the symmetric finite-volume Laplacian, whose
  columns sum to zero: total particle volume and momentum are conserved to round-off.
Because the fluid's drag source uses P and the particles' drag uses Q = (V P)ᵀ, the
force the fluid receives is exactly minus the force the particles receive.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from sedflow.coupling.mesh import Grid


def _axis_weights(grid: Grid, x: np.ndarray, ax: int):
    """Lower/upper cell index and upper weight for linear interpolation between cell
    centres; past the outermost centre at a wall all weight goes to the wall cell."""
    e = grid.edges[ax]
    c = 0.5 * (e[1:] + e[:-1])
    n = c.size
    if n == 1:
        z = np.zeros(x.size, dtype=np.int64)
        return z, z, np.zeros(x.size)
    if grid.periodic[ax]:
        length = e[-1] - e[0]
        ce = np.concatenate([[c[-1] - length], c, [c[0] + length]])   # one image each side
        x = e[0] + np.mod(x - e[0], length)
        j = grid.axis_index(x, ax, ce)
        return (j - 1) % n, j % n, (x - ce[j]) / (ce[j + 1] - ce[j])
    j = grid.axis_index(x, ax, c)
    return j, j + 1, np.clip((x - c[j]) / (c[j + 1] - c[j]), 0.0, 1.0)


class Averaging:
    def __init__(self, grid: Grid, kind: str = "cell", bandwidth=None, steps: int = 3):
        self.grid, self.kind = grid, kind
        self._lu = None
        if bandwidth is not None:
            self.steps = int(steps)
            A = sp.diags(grid.volume) - laplacian(grid, [b * b / 4 for b in bandwidth]) / self.steps
            self._lu = splu(A.tocsc())

    # --- particle weights -------------------------------------------------------------
    def weights(self, x: np.ndarray) -> sp.csr_matrix:
        n, g = x.shape[0], self.grid
        if self.kind == "cell":
            cols, vals = g.locate(x)[:, None], np.ones((n, 1))
        else:
            (xl, xh, tx), (yl, yh, ty), (zl, zh, tz) = (
                _axis_weights(g, x[:, a], a) for a in range(3))
            ids = g.cell_id
            cols = np.stack([ids[i, j, k] for k in (zl, zh) for j in (yl, yh) for i in (xl, xh)], axis=1)
            wx, wy, wz = (np.stack([1 - t, t], axis=1) for t in (tx, ty, tz))
            vals = (wz[:, :, None, None] * wy[:, None, :, None] * wx[:, None, None, :]).reshape(n, 8)
        # CSR straight from the (n, m) layout; a repeated column (at a wall) just adds up.
        m = cols.shape[1]
        return sp.csr_matrix((vals.ravel(), cols.ravel(), np.arange(0, n * m + 1, m)),
                             shape=(n, g.ncells))

    # --- the adjoint pair ---------------------------------------------------------------
    def deposit(self, W: sp.csr_matrix, q: np.ndarray) -> np.ndarray:
        """Per-particle extensive quantities q (n, k) -> intensive cell fields (ncells, k)."""
        e = np.asarray(W.T @ q)
        if self._lu is None:
            return e / self.grid.volume[:, None]
        phi = self._lu.solve(e)
        for _ in range(self.steps - 1):
            phi = self._lu.solve(self.grid.volume[:, None] * phi)
        return phi

    def sample(self, W: sp.csr_matrix, field: np.ndarray) -> np.ndarray:
        """Cell fields (ncells, k) -> values at the particles (n, k), adjoint of deposit."""
        f = field
        if self._lu is not None:
            for _ in range(self.steps):
                f = self._lu.solve(self.grid.volume[:, None] * f)
        return np.asarray(W @ f)


def laplacian(grid: Grid, coeff) -> sp.csr_matrix:
    """Finite-volume L with (L phi)_i = sum_j g_ij (phi_j - phi_i), g = coeff_a A_f / h."""
    ids = grid.cell_id
    rows, cols, vals = [], [], []
    for a in range(3):
        e = grid.edges[a]
        c = 0.5 * (e[1:] + e[:-1])
        n = c.size
        if n < 2:
            continue
        lo = np.arange(n - 1)
        hi = lo + 1
        dist = c[1:] - c[:-1]
        if grid.periodic[a]:
            lo, hi = np.append(lo, n - 1), np.append(hi, 0)
            dist = np.append(dist, (e[-1] - c[-1]) + (c[0] - e[0]))
        other = [b for b in range(3) if b != a]
        area = np.multiply.outer(np.diff(grid.edges[other[0]]), np.diff(grid.edges[other[1]]))
        for k in range(lo.size):
            i = np.take(ids, lo[k], axis=a).ravel()
            j = np.take(ids, hi[k], axis=a).ravel()
            g = coeff[a] * area.ravel() / dist[k]
            rows += [i, j, i, j]
            cols += [j, i, i, j]
            vals += [g, g, -g, -g]
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(grid.ncells, grid.ncells))
