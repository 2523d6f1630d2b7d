"""Readers for LIGGGHTS 3.8 ``dump custom`` files (binary ``*.bin`` and text).

Binary layout, one snapshot after another (native little-endian; found by
experiment with Debian's LIGGGHTS 3.8.0, it has no column names):

    int64  ntimestep
    int64  natoms
    int32  triclinic
    int32  boundary[3][2]
    double xlo xhi ylo yhi zlo zhi
    double xy xz yz                  (only if triclinic)
    int32  size_one                  (values per atom)
    int32  nchunks                   (one per writing MPI rank)
    nchunks x { int32 n ; double[n] }  n = atoms_in_chunk * size_one
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass
class DumpSnapshot:
    step: int
    natoms: int
    box: np.ndarray  # (3, 2) lo/hi
    data: np.ndarray  # (natoms, size_one) float64, in file order
    columns: list[str] | None = None  # known only for text dumps

    def column(self, name: str, columns: list[str] | None = None) -> np.ndarray:
        cols = columns or self.columns
        return self.data[:, cols.index(name)]


def read_binary_dump(path: Path | str) -> list[DumpSnapshot]:
    buf = Path(path).read_bytes()
    snaps, pos = [], 0
    while pos < len(buf):
        step, natoms = np.frombuffer(buf, "<i8", 2, pos)
        pos += 16
        triclinic = int(np.frombuffer(buf, "<i4", 1, pos)[0])
        pos += 4 + 6 * 4  # triclinic, boundary flags
        box = np.frombuffer(buf, "<f8", 6, pos).reshape(3, 2).copy()
        pos += 6 * 8 + (3 * 8 if triclinic else 0)
        size_one, nchunks = (int(i) for i in np.frombuffer(buf, "<i4", 2, pos))
        pos += 8
        chunks = []
        for _ in range(nchunks):
            n = int(np.frombuffer(buf, "<i4", 1, pos)[0])
            pos += 4
            chunks.append(np.frombuffer(buf, "<f8", n, pos))
            pos += 8 * n
        data = np.concatenate(chunks) if chunks else np.empty(0)
        if data.size != natoms * size_one:
            raise ValueError(f"{path}: {data.size} values for {natoms} atoms x {size_one}")
        snaps.append(DumpSnapshot(int(step), int(natoms), box, data.reshape(natoms, size_one)))
    if pos != len(buf):
        raise ValueError(f"{path}: truncated binary dump")
    return snaps


def read_text_dump(path: Path | str) -> list[DumpSnapshot]:
    lines = Path(path).read_text().splitlines()
    snaps, i = [], 0
    while i < len(lines):
        assert lines[i].startswith("ITEM: TIMESTEP"), lines[i]
        step = int(lines[i + 1])
        natoms = int(lines[i + 3])
        box = np.array([[float(t) for t in lines[i + 5 + k].split()[:2]] for k in range(3)])
        columns = lines[i + 8].split()[2:]
        rows = lines[i + 9 : i + 9 + natoms]
        data = np.array([[float(t) for t in r.split()] for r in rows]).reshape(natoms, len(columns))
        snaps.append(DumpSnapshot(step, natoms, box, data, columns))
        i += 9 + natoms
    return snaps
