"""Added mass in a packed bed: explicit, it grows an odd-even oscillation of the fluid with
either fluid drag (Case 1b blew up at step 43 with the explicit drag at 10 DEM steps per
exchange, at step 53 with the implicit at 5), so the input check refuses it for a bed."""
import pytest

from sedflow.config import ConfigError, load_case

FORCES = ["pressure_gradient", "buoyancy", "lift", "added_mass"]


@pytest.mark.parametrize("coupling", [{"forces": FORCES},
                                      {"forces": FORCES, "fluid_drag": "implicit", "dem_steps_per_exchange": 5}])
def test_added_mass_is_refused_in_a_bed(coupling):
    with pytest.raises(ConfigError, match="coupling.forces: added_mass") as err:
        load_case("config/cases.yaml", "case1b", {"coupling": coupling})
    assert "packed bed" in str(err.value)


def test_added_mass_is_accepted_away_from_a_bed():
    cfg = load_case("config/cases.yaml", "cloud", {"coupling": {"forces": FORCES}})
    assert "added_mass" in cfg.coupling.forces
