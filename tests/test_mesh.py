"""Grid reconstruction, particle location and conservative deposition."""
import numpy as np
import pytest

from sedflow.coupling.mesh import Grid, deposit_cell


def graded_grid(periodic=(True, False, True)):
    ex = np.linspace(0, 4.0, 5)
    ey = np.array([0.0, 0.1, 0.3, 0.7, 1.5])
    ez = np.linspace(0, 2.0, 3)
    cx, cy, cz = [(e[1:] + e[:-1]) / 2 for e in (ex, ey, ez)]
    # blockMesh-like numbering: x fastest, then y, then z; shuffle to prove order-independence
    Z, Y, X = np.meshgrid(cz, cy, cx, indexing="ij")
    centres = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    dV = np.einsum("k,j,i->kji", np.diff(ez), np.diff(ey), np.diff(ex)).ravel()
    perm = np.random.default_rng(1).permutation(len(dV))
    return Grid.from_cells(centres[perm], dV[perm], (0, 0, 0), (4.0, 1.5, 2.0), periodic), centres[perm]


def test_grid_edges_and_locate():
    grid, centres = graded_grid()
    np.testing.assert_allclose(grid.edges[1], [0, 0.1, 0.3, 0.7, 1.5], atol=1e-12)
    assert (grid.locate(centres) == np.arange(len(centres))).all()
    # periodic wrap in x, clamp in y
    c = grid.locate(np.array([[4.5, 0.05, 0.5], [-0.5, 0.05, 0.5], [0.5, 9.0, 0.5]]))
    assert c[0] == grid.locate(np.array([[0.5, 0.05, 0.5]]))[0]
    assert c[1] == grid.locate(np.array([[3.5, 0.05, 0.5]]))[0]
    assert c[2] == grid.locate(np.array([[0.5, 1.4, 0.5]]))[0]


def test_deposition_conserves_volume_and_momentum_exchange():
    grid, _ = graded_grid()
    rng = np.random.default_rng(2)
    n = 200
    x = rng.uniform((0, 0, 0), (4.0, 1.5, 2.0), (n, 3))
    vp = rng.uniform(1e-4, 2e-3, n)
    v = rng.normal(size=(n, 3))
    K = rng.uniform(0.1, 1.0, n)
    f = rng.normal(size=(n, 3))
    cells = grid.locate(x)
    fl = deposit_cell(grid, cells, vp, v, K, f)
    V = grid.volume
    assert (fl.eps_s * V).sum() == pytest.approx(vp.sum(), rel=1e-13)
    np.testing.assert_allclose((fl.eps_s[:, None] * fl.Us * V[:, None]).sum(0), (vp[:, None] * v).sum(0),
                               rtol=1e-12)
    U = rng.normal(size=(grid.ncells, 3))       # any new fluid velocity
    to_fluid = ((fl.Ksl[:, None] * (fl.Us - U) + fl.Fexp) * V[:, None]).sum(0)
    on_particles = (K[:, None] * (U[cells] - v) + f).sum(0)
    np.testing.assert_allclose(to_fluid, -on_particles, atol=1e-12 * np.abs(on_particles).max())
