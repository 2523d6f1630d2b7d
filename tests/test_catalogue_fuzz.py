"""The loader under malformed input (hypothesis): mutants of every entry of the tests'
catalogue, with keys deleted, types changed, extreme numbers, NaN and +-inf, lists for
scalars and scalars for lists, unknown keys and deep nesting. Each gives a valid
CaseConfig or a one-line ConfigError in bounded work (function calls, not seconds: a
loaded machine does the same work slower), never another exception; through `sedflow
prepare`, nothing is written for a refused one.

The examples are derandomized (the same ones each run: a failure reproduces). SEDFLOW_FUZZ=N
multiplies their number (a longer campaign), SEDFLOW_FUZZ_SEED=S draws others from seed S."""
import copy
import math
import os
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from work import bounded_work
from sedflow.config import SCHEMES, CaseConfig, ConfigError, load_case, load_catalogue, parse_case

CAT_PATH = Path(__file__).parent / "data" / "catalogue.yaml"
DOC = yaml.safe_load(CAT_PATH.read_text())
RESOLVED = load_catalogue(CAT_PATH)
SCALE = int(os.environ.get("SEDFLOW_FUZZ", "1"))
SEED = int(os.environ["SEDFLOW_FUZZ_SEED"]) if "SEDFLOW_FUZZ_SEED" in os.environ else None
WORK = 500_000        # function calls one load may make (measured over the derandomized examples: at most 12,800)

EXTREMES = [0, -1, 1, 3, 0.5, 1e-300, 5e-324, 1e300, 1.7976931348623157e308, -1e300, math.nan,
            math.inf, -math.inf, 2 ** 63, -2 ** 63, 10 ** 30, True, False, None, "", "auto", "x",
            "../x", "/etc/passwd", "a\nb", [], {}, [0, 0, 0], [1e300] * 3, [math.nan] * 3,
            [1, 2, 3, 4, 5, 6], {"a": 1}, *SCHEMES, "bed", "lattice", "single", "random", "dune", "B"]
scalars = st.sampled_from(EXTREMES) | st.floats() | st.integers() | st.text(max_size=8)
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=4)
                      | st.dictionaries(st.text(max_size=6), inner, max_size=3), max_leaves=8)


def _paths(node, path=()):
    """Every place in a nested mapping/list, the root included."""
    yield path
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for k, v in items:
        yield from _paths(v, path + (k,))


def _deep(value, depth):
    for i in range(depth):
        value = {"a": value} if i % 2 else [value]
    return value


def _scale(x, k):
    """x times 10**k, infinite where that overflows (x may be a huge integer)."""
    try:
        return x * 10.0 ** k
    except OverflowError:
        return math.inf


@st.composite
def mutated(draw, tree):
    """`tree` after 1 to 4 mutations, each at one place in it."""
    tree = copy.deepcopy(tree)
    for _ in range(draw(st.integers(1, 4))):
        path = draw(st.sampled_from(list(_paths(tree))))
        parent = tree
        for k in path[:-1]:
            parent = parent[k]
        old = parent[path[-1]] if path else tree
        op = draw(st.sampled_from(["delete", "replace", "wrap", "unwrap", "scale", "unknown", "deep"]))
        if op == "delete" and path:
            del parent[path[-1]]
            continue
        if op == "replace":
            new = copy.deepcopy(draw(values))     # EXTREMES' own lists stay as they are
        elif op == "wrap":
            new = [old]
        elif op == "unwrap":
            new = (old[0] if old else None) if isinstance(old, list) else next(iter(old.values()), None) \
                if isinstance(old, dict) else old
        elif op == "scale" and isinstance(old, (int, float)) and not isinstance(old, bool):
            new = _scale(old, draw(st.integers(-300, 300)))
        elif op == "unknown" and isinstance(old, dict):
            new = {**old, draw(st.text(min_size=1, max_size=8)): copy.deepcopy(draw(values))}
        elif op == "deep":
            new = _deep(copy.deepcopy(draw(scalars)), draw(st.integers(2, 60)))
        else:
            new = copy.deepcopy(draw(values))
        if path:
            parent[path[-1]] = new
        else:
            tree = new
    return tree


def refused_or_valid(load) -> CaseConfig | None:
    """The property: a valid case, or a one-line ConfigError; in bounded work either way."""
    try:
        with bounded_work(WORK):
            cfg = load()
    except ConfigError as e:
        msg = str(e)
        assert msg and "\n" not in msg and len(msg) < 1200, msg
        cfg = None
    if cfg is not None:
        assert all(math.isfinite(v) for v in cfg.derived().values())
        # a run folder's case.yaml is the dump: read back, the same case
        assert parse_case(yaml.safe_load(yaml.safe_dump(cfg.model_dump(mode="json")))) == cfg
    return cfg


def fuzz(examples):
    chosen = settings(max_examples=examples * SCALE, deadline=None, database=None,
                      derandomize=SEED is None, suppress_health_check=list(HealthCheck))
    return chosen if SEED is None else lambda test: seed(SEED)(chosen(test))


@fuzz(100)
@given(st.data())
def test_a_mutated_entry_is_a_case_or_one_line(data):
    name = data.draw(st.sampled_from(sorted(RESOLVED)))
    entry = data.draw(mutated(RESOLVED[name]))
    refused_or_valid(lambda: parse_case(entry, name))


def _write(doc, path):
    path.write_text(yaml.safe_dump(doc, allow_unicode=True, sort_keys=False))
    return path


@fuzz(40)
@given(st.data())
def test_a_mutated_catalogue_file_loads_or_is_one_line(tmp_path_factory, data):
    doc = data.draw(mutated(DOC))
    f = _write(doc, tmp_path_factory.mktemp("cat") / "c.yaml")
    names = sorted((doc.get("cases") or {}) if isinstance(doc, dict) and isinstance(doc.get("cases"), dict) else [])
    name = data.draw(st.sampled_from([str(n) for n in names] or ["settling"]))
    refused_or_valid(lambda: load_case(f, name))


@fuzz(10)
@given(st.data())
def test_prepare_writes_nothing_for_a_refused_mutant(tmp_path_factory, capsys, data):
    from sedflow.cli import main
    name = data.draw(st.sampled_from(sorted(RESOLVED)))
    folder = tmp_path_factory.mktemp("prep")
    f = _write({"cases": {"m": data.draw(mutated(RESOLVED[name]))}}, folder / "c.yaml")
    run = folder / "run"
    rc = main(["prepare", "m", str(run), "--catalogue", str(f)])
    err = capsys.readouterr().err
    if rc == 0:
        assert load_case(run / "case.yaml") == load_case(f, "m")
    else:
        assert rc == 2 and err.startswith("sedflow: config error: ") and err.count("\n") == 1, err
        assert not run.exists()


@pytest.mark.parametrize("name", sorted(RESOLVED))
def test_every_entry_of_the_test_catalogue_is_a_case(name):
    assert refused_or_valid(lambda: parse_case(copy.deepcopy(RESOLVED[name]), name)) is not None
