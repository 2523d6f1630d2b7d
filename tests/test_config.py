"""Loading cases: the catalogue's layers (defaults, extends, schemes, sweeps, overrides),
what an entry may name, and refusals before anything is written. The tests' own
catalogue is tests/data/catalogue.yaml; malformed entries are in test_input_checks.py."""
import copy
from pathlib import Path

import pytest
import yaml

from sedflow.config import (SCHEMES, ConfigError, check_machine, load_case, load_catalogue, parse_case,
                            read_catalogue, sweeps)

CAT_PATH = Path(__file__).parent / "data" / "catalogue.yaml"
CAT = load_catalogue(CAT_PATH)


def catalogue(tmp_path, cases, defaults=None):
    """A catalogue file of the test catalogue's defaults and entries, plus `cases`."""
    doc = yaml.safe_load(CAT_PATH.read_text())
    doc["cases"].update(cases)
    if defaults is not None:
        doc["defaults"] = defaults
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(doc))
    return tmp_path / "c.yaml"


def test_every_case_loads_the_same_from_its_resolved_settings_and_its_case_yaml():
    for name in CAT:
        cfg = load_case(CAT_PATH, name)
        assert parse_case(copy.deepcopy(CAT[name]), name) == cfg
        # a run folder's case.yaml is the dump; read back it is the same case
        assert parse_case(yaml.safe_load(yaml.safe_dump(cfg.model_dump(mode="json")))) == cfg


@pytest.mark.parametrize("direction", [[1, 1, 0], [0.3, -2.0, 0.7], [1e200, 1e200, 0], [0, 5e-324, 0]])
def test_a_flow_direction_is_the_same_read_back_from_case_yaml(direction):
    data = copy.deepcopy(CAT["settling"])
    data["fluid"]["flow_direction"] = direction
    cfg = parse_case(data, "settling")
    assert sum(c * c for c in cfg.fluid.flow_direction) == pytest.approx(1, abs=1e-15)
    assert parse_case(yaml.safe_load(yaml.safe_dump(cfg.model_dump(mode="json")))) == cfg


def test_the_users_catalogue_loads():
    users = Path(__file__).parent.parent / "config" / "cases.yaml"
    for name in load_catalogue(users):
        load_case(users, name)


def test_timestep_error_says_the_limit():
    data = copy.deepcopy(CAT["settling"])
    data["dem"]["timestep"] = 5e-5
    with pytest.raises(ConfigError, match=r"at most 2.15e-05"):
        parse_case(data, "settling")


def test_a_named_scheme_sets_its_keys():
    data = copy.deepcopy(CAT["settling"])
    for key in ("averaging", "forces"):
        del data["coupling"][key]
    data["coupling"]["scheme"] = "sedifoam"
    c = parse_case(data, "settling").coupling
    assert (c.model, c.averaging.sample, c.averaging.weights, c.fluid_drag) == ("A", "cell", "trilinear", "explicit")
    assert c.forces == ["pressure_gradient", "buoyancy", "lift"]
    assert c.averaging.bandwidth[1] == pytest.approx(2 ** 0.5)
    for name in SCHEMES:
        data["coupling"]["scheme"] = name
        assert parse_case(data, "settling").coupling.scheme == name
    data["coupling"]["scheme"] = "sedifom"
    with pytest.raises(ConfigError, match="coupling.scheme: unknown scheme 'sedifom'"):
        parse_case(data, "settling")


# --- the override rule: a layer's own keys win over everything below it, its scheme included


def test_the_entrys_own_key_wins_over_its_scheme(tmp_path):
    f = catalogue(tmp_path, {
        "own": {"extends": "settling", "coupling": {"scheme": "sedifoam_confined", "fluid_drag": "implicit"}},
        "b": {"extends": "settling", "coupling": {"scheme": "sedifoam", "model": "B", "forces": ["buoyancy"]}},
        "pg": {"extends": "settling", "coupling": {"scheme": "sedifoam", "model": "B"}}})
    own = load_case(f, "own").coupling
    assert own.fluid_drag == "implicit" and own.averaging.confine and own.model == "A"
    b = load_case(f, "b").coupling
    assert (b.model, b.forces, b.fluid_drag) == ("B", ["buoyancy"], "explicit")
    # model B beside the scheme's pressure-gradient force: honoured, then refused by the physics
    with pytest.raises(ConfigError, match="coupling.forces: model B already contains the pressure gradient"):
        load_case(f, "pg")


