"""DEM transports against the real LIGGGHTS (Debian 3.8.0)."""

import json
import math
import os
import sys
import subprocess
from pathlib import Path

import numpy as np
import pytest

from sedflow.coupling.dem.base import DEMError
from sedflow.coupling.dem.dump import read_binary_dump, read_text_dump
from sedflow.coupling.dem.files import DUMP_COLUMNS, FilesTransport
from sedflow.coupling.dem.library import LibraryTransport

DATA = Path(__file__).parent / "data"
TRANSPORTS = [LibraryTransport, FilesTransport]
pytestmark = pytest.mark.solvers


def drag_like(st):
    """Force recomputed from each state: damping plus a constant lift (N)."""
    return -1e-4 * st.v + np.array([0.0, 1.2e-6, 0.0])


def run_cloud(cls, tmp_path, setup=False, exchanges=30, nsteps=20):
    wd = tmp_path / cls.name
    with cls(DATA / "cloud.in", wd, wd / "log.liggghts", timeout=60, steps_per_exchange=nsteps,
             setup_each_advance=setup) as t:
        t.start()
        s0 = t.state()
        for _ in range(exchanges):
            st = t.state()
            t.set_forces(st.ids, drag_like(st))
            t.advance(nsteps)
        st = t.state()
        assert t.compute_seconds > 0
    return s0, st


@pytest.mark.parametrize("setup", [False, True], ids=["pre-no", "setup-each"])
def test_transports_identical(setup, tmp_path):
    (a0, a), (b0, b) = (run_cloud(cls, tmp_path, setup) for cls in TRANSPORTS)
    assert len(a.ids) == 64 and np.array_equal(a.ids, b.ids)
    assert a.step == b.step == a0.step + 600
    assert a.time == pytest.approx(a.step * 4e-6, rel=1e-14)
    # the cloud moved and hit the wall/each other (not a trivial comparison)
    assert np.abs(a.omega).max() > 1.0
    for k in ("x", "v", "omega", "radius"):
        xa, xb = getattr(a, k), getattr(b, k)
        scale = np.abs(xa).max()
        assert np.abs(xa - xb).max() <= 1e-12 * scale, k
    # in practice they are bitwise identical
    assert np.array_equal(a.x, b.x) and np.array_equal(a.v, b.v)


def assert_rel(actual, expected, rtol=1e-12):
    """Relative to the size of the velocity-change vector (a small component of
    it carries the round-off of v, which is larger than that component)."""
    err = np.linalg.norm(actual - expected) / np.linalg.norm(expected)
    assert err < rtol, (err, actual, expected)


@pytest.mark.parametrize("setup", [False, True], ids=["pre-no", "setup-each"])
@pytest.mark.parametrize("cls", TRANSPORTS, ids=lambda c: c.name)
def test_force_applied_fresh(cls, setup, tmp_path):
    """The force set before advance k acts in advance k (a different random force
    every exchange, so a stale force would show at once).

    pre no: dv = [(N - 1/2) F_k + 1/2 F_{k-1}] dt/m (first half-kick uses the
    force array of the previous run's last step, see base.py); with
    setup_each_advance: dv = F_k N dt/m.
    """
    nsteps, dt = 20, 4e-6
    rng = np.random.default_rng(1)
    wd = tmp_path / cls.name
    with cls(DATA / "single.in", wd, wd / "log.liggghts", timeout=60, steps_per_exchange=nsteps,
             setup_each_advance=setup) as t:
        t.start()
        st = t.state()
        m = 4.0 * math.pi / 3.0 * st.radius[0] ** 3 * 2500.0
        f_old = np.zeros((1, 3))
        for _ in range(15):
            f = rng.uniform(-2e-6, 2e-6, size=(1, 3))
            t.set_forces(st.ids, f)
            t.advance(nsteps)
            new = t.state()
            impulse = f * nsteps if setup else f * (nsteps - 0.5) + 0.5 * f_old
            assert_rel(new.v - st.v, impulse * dt / m)
            assert new.step == st.step + nsteps
            st, f_old = new, f
        # a force held (not set again) gives exactly F N dt / m in both modes
        t.advance(nsteps)
        assert_rel(t.state().v - st.v, f * nsteps * dt / m)


def test_dump_reader_matches_text(tmp_path):
    fmt = "%d %d" + " %.17g" * 10
    script = (
        f"include {DATA / 'cloud.in'}\nrun 50\n"
        f"dump t all custom 25 t.txt {DUMP_COLUMNS}\ndump_modify t format \"{fmt}\"\n"
        f"dump b all custom 25 b.bin {DUMP_COLUMNS}\nrun 50\n"
    )
    subprocess.run(["liggghts", "-log", "none"], input=script, text=True, cwd=tmp_path,
                   check=True, capture_output=True, timeout=60)
    txt, bins = read_text_dump(tmp_path / "t.txt"), read_binary_dump(tmp_path / "b.bin")
    assert [s.step for s in bins] == [s.step for s in txt] == [75, 100]
    for b, t in zip(bins, txt):
        assert b.natoms == t.natoms == 64
        np.testing.assert_array_equal(b.box, t.box)
        assert t.columns == DUMP_COLUMNS.split()
        np.testing.assert_array_equal(b.data, t.data)  # full precision, same order


