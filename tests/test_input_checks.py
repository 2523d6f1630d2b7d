"""Malformed input, by table: case entries (each refused before anything is written,
with a one-line ConfigError naming the key) and catalogue files (each refused in one
line, within bounds of work and memory)."""
import copy
import math
import os
import tracemalloc
from pathlib import Path

import pytest

from work import TooMuchWork, bounded_work
from sedflow.config import MAX_BYTES, MAX_DEPTH, MAX_NODES, ConfigError, load_catalogue, load_case, parse_case

CAT_PATH = Path(__file__).parent / "data" / "catalogue.yaml"
CAT = load_catalogue(CAT_PATH)
DELETE = object()


def changed(base, changes):
    data = copy.deepcopy(CAT[base])
    for key, value in changes.items():
        *path, leaf = key.split(".")
        node = data
        for part in path:
            node = node.setdefault(part, {})
        if value is DELETE:
            node.pop(leaf, None)
        else:
            node[leaf] = value
    return data


BAD = [
    # (base case, changes, text the one-line error must contain)
    ("settling", {"fluid.nu": DELETE}, "fluid.nu"),
    ("settling", {"fluid.nu": "water"}, "fluid.nu"),
    ("settling", {"fluid.nu": -1e-6}, "fluid.nu"),
    ("settling", {"fluid.nu": math.nan}, "fluid.nu"),
    ("settling", {"fluid.rho": 0}, "fluid.rho"),
    ("settling", {"fluid.rho": True}, "fluid.rho"),
    ("settling", {"fluid.timestep": 0}, "fluid.timestep"),
    ("settling", {"fluid.timestep": -1e-4}, "fluid.timestep"),
    ("settling", {"fluid.timestep": math.nan}, "fluid.timestep"),
    ("settling", {"fluid.turbulence": "RANS"}, "fluid.turbulence"),
    ("settling", {"fluid.top": "open"}, "fluid.top"),
    ("case1a", {"fluid.ranks": 3}, "fluid.ranks"),
    # the explicit fluid drag at 40 DEM steps per exchange: 1.6 of the slip per CFD step
    ("case1a", {"coupling.dem_steps_per_exchange": 40}, "coupling.dem_steps_per_exchange"),
    ("case1a", {"fluid.nu": 2e-5}, "coupling.dem_steps_per_exchange"),       # 4x the drag
    ("case1a", {"fluid.flow_direction": [0, 0, 0]}, "fluid.flow_direction"),
    ("case1a", {"fluid.flow_direction": [0, 1, 0]}, "initial"),      # a poiseuille profile is in x
    ("case1a", {"domain.periodic": [True, True, True]}, "frozen_layers"),   # frozen bottom under moving grains
    ("case1a", {"domain.periodic": [True, True, True], "particles.frozen_layers": 0}, "placement.kind"),  # a bed needs a floor
    ("periodic_suspension", {"fluid.flow_direction": [0, 1, 0], "fluid.mean_velocity": 0.01}, "flow_direction"),
    ("periodic_suspension", {"gravity": [1.0, -9.81, 0.0]}, "gravity"),
    ("case1a", {"fluid.perturbation": 0.1, "fluid.initial": "rest"}, "perturbation"),
    ("case1a", {"fluid.spinup": -1.0}, "fluid.spinup"),
    ("case1a", {"fluid.spinup": 0.5, "fluid.spinup_max": 0.2}, "spinup_max"),
    ("settling", {"fluid.spinup": 0.5, "fluid.spinup_max": 1.0}, "mean_velocity"),
    ("case1a", {"regime": "ripples"}, "regime"),
    ("settling", {"fluid.initial": "turbulent"}, "fluid.initial"),
    ("settling", {"fluid.write_interval": 1e-9}, "fluid.write_interval"),
    ("settling", {"fluid.write_interval": 0}, "fluid.write_interval"),
    ("settling", {"fluid.colour": "blue"}, "fluid.colour"),
    ("settling", {"domain.size": [0.016, 0.048]}, "domain.size"),
    ("settling", {"domain.size": [0.016, -0.048, 0.016]}, "domain"),
    ("settling", {"domain.size": [0.016, math.inf, 0.016]}, "domain.size"),
    ("settling", {"domain.cells": [8, 24]}, "domain.cells"),
    ("settling", {"domain.cells": [8, 0, 8]}, "domain"),
    ("settling", {"domain.cells": [8, 2.5, 8]}, "domain.cells"),
    ("settling", {"domain.periodic": [True, True, True], "particles.frozen_layers": 1}, "frozen_layers"),
    ("settling", {"domain.grading_y": [[0.5, 0.5, 2.0], [0.2, 0.5, 1.0]]}, "grading_y"),
    ("settling", {"domain.grading_y": [[1.0, 1.0, 0.0]]}, "grading_y"),
    ("settling", {"domain.grading_y": [[1.0, 1.0]]}, "domain.grading_y"),
    ("settling", {"particles.diameter": True}, "particles.diameter"),
    ("settling", {"particles.diameter": 0.02}, "particles.diameter"),
    ("settling", {"particles.diameter": -5e-4}, "particles.diameter"),
    ("settling", {"particles.density": DELETE}, "particles.density"),
    ("settling", {"particles.count": 60}, "particles.count"),
    ("settling", {"particles.count": 0}, "particles.count"),
    ("settling", {"particles.count": 1.5}, "particles.count"),
    ("settling", {"particles.placement.kind": "grid"}, "particles.placement.kind"),
    ("settling", {"particles.placement.position": DELETE}, "particles.placement"),
    ("settling", {"particles.placement.position": [0.1, 0.01, 0.01]}, "particles.placement.position"),
    ("settling", {"particles.frozen_layers": -1}, "particles.frozen_layers"),
    ("settling", {"contact.stiffness": 0}, "contact.stiffness"),
    ("settling", {"contact.stiffness": math.inf}, "contact.stiffness"),
    ("settling", {"contact.restitution": 1.5}, "contact.restitution"),
    ("settling", {"contact.restitution": 0}, "contact.restitution"),
    ("settling", {"contact.friction": -0.1}, "contact.friction"),
    ("settling", {"dem.timestep": 5e-5}, "dem.timestep"),
    ("settling", {"dem.timestep": -1e-6}, "dem.timestep"),
    ("settling", {"dem.timestep": math.nan}, "dem.timestep"),
    ("settling", {"dem.transport": "socket"}, "dem.transport"),
    ("settling", {"coupling.dem_steps_per_exchange": 2.5}, "coupling.dem_steps_per_exchange"),
    ("settling", {"coupling.dem_steps_per_exchange": 30}, "coupling.dem_steps_per_exchange"),
    ("settling", {"coupling.dem_steps_per_exchange": 0}, "coupling.dem_steps_per_exchange"),
    ("settling", {"coupling.end_time": math.inf}, "coupling.end_time"),
    ("settling", {"coupling.end_time": 0}, "coupling.end_time"),
    ("settling", {"coupling.drag": "stokes_typo"}, "coupling.drag"),
    ("settling", {"coupling.forces": ["lift", "magnus"]}, "coupling.forces"),
    ("settling", {"coupling.model": "C"}, "coupling.model"),
    ("settling", {"coupling.scheme": "sedifom"}, "coupling.scheme"),
    ("settling", {"coupling.fluid_drag": "semi"}, "coupling.fluid_drag"),
    ("settling", {"coupling.order": "parallel"}, "coupling.order"),
    ("settling", {"coupling.order": "pipelined", "coupling.fluid_drag": "implicit"}, "coupling.order"),
    ("case1a", {"coupling.fluid_drag": "implicit"}, "coupling.fluid_drag"),      # a bed: measured on 1d
    ("seeded", {"coupling.fluid_drag": "implicit", "coupling.dem_steps_per_exchange": 2},
     "coupling.fluid_drag"),
    ("settling", {"coupling.eps_s_max": 1.2}, "coupling.eps_s_max"),
    ("settling", {"coupling.timeout": 0}, "coupling.timeout"),
    ("settling", {"coupling.averaging.weights": "spheres"}, "coupling.averaging.weights"),
    ("settling", {"coupling.averaging.sample": "nearest"}, "coupling.averaging.sample"),
    ("settling", {"coupling.averaging.bandwidth": [4, -1, 4]}, "coupling.averaging.bandwidth"),
    ("settling", {"coupling.averaging.smoothing": "diffusion",
                  "coupling.averaging.bandwidth": [1000, 2, 4]}, "coupling.averaging.bandwidth"),
    ("settling", {"coupling.averaging.steps": 0}, "coupling.averaging.steps"),
    ("settling", {"output.particle_interval": 0}, "output.particle_interval"),
    ("settling", {"output.vtk_interval": -1}, "output.vtk_interval"),
    ("settling", {"gravity": [0, 0, 0]}, "gravity"),
    ("settling", {"gravity": [0, -9.81]}, "gravity"),
    ("cloud", {"particles.count": 20000}, "particles.count"),
    ("cloud", {"particles.placement.region": [0, 0.008, 0.014, 0.006, 0, 0.008]}, "particles.placement.region"),
    ("cloud", {"particles.placement.region": [0, 0.02, 0.006, 0.014, 0, 0.008]}, "particles.placement.region"),
    ("cloud", {"particles.placement.region": [-0.001, 0.008, 0.006, 0.014, 0, 0.008]}, "particles.placement.region"),
    ("cloud", {"particles.placement.region": DELETE}, "particles.placement"),
    ("cloud", {"particles.count": 1000000000}, "particles.count"),
    ("packed_bed", {"particles.placement.spacing": 0.0004, "particles.count": 1331}, "particles.placement.spacing"),
    ("packed_bed", {"particles.count": 500}, "particles.count"),
    ("case1a", {"fluid.mean_velocity": 200.0}, "fluid.timestep"),
    ("case1a", {"coupling.averaging.bandwidth": [4, 0, 400]}, "coupling.averaging.bandwidth"),
    # fields typed and checked, derived quantities too
    ("settling", {"template": "../templates/openfoam"}, "template"),
    ("settling", {"template": 3}, "template"),
    ("settling", {"coupling.end_time": 1e-14}, "coupling.end_time"),      # no exchange at all
    ("settling", {"coupling.end_time": 1e300, "dem.timestep": 1e-300, "fluid.timestep": "auto"}, "coupling.end_time"),
    ("settling", {"contact.stiffness": 1e300, "particles.diameter": 1e-120}, "contact.stiffness"),
    ("settling", {"particles.density": 1e300, "fluid.rho": 1e-300}, "particles.density"),
    ("settling", {"gravity": [0, -1e200, 1e200]}, "gravity"),
    ("settling", {"coupling.forces": ["buoyancy", "lift", "buoyancy"]}, "coupling.forces"),
    ("settling", {"particles.count": 2 ** 60}, "particles.count"),
    ("settling", {"particles.placement.seed": 2 ** 40}, "particles.placement.seed"),
    ("settling", {"fluid.nu": [1e-6]}, "fluid.nu"),
    ("settling", {"domain.size": 0.016}, "domain.size"),
    ("settling", {"coupling": 3}, "coupling"),
    ("case1a", {"particles.count": 5000}, "particles.count"),             # the settled bed above the top
    ("packed_bed", {"particles.placement.spacing": 1e-9}, "particles.count"),   # counted, not built
]


