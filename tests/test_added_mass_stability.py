"""The added mass's lagged reaction on the fluid in a packed bed: the growth of the fluid's
odd-even mode (sedflow.config.checks.added_mass_growth) against hand values, and the
input check that refuses what grows (1b with the explicit drag blew up at step 43)."""
import math

import pytest

from sedflow.config import ConfigError, load_case
from sedflow.config.checks import added_mass_growth

FORCES = ["pressure_gradient", "buoyancy", "lift", "added_mass"]


def test_growth_hand_values():
    # no drag, no added mass: BDF2's own roots 1 (the mean, left out) and 1/3
    assert added_mass_growth(0.0, 0.0, implicit=False) == pytest.approx(1 / 3)
    # explicit drag at r = 2: 1.5 l^2 + 0.5 = 0, |l| = sqrt(1/3)
    assert added_mass_growth(2.0, 0.0, implicit=False) == pytest.approx(math.sqrt(1 / 3))
    # implicit drag at r = 1.5: 3 l^2 - 2 l + 0.5 = 0, |l| = sqrt(0.5 / 3)
    assert added_mass_growth(1.5, 0.0, implicit=True) == pytest.approx(math.sqrt(0.5 / 3))
    # 1b's densest cell (eps_s 0.65: g = 0.5 * 0.65 / 0.35, r = 0.746 at 10 steps)
    assert added_mass_growth(0.746, 0.5 * 0.65 / 0.35, implicit=False) > 1.1
    assert added_mass_growth(0.746, 0.5 * 0.65 / 0.35, implicit=True) < 0.85


def test_explicit_drag_with_added_mass_is_refused_in_a_bed():
    with pytest.raises(ConfigError, match="coupling.forces: added_mass") as err:
        load_case("config/cases.yaml", "case1b", {"coupling": {"forces": FORCES}})
    assert "fluid_drag: implicit" in str(err.value)


def test_implicit_drag_with_added_mass_is_accepted():
    cfg = load_case("config/cases.yaml", "conv1b_added_mass")
    assert cfg.coupling.fluid_drag == "implicit" and "added_mass" in cfg.coupling.forces
