"""The weight balance of a box periodic along gravity, against hand values."""
import numpy as np
import pytest

from sedflow.bed import FROZEN, MOBILE
from sedflow.config import load_case
from sedflow.coupling.coupler import Coupler
from sedflow.coupling.mesh import Grid


def coupler(model):
    forces = ["pressure_gradient", "buoyancy"] if model == "A" else ["buoyancy"]
    cfg = load_case("config/cases.yaml", "periodic_suspension",
                    {"coupling": {"model": model, "forces": forces}})
    L = np.array(cfg.domain.size)                      # 8 x 16 x 8 mm: V = 1.024e-6 m^3
    c = (np.stack(np.meshgrid([0.25, 0.75], [0.25, 0.75], [0.25, 0.75], indexing="ij"), -1)
         .reshape(-1, 3) * L)
    return Coupler(cfg, Grid.from_cells(c, np.full(8, L.prod() / 8), (0, 0, 0), L, (True,) * 3))


# one moving grain of 0.5 mm (Vp = pi/6 * 1.25e-10 = 6.5450e-11 m^3) and one frozen one:
# submerged weight W = (2500 - 1000) * 6.5450e-11 * 9.81 = 9.6310e-7 N, along -y
VP = np.full(2, np.pi / 6 * 5e-4 ** 3)
MOVING = np.array([MOBILE, FROZEN]) != FROZEN


def test_model_b_the_fluid_carries_the_weight_uniformly():
    fluid, grains = coupler("B")._weight_balance(MOVING, VP, np.full(8, 0.1))
    np.testing.assert_allclose(fluid, [[0, 9.6310e-7 / 1.024e-6, 0]] * 8, rtol=1e-4)   # 0.94053 N/m^3
    assert not grains.any()


def test_model_a_as_a_pressure_gradient_on_both_phases():
    # eps_f = 0.9: G = W / (0.9 V + Vp) = 9.6310e-7 / (9.216e-7 + 6.545e-11) = 1.04495 N/m^3
    fluid, grains = coupler("A")._weight_balance(MOVING, VP, np.full(8, 0.1))
    G = 9.6310e-7 / (0.9 * 1.024e-6 + 6.5450e-11)
    np.testing.assert_allclose(fluid, [[0, 0.9 * G, 0]] * 8, rtol=1e-4)
    np.testing.assert_allclose(grains, [[0, VP[0] * G, 0], [0, 0, 0]], rtol=1e-4)   # frozen: none
    # together they carry exactly the submerged weight
    assert fluid[:, 1].sum() * 1.024e-6 / 8 + grains[:, 1].sum() == pytest.approx(9.6310e-7, rel=1e-4)