@pytest.mark.parametrize("base, changes, key", BAD, ids=[f"{b}:{','.join(c)}" for b, c, _ in BAD])
def test_malformed_entry_is_refused_with_its_key(base, changes, key):
    with pytest.raises(ConfigError) as err:
        parse_case(changed(base, changes), base)
    msg = str(err.value)
    assert key in msg and "\n" not in msg, msg


FILES = [
    ("cases: {a: {fluid: [1, 2}\n", "YAML error"),
    ("cases:\n\ta: {}\n", "YAML error"),
    ("cases:\n  a: {fluid: {nu: 1.0e-6}}\n  a: {fluid: {nu: 2.0e-6}}\n", "appears twice"),
    ("defaults: [1, 2]\ncases: {a: {}}\n", "'defaults' must be a mapping"),
    ("cases: [a, b]\n", "'cases' must map"),
    ("- 1\n- 2\n", "must be a mapping"),
    ("cases: {a: 3}\n", "case 'a' must be a mapping"),
    ("cases: {a: {extends: b}}\n", "extends"),
    ("cases: {a: {extends: [b]}, b: {}}\n", "extends: no case ['b']"),
    ("cases: {a: {extends: a}}\n", "extends: a cycle (a -> a)"),
    ("cases: {a: &x {b: *x}}\n", "alias *x is inside the node it names"),
    ("cases: {a: *x}\n", "alias *x names no anchor"),
    ("base: &b {fluid: {nu: 1.0}}\ncases: {a: {<<: *b}}\n", "merge keys (<<) are not read"),
    ("base: {fluid: {nu: 1.0}}\ncases: {a: {}}\n", "unknown top-level key 'base'"),
    ("cases: {a: {<<: {fluid: {nu: 1.0}}}}\n", "merge keys (<<) are not read"),
    ("cases: {a: !!python/object:os.system {}}\n", "YAML error"),
    ("cases: {? [a] : {}}\n", "YAML error"),
    ("cases: {a: {}}\n---\ncases: {b: {}}\n", "YAML error"),
]


