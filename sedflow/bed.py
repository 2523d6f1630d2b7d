"""The settled sediment bed: a LIGGGHTS data file the coupled run starts from.

`sedflow settle RUN` lets the grains of a case fall from random positions under gravity
with collisions and no fluid (paper §4.1) until the bed stops changing, marks the
lowest layers as frozen (type 3: the rough fixed bottom) and writes dem/bed.data.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

MOBILE, WALL, FROZEN = 1, 2, 3


def write_data(path: Path, size, x: np.ndarray, diameter: np.ndarray, density: np.ndarray,
               types: np.ndarray) -> None:
    """LIGGGHTS data file, atom_style granular: id type diameter density x y z."""
    n = x.shape[0]
    lines = ["LIGGGHTS data file written by sedflow", "", f"{n} atoms", "3 atom types", ""]
    lines += [f"0 {float(size[a])!r} {lo}lo {lo}hi" for a, lo in enumerate("xyz")]
    lines += ["", "Atoms", ""]
    lines += [f"{i + 1} {int(t)} " + " ".join(repr(float(v)) for v in (d, r, *p))
              for i, (t, d, r, p) in enumerate(zip(types, diameter, density, x))]
    Path(path).write_text("\n".join(lines) + "\n")


def read_data(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(ids, positions (n, 3), diameters) of a data file written by write_data."""
    lines = Path(path).read_text().splitlines()
    rows = np.array([l.split() for l in lines[lines.index("Atoms") + 2:] if l.strip()], dtype=float)
    return rows[:, 0].astype(np.int64), rows[:, 4:7], rows[:, 2]


def frozen_types(y: np.ndarray, d: float, layers: int) -> np.ndarray:
    """Type per grain: the grains whose centre lies below `layers` diameters are frozen."""
    return np.where(y < layers * d, FROZEN, MOBILE)