@pytest.mark.parametrize("cls", TRANSPORTS, ids=lambda c: c.name)
def test_set_forces_rejects_bad_input(cls, tmp_path):
    wd = tmp_path / cls.name
    with cls(DATA / "single.in", wd, wd / "log.liggghts", timeout=60) as t:
        t.start()
        with pytest.raises(ValueError):
            t.set_forces([1], [[np.nan, 0, 0]])
        with pytest.raises(ValueError):
            t.set_forces([1, 2], [[0, 0, 0]])


def test_dead_liggghts_raises_files(tmp_path):
    """A LIGGGHTS ERROR gives DEMError naming the log; the transport refuses to go on."""
    wd = tmp_path / "files"
    log = wd / "log.liggghts"
    with FilesTransport(DATA / "single.in", wd, log, timeout=60) as t:
        t.start()
        with pytest.raises(DEMError) as e:
            t.command("no_such_command 1 2 3")
        assert str(log) in str(e.value) and "ERROR" in str(e.value) and "files" in str(e.value)
        with pytest.raises(DEMError):
            t.advance(10)


def in_child(tmp_path, body: str):
    """Run a library-transport snippet in its own process: a LIGGGHTS error or a
    watchdog timeout ends the host process (the driver supervises it the same way)."""
    failure = tmp_path / "failure.json"
    code = ("from pathlib import Path\nfrom sedflow.coupling.dem.library import LibraryTransport\n"
            f"wd = Path({str(tmp_path / 'lib')!r})\n"
            f"t = LibraryTransport(Path({str(DATA / 'single.in')!r}), wd, wd / 'log.liggghts', timeout=1.0)\n"
            "t.start()\n" + body)
    env = {**os.environ, "SEDFLOW_FAILURE_FILE": str(failure)}
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, errors="replace", timeout=120, env=env)
    return res, failure


def test_library_error_ends_the_process_with_the_error_in_the_log(tmp_path):
    res, _ = in_child(tmp_path, "t.command('no_such_command 1 2 3')\nprint('survived')")
    assert res.returncode != 0 and "survived" not in res.stdout
    assert "ERROR" in (tmp_path / "lib" / "log.liggghts").read_text(errors="replace")


def test_library_timeout_reports_and_exits(tmp_path):
    fifo = tmp_path / "never_written.fifo"
    os.mkfifo(fifo)  # LIGGGHTS blocks opening it: it never answers
    res, failure = in_child(tmp_path, f"t.command('variable q atomfile {fifo}')\nprint('survived')")
    assert res.returncode == 3 and "survived" not in res.stdout
    msg = json.loads(failure.read_text())
    assert msg["type"] == "DEMError" and "did not answer within 1 s" in msg["message"]
    assert "log.liggghts" in msg["message"]


def test_bad_input_script_raises_files(tmp_path):
    bad = tmp_path / "bad.in"
    bad.write_text("units si\natom_style granular\nfix x all nonsense\n")
    with pytest.raises(DEMError, match="ERROR"):
        with FilesTransport(bad, tmp_path, tmp_path / "log", timeout=60) as t:
            t.start()


@pytest.mark.parametrize("cls", TRANSPORTS, ids=lambda c: c.name)
def test_non_finite_state_raises(cls, tmp_path):
    wd = tmp_path / cls.name
    with cls(DATA / "single.in", wd, wd / "log.liggghts", timeout=60) as t:
        t.start()
        t.command("velocity all set 1e309 0 0 units box")  # atof -> inf
        t.advance(2)
        with pytest.raises(DEMError, match="NaN/inf") as e:
            t.state()
        assert str(wd / "log.liggghts") in str(e.value)


def test_timeout_raises_files(tmp_path):
    wd = tmp_path / "files"
    with FilesTransport(DATA / "single.in", wd, wd / "log.liggghts", timeout=60) as t:
        t.start()
        t.timeout = 1.0
        fifo = tmp_path / "never_written.fifo"
        os.mkfifo(fifo)  # LIGGGHTS blocks opening it: it never answers
        with pytest.raises(DEMError, match="no answer within"):
            t.command(f"variable q atomfile {fifo}")


def test_files_state_after_extra_run(tmp_path):
    """A run the periodic dump does not cover (command) still gives a fresh state."""
    wd = tmp_path / "files"
    with FilesTransport(DATA / "single.in", wd, wd / "log.liggghts", timeout=60) as t:
        t.start()
        s0 = t.state()
        t.command("run 7 pre no post no")
        s1 = t.state()
        assert s1.step == s0.step + 7
        np.testing.assert_allclose(s1.x - s0.x, 7 * 4e-6 * s0.v, rtol=1e-9)
        t.advance(13)
        assert t.state().step == s0.step + 20
        assert not list(wd.glob("dem_*.bin"))  # snapshots are deleted once read