@pytest.mark.parametrize("text, what", FILES)
def test_malformed_catalogue_file_is_one_line(tmp_path, text, what):
    f = tmp_path / "c.yaml"
    f.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_case(f, "a")
    assert what in str(err.value) and "\n" not in str(err.value), str(err.value)


def test_binary_catalogue_is_one_line(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_bytes(bytes(range(256)))
    with pytest.raises(ConfigError, match="not a text"):
        load_case(f, "a")


def test_more_ranks_than_cores_stops_before_any_solver(tmp_path):
    import os
    from sedflow.coupling.supervisor import run_case
    from sedflow.coupling.exchange import SolverError
    from sedflow.case import render
    cores = len(os.sched_getaffinity(0))
    ranks = next(n for n in (2, 4, 8, 16, 32, 64) if n > cores)
    run = tmp_path / "many"
    render(load_case(CAT_PATH, "case1a", {"fluid": {"ranks": ranks}, "domain": {"cells": [64, 50, 2]}}), run)
    with pytest.raises(SolverError, match=f"fluid.ranks: {ranks} ranks but this job has {cores} cores"):
        run_case(run)
    assert not (run / "fluid" / "log.sedflowFoam").exists()


def _laughs(levels=9):
    """Each alias names ten of the one before: 10**levels values in a few hundred bytes."""
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]" for i in range(1, levels + 1)]
    return "cases:\n  a:\n    lol:\n" + "".join(f"      {line}\n" for line in lines)


