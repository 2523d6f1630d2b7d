"""A seeded bed form (particles.placement.bed_shape): the profile by hand, the input
checks, and a small real bed settled, carved and settled again in LIGGGHTS."""
import json
import math

import numpy as np
import pytest

from sedflow.analysis import dunes
from sedflow.config import BedShape, ConfigError, load_case

DP = 5e-4


def test_dune_profile_by_hand():
    # 4 mm long, 1 mm high, lee 45 deg: the lee falls 1 mm over 1 mm, the stoss rises over 3 mm
    s = BedShape(kind="dune", height=1e-3, wavelength=4e-3, lee_angle=45.0, crest=1e-3)
    x = np.array([1.0, 1.5, 2.0, 3.5, 5.0, 0.5]) * 1e-3
    np.testing.assert_allclose(s.profile(x), [1.0, 0.5, 0.0, 0.5, 1.0, 5 / 6], atol=1e-12)


def test_sinusoid_profile_by_hand():
    s = BedShape(kind="sinusoid", height=1e-3, wavelength=4e-3)     # crest at 2 mm
    np.testing.assert_allclose(s.profile(np.array([2e-3, 3e-3, 4e-3, 0.0])), [1.0, 0.5, 0.0, 0.0], atol=1e-12)


def test_lee_slope_of_a_sawtooth():
    # a profile that falls at 30 degrees downstream of its crest and rises slowly
    lx, n = 0.04, 200
    xc = (np.arange(n) + 0.5) * lx / n
    s = BedShape(kind="dune", height=2e-3, wavelength=lx, lee_angle=30.0)
    h = 5e-3 + s.height * s.profile(xc)
    assert dunes.lee_slope(xc, h, lx) == pytest.approx(30.0, abs=0.5)
    # noise on the flat crest upstream of the lee does not move it
    noisy = h + np.where(s.profile(xc) > 0.9, 2e-4 * np.sin(np.arange(n) * 2.1), 0.0)
    assert dunes.lee_slope(xc, noisy, lx) == pytest.approx(30.0, abs=1.0)


def test_lee_slope_of_a_sinusoid_by_hand():
    # between 20 % and 80 % of the height: cos(theta) = -0.6 .. 0.6, a run of
    # (acos(-0.6) - acos(0.6)) / (2 pi) wavelengths for 0.6 of the height
    lx, n, height = 0.04, 400, 2e-3
    xc = (np.arange(n) + 0.5) * lx / n
    h = 5e-3 + BedShape(kind="sinusoid", height=height, wavelength=lx).profile(xc) * height
    run = (math.acos(-0.6) - math.acos(0.6)) / (2 * math.pi) * lx
    assert dunes.lee_slope(xc, h, lx) == pytest.approx(math.degrees(math.atan(0.6 * height / run)), abs=0.05)


def _case(tmp_path, shape, count=1300):
    from sedflow.case import render
    over = {"domain": {"size": [0.012, 0.010, 0.002], "cells": [12, 20, 2]},
            "particles": {"count": count, "frozen_layers": 2,
                          "placement": {"kind": "bed", "region": [0, 0.012, 0, 0.02, 0, 0.002],
                                        "bed_shape": shape}},
            "coupling": {"end_time": 0.001, "averaging": {"sample": "trilinear"}},   # 1 dp cells at the bed
            "fluid": {"mean_velocity": 0.1, "ranks": 1},
            "dem": {"ranks": 1}}
    cfg = load_case("config/cases.yaml", "case1a", over)
    return cfg, render(cfg, tmp_path / "run")


@pytest.mark.parametrize("shape, message", [
    ({"kind": "dune", "height": 1e-3, "wavelength": 0.005}, "bed_shape.wavelength"),
    ({"kind": "dune", "height": 4e-3, "wavelength": 0.012}, "bed_shape.height"),
    ({"kind": "dune", "height": 2e-3, "wavelength": 0.012, "lee_angle": 5.0}, "lee_angle"),
    ({"kind": "ripple", "height": 1e-3, "wavelength": 0.012}, "bed_shape.kind"),
])
def test_bad_bed_shapes_are_refused_naming_the_key(tmp_path, shape, message):
    with pytest.raises(ConfigError, match=message):
        _case(tmp_path, shape)


@pytest.mark.solvers
def test_a_small_bed_is_carved_to_a_dune_and_settles_in_shape(tmp_path):
    """1,300 grains, 12 x 2 mm, ~12 dp deep: a 4 dp dune at 30 degrees carved and settled
    again. The measured shape (the eps_s interface on 1 dp bins) keeps most of the seeded
    height, its crest where it was seeded, and a lee no steeper than the carved one."""
    from sedflow.settle import settle
    shape = {"kind": "dune", "height": 2e-3, "wavelength": 0.012, "lee_angle": 30.0, "crest": 0.004}
    cfg, run = _case(tmp_path, shape)
    info = settle(run)
    assert (run / "dem" / "reshape.in").exists() and (run / "dem" / "carved.data").exists()
    assert info["grains"] == 1300 - info["removed"] and info["removed"] > 120
    m = info["shape"]
    assert 0.7 * 4 < m["crest_to_trough_dp"] < 1.15 * 4
    assert 10 < m["lee_slope_deg"] < 33
    x, h = np.array(m["x"]), np.array(m["h"])
    assert abs(x[np.argmax(h)] - 0.004) < 3 * DP            # the crest stays where it was seeded
    assert json.loads((run / "dem" / "bed.json").read_text())["shape"] == m


def test_the_still_water_column_of_a_seeded_case_is_a_flat_bed():
    """bed-check's column (a few cells across) cannot hold the seeded wavelength: it checks
    the case's grains and coupling on a flat bed, so its entry parses."""
    from sedflow.bed_check import column
    from sedflow.config import parse_case, read_catalogue
    from sedflow.config.layers import _merge
    resolved, _ = read_catalogue("config/cases.yaml")
    cfg = load_case("config/cases.yaml", "case2b_seeded")
    col = parse_case(_merge(resolved["case2b_seeded"], column(cfg, 400)), "col")
    assert col.particles.placement.bed_shape is None and col.domain.size[0] < cfg.domain.size[0]


def test_a_few_rattlers_do_not_hold_a_settled_bed_up():
    """settled_speed by hand: ten grains, nine still at 1e-4 m/s and one rattler at 0.04:
    every grain (quantile 1) waits for the rattler; 0.9 of them ('higher': the 9th of 10
    sorted speeds) are at 1e-4, below the 2e-3 m/s settle speed; 0.99 of ten is all ten,
    0.999 of a thousand allows one. The default is every grain."""
    from sedflow.config.schema import Placement
    from sedflow.settle import settled_speed
    speed = np.array([1e-4] * 9 + [0.04])
    assert settled_speed(speed, 1.0) == 0.04 and settled_speed(speed, 0.9) == 1e-4
    assert settled_speed(speed, 0.99) == 0.04          # 0.99 of ten grains: the tenth
    assert settled_speed(np.array([1e-4] * 999 + [0.04]), 0.999) == 1e-4
    assert Placement(kind="bed", region=(0, 1, 0, 1, 0, 1)).settle_quantile == 1.0
    with pytest.raises(ValueError, match="settle_quantile"):
        Placement(kind="bed", region=(0, 1, 0, 1, 0, 1), settle_quantile=0.5)