def test_through_extends_the_nearer_layer_wins(tmp_path):
    f = catalogue(tmp_path, {
        # the base names the scheme, the entry one key of it: that key only changes
        "key_over_scheme": {"extends": "case1a", "coupling": {"averaging": {"confine": False}}},
        # the base sets a key, the entry names a scheme: the scheme's
        "_implicit": {"extends": "settling", "coupling": {"fluid_drag": "implicit"}},
        "scheme_over_key": {"extends": "_implicit", "coupling": {"scheme": "sedifoam"}}})
    base, changed = load_case(f, "case1a").coupling, load_case(f, "key_over_scheme").coupling
    assert not changed.averaging.confine and base.averaging.confine
    assert changed.averaging.model_copy(update={"confine": True}) == base.averaging
    assert changed.model_copy(update={"averaging": base.averaging}) == base
    assert load_case(f, "scheme_over_key").coupling.fluid_drag == "explicit"
    # the test catalogue's own pair: an entry's scheme over its base's
    assert load_case(CAT_PATH, "case1a_sedifoam").coupling.averaging.confine is False


def test_overrides_and_sweeps_are_layers_above_the_entry(tmp_path):
    assert load_case(CAT_PATH, "cloud", {"coupling": {"fluid_drag": "implicit"}}).coupling.fluid_drag == "implicit"
    # (its implicit drag is refused for a bed: the override's own fluid_drag wins over the scheme's)
    named = load_case(CAT_PATH, "case1a", {"coupling": {"scheme": "sun_xiao_2016", "fluid_drag": "explicit"}}).coupling
    assert (named.model, named.averaging.bandwidth, named.averaging.confine) == ("B", (4.0, 2.0, 4.0), False)
    f = catalogue(tmp_path, {"s": {"extends": "case1a", "sweep": {"coupling.scheme": ["sedifoam", "sedifoam_confined"]}}})
    assert [load_case(f, f"s_scheme{n}").coupling.averaging.confine for n in ("sedifoam", "sedifoam_confined")] == [False, True]


def test_defaults_are_below_every_scheme(tmp_path):
    doc = yaml.safe_load(CAT_PATH.read_text())
    entry = copy.deepcopy(doc["cases"]["settling"])
    del entry["coupling"]["averaging"]
    entry["coupling"]["scheme"] = "sedflow"
    defaults = {**doc["defaults"], "coupling": {"dem_steps_per_exchange": 20, "fluid_drag": "explicit",
                                                "forces": ["pressure_gradient", "buoyancy"]}}
    c = load_case(catalogue(tmp_path, {"s": entry}, defaults), "s").coupling
    assert (c.model, c.fluid_drag, c.forces, c.averaging.weights) == ("B", "implicit", ["buoyancy", "lift"], "sphere")


def test_the_users_case1_names_its_scheme():
    doc = yaml.safe_load((Path(__file__).parent.parent / "config" / "cases.yaml").read_text())
    coupling = doc["cases"]["_case1"]["coupling"]
    assert coupling["scheme"] == "sedifoam_confined" and not set(coupling) & set(SCHEMES["sedifoam_confined"])


# --- sweeps, extends, names


def test_a_sweep_entry_expands_into_one_case_per_value(tmp_path):
    assert sweeps(CAT_PATH)["series"] == ["series_N5", "series_N10"] and "series" not in CAT
    assert [CAT[f"series_N{n}"]["coupling"]["dem_steps_per_exchange"] for n in (5, 10)] == [5, 10]
    assert CAT["series_N5"]["fluid"] == CAT["case1a"]["fluid"]
    assert load_case(CAT_PATH, "series_N5").coupling.dem_steps_per_exchange == 5
    with pytest.raises(ConfigError, match="sweep: fluid.nu needs a list"):
        load_catalogue(catalogue(tmp_path, {"bad": {"extends": "case1a", "sweep": {"fluid.nu": 1e-6}}}))


@pytest.mark.parametrize("entry, message", [
    ({"extends": ["case1a"]}, "extends: no case ['case1a']"),
    ({"extends": {"case": "case1a"}}, "extends: no case"),
    ({"extends": "nope"}, "extends: no case 'nope'"),
    ({"extends": "x"}, "extends: a cycle (x -> x)"),
    ({"extends": "case1a", "sweep": {"fluid.viscosity": [1e-6, 2e-6]}}, "sweep: 'fluid.viscosity' is not a key"),
    ({"extends": "case1a", "sweep": {"fluid": [1, 2]}}, "sweep: 'fluid' is not a key"),
    ({"extends": "case1a", "sweep": {"fluid.nu": []}}, "needs a list of distinct values"),
    ({"extends": "case1a", "sweep": {"fluid.nu": [1e-6, 1e-6]}}, "needs a list of distinct values"),
    ({"extends": "case1a", "sweep": {"fluid.nu": [[1e-6]]}}, "is not one finite number"),
    ({"extends": "case1a", "sweep": {"fluid.nu": [1e-6, 2e-6], "fluid.rho": [1000]}}, "must map one setting"),
    ({"extends": "case1a", "sweep": {"fluid.turbulence": ["laminar", "a b"]}}, "is not a folder name"),
    ({"extends": "case1a", "sweep": {"domain.size": [0.004]}, "sweep_label": "../"}, "is not a folder name"),
    ({"extends": "case1a", "name": "other"}, "name: an entry is named by its key"),
])
def test_what_an_entry_may_name_is_checked(tmp_path, entry, message):
    with pytest.raises(ConfigError) as err:
        load_case(catalogue(tmp_path, {"x": entry}), "case1a")
    assert message in str(err.value) and "\n" not in str(err.value), str(err.value)