def test_the_work_bound_fails_on_too_much_work():
    with pytest.raises(TooMuchWork):
        with bounded_work(1000):
            for _ in range(2000):
                abs(-1)
    with bounded_work(1000):
        sum(range(10000))           # one call


BOUNDED = [
    (_laughs(), "values with every alias expanded"),
    ("cases: {a: " + "[" * 100000 + "]" * 100000 + "}\n", "nesting depth"),
    ("cases:\n" + "".join(" " * (2 * i + 2) + f"k{i}:\n" for i in range(MAX_DEPTH + 1)) + "  " * (MAX_DEPTH + 2) + "v: 1\n",
     f"nested more than {MAX_DEPTH} deep"),
    ("cases: {a: {x: [" + ", ".join(["1"] * MAX_NODES) + "]}}\n", f"more than {MAX_NODES:,} values"),
    ("# " + "x" * MAX_BYTES + "\ncases: {}\n", "larger than 1 MiB"),
    ("cases:\n  s:\n    sweep: {fluid.nu: [" + ", ".join(f"{i}e-6" for i in range(1, 3000)) + "]}\n", "more than the 2,000 cases"),
]


@pytest.mark.parametrize("text, what", BOUNDED, ids=["aliases", "flow_depth", "block_depth", "nodes", "size", "sweep"])
def test_a_file_beyond_the_bounds_is_one_line_fast_and_small(tmp_path, text, what):
    f = tmp_path / "c.yaml"
    f.write_text(text)
    # bounded work (measured: 60 to 140,000 calls; an alias expanded would be 10**9)
    with pytest.raises(ConfigError) as err, bounded_work(1_000_000):
        load_case(f, "a")
    assert what in str(err.value) and "\n" not in str(err.value), str(err.value)
    tracemalloc.start()
    with pytest.raises(ConfigError):
        load_case(f, "a")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 500e6


