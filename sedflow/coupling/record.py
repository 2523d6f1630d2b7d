"""Records of a coupled run: output/particles.h5 and output/fluid.h5 in HDF5 (their
datasets: layout.py), and VTK snapshots for ParaView."""
from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from sedflow.coupling.layout import BED, FLUID, PAIRS, PARTICLES

__all__ = ["BedRecorder", "FluidRecorder", "Recorder", "VtkWriter"]


class Recorder:
    """particles.h5: the grains every `interval` exchanges, the momentum books every
    exchange. resume_rows: the rows of each dataset at a checkpoint (`rows`); a resumed
    run drops the rows written after it and appends."""

    def __init__(self, path: Path, interval: int, resume_rows: dict | None = None):
        self.path, self.interval = Path(path), interval
        self.resume_rows = resume_rows
        self.h5 = None
        self._static = False  # the datasets written once are there (an h5py `in` costs ~0.1 ms)
        self._buffer = []    # per-exchange rows, buffered: one HDF5 append each would cost ~1 ms

    def __enter__(self):
        if self.resume_rows is None:
            self.h5 = h5py.File(self.path, "w")
        else:   # continue a checkpointed run: drop the rows written after the checkpoint
            self.h5 = h5py.File(self.path, "a")
            for name, n in self.resume_rows.items():
                if name.startswith(self.path.name + ":") and name.split(":", 1)[1] in self.h5:
                    self.h5[name.split(":", 1)[1]].resize(n, axis=0)
        return self

    def rows(self) -> dict:
        """Rows of every growing dataset (after flushing), keyed by file:dataset."""
        self._flush()
        self.h5.flush()
        out = {}
        self.h5.visititems(lambda name, obj: out.__setitem__(f"{self.path.name}:{name}", obj.shape[0])
                           if isinstance(obj, h5py.Dataset) and obj.maxshape[0] is None else None)
        return out

    def __exit__(self, failed, *_):
        try:
            self._flush()      # also on failure: what was computed is kept
        except Exception:      # noqa: BLE001 - failing already (a full disk): its own error is told
            if failed is None:
                raise
        finally:
            try:
                self.h5.close()
            except Exception:  # noqa: BLE001 - as above
                if failed is None:
                    raise

    BUFFERED = (PARTICLES.momentum_fluid, PARTICLES.momentum_particles)

    def _flush(self):
        if self._buffer:
            for name, rows in zip(self.BUFFERED, zip(*self._buffer)):
                self._append(name, rows)
            self._buffer.clear()

    def _append(self, name: str, rows) -> None:
        """Append rows (m, ...) to a growing dataset."""
        rows = np.asarray(rows, dtype=float)
        row = rows.shape[1:]
        if name not in self.h5:
            self.h5.create_dataset(name, shape=(0,) + row, maxshape=(None,) + row, dtype="f8",
                                   chunks=(max(1, 4096 // max(1, int(np.prod(row)))),) + row)
        ds = self.h5[name]
        ds.resize(ds.shape[0] + rows.shape[0], axis=0)
        ds[-rows.shape[0]:] = rows

    def _once(self, marker: str, datasets) -> None:
        """Write `datasets()` ({name: array}, what a run writes once) unless `marker` is in
        the file already (a resumed run); looked up once per run."""
        if not self._static and marker not in self.h5:
            for name, value in datasets().items():
                self.h5[name] = value
        self._static = True

    def write(self, k: int, p, forces, balance) -> None:
        self._once(PARTICLES.ids, lambda: {PARTICLES.ids: p.ids, PARTICLES.type: p.type,
                                           PARTICLES.radius: p.radius})
        self._buffer.append(balance)    # (fluid, grains) coupling force of the interval
        if k % self.interval == 0:
            self._flush()
            self._append(PARTICLES.exchange, [k])
            self._append(PARTICLES.time, [p.time])
            self._append(PARTICLES.x, [p.x])
            self._append(PARTICLES.v, [p.v])
            self._append(PARTICLES.f_drag, [forces.drag])
            self._append(PARTICLES.f_explicit, [forces.explicit])


class FluidRecorder(Recorder):
    """fluid.h5: plane means over x and z of each cell layer in y every `interval`
    exchanges; every exchange the driving pressure gradient of meanVelocityForce (m/s^2;
    the domain's driving force per unit bed area is rho G Ly)."""

    BUFFERED = (FLUID.driving_time, FLUID.driving_gradient)

    def __init__(self, path: Path, interval: int, grid, resume_rows: dict | None = None):
        super().__init__(path, interval, resume_rows)
        self.grid = grid
        # plane average over x and z of each y layer: cells of a layer share one volume
        self.layer = np.zeros(grid.ncells, dtype=np.int64)
        for j in range(grid.cell_id.shape[1]):
            self.layer[grid.cell_id[:, j, :].ravel()] = j
        self.count = np.bincount(self.layer)

    def _avg(self, field):
        return np.bincount(self.layer, weights=field, minlength=self.count.size) / self.count

    def write(self, k: int, t: float, eps_s: np.ndarray, flow, fields=None) -> None:
        # every exchange: the driving pressure gradient (buffered like the momentum books)
        self._buffer.append((t, flow.drive))
        e = self.grid.edges[1]
        self._once(FLUID.y, lambda: {FLUID.y_edges: e, FLUID.y: 0.5 * (e[1:] + e[:-1])})
        if k % self.interval == 0:
            self._append(FLUID.time, [t])
            self._append(FLUID.eps_s, [self._avg(eps_s)])
            self._append(FLUID.Ux, [self._avg(flow.U[:, 0])])
            # plane means of U and of its products, for the Reynolds stresses
            # <u_i' u_j'> = <U_i U_j> - <U_i><U_j> (x and z are homogeneous)
            U = flow.U
            self._append(FLUID.U, [np.column_stack([self._avg(U[:, i]) for i in range(3)])])
            self._append(FLUID.UU, [np.column_stack([self._avg(U[:, i] * U[:, j]) for i, j in PAIRS])])
            if fields is not None:
                # x-momentum the fluid loses to the grains per unit volume (N/m^3): the
                # implicit drag with the new U plus the explicit part
                sink = fields.Ksl * (flow.U[:, 0] - fields.Us[:, 0]) - fields.Fexp[:, 0]
                self._append(FLUID.drag_x, [self._avg(sink)])


class BedRecorder(Recorder):
    """bed.h5: the bed as the dune analysis sees it (analysis/dunes.py `frame_measures`:
    h(x), q(x), the solid fraction, the velocity sums) every `interval` exchanges; nothing
    where interval is 0. A few kB a record where particles.h5 takes 0.7 MB: a long run
    keeps its bed's history at a fine interval and its grains at a coarse one, and a run
    folder copied elsewhere without particles.h5 still carries it (`sedflow keep`)."""

    def __init__(self, path: Path, interval: int, cfg, resume_rows: dict | None = None):
        super().__init__(path, interval, resume_rows)
        p, f = cfg.particles, cfg.fluid
        self.size, self.dp = cfg.domain.size, p.diameter
        from sedflow.analysis.dunes import fast_speed, frame_measures    # the analysis' own definitions
        from sedflow.analysis.numbers import gravity
        self.measure = frame_measures
        self.u_fast = fast_speed(p.diameter, p.density, f.rho, f.nu, gravity(cfg))

    def __enter__(self):
        return super().__enter__() if self.interval else self

    def rows(self) -> dict:
        return super().rows() if self.interval else {}

    def __exit__(self, failed, *exc):
        if self.interval:
            super().__exit__(failed, *exc)

    def write(self, k: int, p) -> None:
        if not self.interval or k % self.interval:
            return
        m = self.measure(p.x, p.radius, self.size, self.dp, p.v[:, 0], self.u_fast)
        if not self._static:
            self.h5.attrs.update(dp=self.dp, Lx=self.size[0], u_fast=self.u_fast)
        self._once(BED.x, lambda: {BED.x: m["xc"]})
        for name, value in ((BED.exchange, k), (BED.time, p.time), (BED.h, m["h"]), (BED.q, m["q"]),
                            (BED.solid, m["solid"]), (BED.sums, m["sums"])):
            self._append(name, [value])


class VtkWriter:
    """VTK snapshots for ParaView every `interval` exchanges (meshio): the grains
    (output/vtk/particles_<k>.vtu: velocity, spin, radius, type, id) and the coupled fluid
    fields on the mesh (fluid_<k>.vtu: U, grad p, eps_s), each with a .pvd collection of
    their times. OpenFOAM's own time folders open as fluid/fluid.foam."""

    def __init__(self, folder: Path, interval: int, grid=None):
        self.folder, self.interval, self.grid = Path(folder), interval, grid
        self.entries: dict[str, list[tuple[float, str]]] = {"particles": [], "fluid": []}
        if interval:
            self.folder.mkdir(parents=True, exist_ok=True)
            if grid is not None:
                self._hexes = _hex_mesh(grid)

    def write(self, k: int, p, flow=None, eps_s=None) -> None:
        if not self.interval or k % self.interval:
            return
        import meshio
        cells = [("vertex", np.arange(p.ids.size).reshape(-1, 1))]
        self._add("particles", k, p.time, meshio.Mesh(
            p.x, cells, point_data={"velocity": p.v, "omega": p.omega, "radius": p.radius,
                                    "type": p.type.astype(np.int32), "id": p.ids.astype(np.int64)}))
        if flow is not None:
            self.write_fluid(k, p.time, flow, eps_s)

    def write_fluid(self, k: int, t: float, flow, eps_s) -> None:
        """The fluid snapshot alone (fluid_<k>.vtu), every `interval` exchanges: the
        spin-up's over the frozen bed, where no grain moves."""
        if not self.interval or k % self.interval or self.grid is None:
            return
        import meshio
        points, hexes, order = self._hexes
        self._add("fluid", k, t, meshio.Mesh(points, [("hexahedron", hexes)], cell_data={
            "U": [flow.U[order]], "gradP": [flow.gradP[order]], "eps_s": [eps_s[order]]}))

    def _add(self, kind: str, k: int, t: float, mesh) -> None:
        import meshio
        name = f"{kind}_{k:07d}.vtu"
        meshio.write(self.folder / name, mesh)
        self.entries[kind].append((t, name))
        rows = "\n".join(f'    <DataSet timestep="{t!r}" file="{f}"/>' for t, f in self.entries[kind])
        (self.folder / f"{kind}.pvd").write_text(
            '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
            f"{rows}\n  </Collection>\n</VTKFile>\n")


def _hex_mesh(grid):
    """Points and hexahedra of the rectilinear mesh, and the OpenFOAM index of each hexahedron."""
    ex, ey, ez = grid.edges
    X, Y, Z = np.meshgrid(ex, ey, ez, indexing="ij")
    points = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    nx, ny, nz = grid.cell_id.shape
    pid = np.arange(points.shape[0]).reshape(nx + 1, ny + 1, nz + 1)
    i, j, k = (a.ravel() for a in np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"))
    corner = lambda di, dj, dk: pid[i + di, j + dj, k + dk]   # noqa: E731
    hexes = np.stack([corner(0, 0, 0), corner(1, 0, 0), corner(1, 1, 0), corner(0, 1, 0),
                      corner(0, 0, 1), corner(1, 0, 1), corner(1, 1, 1), corner(0, 1, 1)], axis=1)
    return points, hexes, grid.cell_id[i, j, k]