def test_a_long_extends_chain_resolves_and_a_cycle_is_one_line(tmp_path):
    chain = {f"c{i}": {"extends": f"c{i - 1}" if i else "case1a"} for i in range(1500)}
    chain["c1499"]["fluid"] = {"mean_velocity": 0.1}
    assert load_case(catalogue(tmp_path, chain), "c1499").fluid.mean_velocity == 0.1
    chain["c0"]["extends"] = "c1499"
    with pytest.raises(ConfigError, match=r"extends: a cycle \(c0 -> c1499 -> c1498 .*\); break it"):
        load_catalogue(catalogue(tmp_path, chain))


def test_a_sweep_case_may_not_take_another_cases_name(tmp_path):
    f = catalogue(tmp_path, {"s": {"extends": "case1a", "sweep": {"coupling.end_time": [0.01]}, "sweep_label": "T"},
                             "s_T0.01": {"extends": "case1a"}})
    with pytest.raises(ConfigError, match="case 's_T0.01' of sweep 's' is also another case"):
        read_catalogue(f)


@pytest.mark.parametrize("doc, message", [
    ({"default": {}, "cases": {}}, "unknown top-level key 'default'"),
    ({"defaults": {"extends": "a"}, "cases": {}}, "defaults: extends belongs to an entry"),
    ({"cases": {"a b": {}}}, "case name 'a b'"),
    ({"cases": {"../up": {}}}, "case name '../up'"),
    ({"cases": {3: {}}}, "case name 3"),
])
def test_the_catalogues_structure_is_checked(tmp_path, doc, message):
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(doc))
    with pytest.raises(ConfigError, match=message):
        read_catalogue(tmp_path / "c.yaml")


@pytest.mark.parametrize("template", ["../templates/openfoam", "/etc/passwd", "box/../box", "nope", "box.in.j2", ""])
def test_a_template_is_a_name_in_liggghts_inputs(template):
    data = {**copy.deepcopy(CAT["settling"]), "template": template}
    with pytest.raises(ConfigError, match=r"template: no LIGGGHTS template .* use one of \['box'\]"):
        parse_case(data, "settling")
    assert parse_case({**data, "template": "box"}, "settling").template == "box"


# --- the machine plays no part in a case's validity; it is checked where the case runs


def test_memory_is_checked_at_the_start_of_a_run_not_when_loading(tmp_path, monkeypatch, capsys):
    from sedflow.case import render
    from sedflow.cli import main
    from sedflow.config import machine
    monkeypatch.setattr(machine, "_memory_bytes", lambda: 1e5)
    cfg = load_case(CAT_PATH, "cloud")                  # valid whatever the machine
    with pytest.raises(ConfigError, match="particles.count / domain.cells: the run needs about .* GiB"):
        check_machine(cfg)
    render(cfg, tmp_path / "run")
    assert main(["run", str(tmp_path / "run")]) == 2
    assert "this machine's" in capsys.readouterr().err
    assert not (tmp_path / "run" / "output").exists()


def test_cli_refuses_bad_case_before_writing_anything(tmp_path, capsys):
    from sedflow.cli import main
    f = catalogue(tmp_path, {"x": {"extends": "settling", "fluid": {"nu": None}}})
    rc = main(["prepare", "x", str(tmp_path / "run"), "--catalogue", str(f)])
    assert rc == 2
    assert "fluid.nu" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()
    for bad in (["coupling.end_time=["], ["fluid=3", "fluid.nu=1"], ["=1"]):
        sets = [a for b in bad for a in ("--set", b)]
        assert main(["prepare", "settling", str(tmp_path / "run"), "--catalogue", str(CAT_PATH), *sets]) == 2
        assert "--set" in capsys.readouterr().err and not (tmp_path / "run").exists()