def test_files_at_the_bounds_load_in_time(tmp_path):
    """A catalogue just inside each bound: a long extends chain, a wide entry, aliases
    expanding to nearly MAX_NODES, the largest sweep: each loads in bounded work (at most
    480,000 calls measured, the bound 5x that: a quadratic walk or an expansion exceeds it)."""
    base = CAT_PATH.read_text()
    n = MAX_NODES // 5 - 300
    texts = {
        "chain": base + "".join(f"  c{i}: {{extends: {f'c{i - 1}' if i else 'settling'}}}\n" for i in range(n // 2)),
        "wide": base + "  w:\n    extends: settling\n    junk: [" + ", ".join(["1"] * (MAX_NODES - 1500)) + "]\n",
        "aliases": base + "  _big: &big {" + ", ".join(f"k{i}: {i}" for i in range(900)) + "}\n"
                   + "".join(f"  e{j}: {{extends: settling, x: *big}}\n" for j in range(9)),
        "sweep": base + "  s:\n    extends: settling\n    sweep: {fluid.nu: ["
                 + ", ".join(f"{1 + i / 1e4:.6g}e-6" for i in range(1990)) + "]}\n",
    }
    for what, text in texts.items():
        f = tmp_path / f"{what}.yaml"
        f.write_text(text)
        with bounded_work(2_500_000):
            assert load_case(f, "settling").name == "settling", what


@pytest.mark.parametrize("make", [lambda d: d, lambda d: (os.mkfifo(d / "fifo"), d / "fifo")[1]], ids=["folder", "fifo"])
def test_a_catalogue_that_is_not_a_file_is_one_line(tmp_path, make):
    with pytest.raises(ConfigError, match="not a regular file"):
        load_case(make(tmp_path), "a")


def test_a_bed_takes_the_implicit_drag_with_model_b():
    """Model A's implicit drag is refused for a bed (its grains' explicit pressure-gradient
    force leaves the bed unstable); the implicit_b scheme (model B, the drag carrying the
    pressure gradient) is accepted, at 30 DEM steps per exchange, where the explicit drag's
    relaxation check refuses 2a above 7."""
    CAT = Path(__file__).resolve().parent.parent / "config" / "cases.yaml"
    with pytest.raises(ConfigError, match="model: B"):
        load_case(CAT, "case2a_laptop", {"coupling": {"fluid_drag": "implicit"}})
    with pytest.raises(ConfigError, match="at most 7"):
        load_case(CAT, "case2a_laptop", {"coupling": {"dem_steps_per_exchange": 30}})
    c = load_case(CAT, "case2a_laptop", {"coupling": {"scheme": "implicit_b", "dem_steps_per_exchange": 30}}).coupling
    assert (c.model, c.forces, c.fluid_drag, c.averaging.sample, c.averaging.confine) == \
        ("B", ["buoyancy", "lift"], "implicit", "cell", True)
