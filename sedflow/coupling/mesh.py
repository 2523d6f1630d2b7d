"""The CFD mesh as the coupler sees it: a rectilinear (possibly graded) box.

The solver writes its cell centres and volumes at start-up; from them and the box
bounds we rebuild the grid lines, so a particle's cell is found by three binary
searches, whatever order blockMesh numbered the cells in.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["CouplingFields", "Grid"]


@dataclass
class Grid:
    edges: tuple[np.ndarray, np.ndarray, np.ndarray]   # grid lines per axis
    cell_id: np.ndarray        # (nx, ny, nz) -> OpenFOAM cell index
    volume: np.ndarray         # (ncells,) m^3, OpenFOAM order
    periodic: tuple[bool, bool, bool]

    @property
    def ncells(self) -> int:
        return self.volume.size

    @classmethod
    def from_cells(cls, centres: np.ndarray, volume: np.ndarray, lo, hi, periodic) -> "Grid":
        edges, index = [], []
        for ax in range(3):
            c = np.unique(np.round(centres[:, ax], 12))
            e = np.empty(c.size + 1)
            e[0] = lo[ax]
            for i, ci in enumerate(c):       # centre is midway between its two grid lines
                e[i + 1] = 2 * ci - e[i]
            if abs(e[-1] - hi[ax]) > 1e-6 * (hi[ax] - lo[ax]):
                raise ValueError(f"mesh is not rectilinear along axis {ax}: "
                                 f"rebuilt top edge {e[-1]:g} != {hi[ax]:g}")
            edges.append(e)
            index.append(np.searchsorted(c, np.round(centres[:, ax], 12)))
        shape = tuple(e.size - 1 for e in edges)
        cell_id = np.full(shape, -1, dtype=np.int64)
        cell_id[index[0], index[1], index[2]] = np.arange(centres.shape[0])
        if (cell_id < 0).any() or np.prod(shape) != centres.shape[0]:
            raise ValueError("mesh is not a full rectilinear box")
        return cls(tuple(edges), cell_id, np.asarray(volume, float), tuple(periodic))

    def locate(self, x: np.ndarray) -> np.ndarray:
        """OpenFOAM cell index of each point (points outside are clamped to the box)."""
        from sedflow.coupling.kernels import cells_of
        return cells_of(self.cell_id, *self.edges, *self.spacing, *self.periodic,
                        np.ascontiguousarray(x, dtype=float))

    @cached_property
    def spacing(self) -> tuple[float, float, float]:
        """Each axis's cell width if it is uniform, else 0 (see kernels._below)."""
        from sedflow.coupling.kernels import spacing
        return tuple(spacing(e) for e in self.edges)

    @cached_property
    def axis_centres(self) -> tuple[tuple[np.ndarray, float], ...]:
        """Cell centres per axis and their spacing if uniform, else 0."""
        from sedflow.coupling.kernels import spacing
        return tuple((c, spacing(c)) for c in (0.5 * (e[1:] + e[:-1]) for e in self.edges))


@dataclass
class CouplingFields:
    """One deposit: what the fluid receives each exchange (per cell, OpenFOAM order), and
    what stays with the coupler (not sent): the part of Fexp outside the momentum books
    and the pairing the forces of the next interval are made with."""
    eps_s: np.ndarray    # (n,)
    Us: np.ndarray       # (n, 3) volume-averaged particle velocity (for continuity)
    Ksl: np.ndarray      # (n,) implicit drag coefficient, kg m^-3 s^-1
    Fexp: np.ndarray     # (n, 3) explicit force on the fluid, N m^-3
    external: np.ndarray | float = 0.0     # the part of Fexp from outside the books
    pairing: object = None                 # sedflow.coupling.coupler.Pairing

    # what a checkpoint keeps of a deposit the fluid has not stepped with yet (the pairing
    # has made its forces already)
    SAVED = ("eps_s", "Us", "Ksl", "Fexp", "external")

