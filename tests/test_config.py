"""Bad input is refused before any solver starts, with the key named."""
import copy

import pytest
import yaml

from sedflow.config import ConfigError, load_case, load_catalogue, parse_case

CAT = load_catalogue("config/cases.yaml")


def settling(**changes):
    data = copy.deepcopy(CAT["settling"])
    for key, value in changes.items():
        node = data
        *path, leaf = key.split("__")
        for p in path:
            node = node[p]
        if value is None:
            del node[leaf]
        else:
            node[leaf] = value
    return data


def test_catalogue_cases_parse():
    for name, data in CAT.items():
        parse_case(data, name)


@pytest.mark.parametrize("changes, key", [
    ({"fluid__nu": None}, "fluid.nu"),
    ({"fluid__nu": "water"}, "fluid.nu"),
    ({"coupling__dem_steps_per_exchange": 2.5}, "coupling.dem_steps_per_exchange"),
    ({"coupling__dem_steps_per_exchange": 30}, "coupling.dem_steps_per_exchange"),  # 1.5 CFD steps
    ({"dem__timestep": 5e-5}, "dem.timestep"),   # above tc/10 = 2.15e-5 s
    ({"coupling__drag": "stokes_typo"}, "coupling.drag"),
    ({"domain__cells": [8, 24]}, "domain.cells"),
    ({"particles__colour": "red"}, "particles.colour"),
    ({"coupling__averaging__weights": "spheres"}, "coupling.averaging.weights"),
    ({"coupling__averaging__bandwidth": [4, -1, 4]}, "coupling.averaging.bandwidth"),
])
def test_bad_input_names_the_key(changes, key):
    with pytest.raises(ConfigError) as err:
        parse_case(settling(**changes), "settling")
    msg = str(err.value)
    assert key in msg and "\n" not in msg, msg


def test_timestep_error_says_the_limit():
    with pytest.raises(ConfigError, match=r"at most 2.15e-05"):
        parse_case(settling(dem__timestep=5e-5), "settling")


def test_cli_refuses_bad_case_before_solvers(tmp_path, capsys):
    from sedflow.cli import main
    bad = {"cases": {"x": settling(fluid__nu=None)}}
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(bad))
    rc = main(["prepare", "x", str(tmp_path / "run"), "--catalogue", str(tmp_path / "c.yaml")])
    assert rc == 2
    assert "fluid.nu" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_a_named_scheme_sets_its_keys():
    from sedflow.config import SCHEMES
    data = copy.deepcopy(CAT["case1b"])
    data["coupling"]["scheme"] = "sedifoam"
    c = parse_case(data, "case1b").coupling
    assert (c.model, c.averaging.sample, c.averaging.weights, c.fluid_drag) == ("A", "cell", "trilinear", "explicit")
    assert c.dem_steps_per_exchange == 10 and "lift" in c.forces
    assert c.averaging.bandwidth[1] == pytest.approx(2 ** 0.5)
    assert "pressure_gradient" in c.forces
    for name in SCHEMES:
        data["coupling"]["scheme"] = name
        parse_case(data, "case1b")
    data["coupling"]["scheme"] = "sedifom"
    with pytest.raises(ConfigError, match="coupling.scheme: unknown scheme 'sedifom'"):
        parse_case(data, "case1b")


def test_case1_defaults_are_the_sedifoam_confined_scheme():
    plain = parse_case(copy.deepcopy(CAT["case1b"]), "case1b").coupling
    data = copy.deepcopy(CAT["case1b"])
    data["coupling"]["scheme"] = "sedifoam_confined"
    named = parse_case(data, "case1b").coupling
    assert plain.model_copy(update={"scheme": "sedifoam_confined"}) == named
    # the same as the authors' scheme but for the confinement
    data["coupling"]["scheme"] = "sedifoam"
    sedifoam = parse_case(data, "case1b").coupling
    assert not sedifoam.averaging.confine and plain.averaging.confine
    assert (plain.model_copy(update={"scheme": "sedifoam", "averaging": sedifoam.averaging})
            == sedifoam)


def test_a_sweep_entry_expands_into_one_case_per_value(tmp_path):
    from sedflow.config import sweeps
    cat = tmp_path / "c.yaml"
    cat.write_text(open("config/cases.yaml").read() + """
  my_sweep:
    extends: case1a
    sweep: {coupling.dem_steps_per_exchange: [5, 10, 20]}
    sweep_label: N
""")
    cases = load_catalogue(cat)
    assert "my_sweep" not in cases and sweeps(cat)["my_sweep"] == ["my_sweep_N5", "my_sweep_N10", "my_sweep_N20"]
    assert [cases[f"my_sweep_N{n}"]["coupling"]["dem_steps_per_exchange"] for n in (5, 10, 20)] == [5, 10, 20]
    assert cases["my_sweep_N5"]["fluid"] == cases["case1a"]["fluid"]
    assert load_case(cat, "my_sweep_N20").coupling.dem_steps_per_exchange == 20
    cat.write_text(open("config/cases.yaml").read() + "\n  bad:\n    extends: case1a\n    sweep: {fluid.nu: 1e-6}\n")
    with pytest.raises(ConfigError, match="sweep: fluid.nu needs a list"):
        load_catalogue(cat)
