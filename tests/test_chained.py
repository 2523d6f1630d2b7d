"""Runs longer than a job (issue 35): `sedflow run` stops on SIGUSR1 or SIGTERM, or ahead
of its SLURM job's time limit, at the next exchange with a checkpoint and exit status 75;
run again (Snakemake's retries do it, on SLURM) it goes on from there, and the chained
run's records are those of the run made in one go."""
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from sedflow.coupling.layout import FLUID, PARTICLES
from sedflow.coupling.supervisor import EXIT_STOPPED, StopOnRequest, slurm_seconds

ROOT = Path(__file__).resolve().parent.parent
OVER = dict(coupling={"end_time": 0.04}, output={"particle_interval": 1, "checkpoint_interval": 1000})


def test_squeues_time_left_in_seconds():
    assert slurm_seconds("1-02:03:04") == 86400 + 2 * 3600 + 3 * 60 + 4
    assert slurm_seconds("02:03:04\n") == 7384 and slurm_seconds("3:05") == 185 and slurm_seconds("45") == 45
    assert slurm_seconds("UNLIMITED") is None and slurm_seconds("NOT_SET") is None and slurm_seconds("") is None


def fake_squeue(tmp_path, left: str) -> dict:
    """An environment in a SLURM job whose squeue says `left` is left."""
    bin_ = tmp_path / "bin"
    bin_.mkdir(exist_ok=True)
    (bin_ / "squeue").write_text(f"#!/bin/sh\necho {left}\n")
    (bin_ / "squeue").chmod(0o755)
    return {**os.environ, "SLURM_JOB_ID": "42", "PATH": f"{bin_}:{os.environ['PATH']}"}


def test_the_stop_is_asked_a_margin_before_the_jobs_time_limit(tmp_path):
    t0 = time.monotonic()
    stop = StopOnRequest(None, fake_squeue(tmp_path, "1:00:00"))         # 1 h left: the default 600 s margin
    assert 3000 - 1 < stop.deadline - t0 < 3000 + 5
    stop = StopOnRequest(None, fake_squeue(tmp_path, "2:00"))            # a short job: a quarter of it
    assert 90 - 1 < stop.deadline - t0 < 90 + 5
    stop = StopOnRequest(None, {**fake_squeue(tmp_path, "2:00"), "SEDFLOW_STOP_MARGIN": "100"})
    assert 20 - 1 < stop.deadline - t0 < 20 + 5
    assert StopOnRequest(None, fake_squeue(tmp_path, "UNLIMITED")).deadline is None
    assert StopOnRequest(None, {k: v for k, v in os.environ.items() if k != "SLURM_JOB_ID"}).deadline is None


def sedflow_run(run, env=None, **kw):
    return subprocess.Popen([sys.executable, "-m", "sedflow.cli", "run", str(run)], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def records(run) -> dict:
    out = {}
    for rec in (PARTICLES, FLUID):
        with h5py.File(rec.path(run)) as f:
            f.visititems(lambda n, o: out.__setitem__(f"{rec.file}:{n}", o[()])
                         if isinstance(o, h5py.Dataset) else None)
    return out


def assert_continues(chained, whole, stops):
    """The chained run's records against the one made in one go: the same datasets and
    rows; bitwise to each stop and for 10 exchanges on (LIGGGHTS rebuilds its neighbour
    lists at a restart: round-off after, test_coupled.py measured it), 1e-12 m at the end."""
    a, b = records(whole), records(chained)
    assert a.keys() == b.keys() and all(a[k].shape == b[k].shape for k in a)
    assert np.array_equal(a["particles.h5:exchange"], b["particles.h5:exchange"])
    x = "particles.h5:" + PARTICLES.x
    np.testing.assert_array_equal(b[x][:stops[0] + 11], a[x][:stops[0] + 11])
    np.testing.assert_allclose(b[x], a[x], rtol=0, atol=1e-12)
    differ = sorted(k for k in a if not np.array_equal(a[k], b[k], equal_nan=True))
    print(f"stops at {stops}; datasets not bitwise equal: {len(differ)} of {len(a)} {differ}; largest x "
          f"difference {np.abs(b[x] - a[x]).max():.3g} m")


@pytest.mark.solvers
@pytest.mark.parametrize("sig", ["SIGUSR1", "SIGTERM"])
def test_a_signal_stops_the_run_with_a_checkpoint_and_the_next_run_goes_on(tmp_path, sig):
    from test_coupled import prepare
    from sedflow.coupling.supervisor import run_case
    whole = prepare(tmp_path, "cloud", "whole", **OVER)
    run_case(whole)
    run = prepare(tmp_path, "cloud", "stopped", **OVER)
    first = sedflow_run(run)
    beat = run / "output" / "heartbeat"
    for _ in range(1200):                  # until the loop beats per exchange, then a while on
        if beat.exists() and beat.read_text().strip() not in ("", "1860", "240"):
            break
        time.sleep(0.05)
    time.sleep(1.0)
    first.send_signal(getattr(__import__("signal"), sig))
    out, err = first.communicate(timeout=600)
    assert first.returncode == EXIT_STOPPED, err[-3000:]
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out + err, err[-3000:]
    k = int(re.search(r"stopped at exchange (\d+) of 400 on SIGUSR1, its checkpoint written", lines[0]).group(1))
    assert f"asked by {sig}" in lines[0] and f"sedflow run {run}" in lines[0] and 0 < k < 400
    assert os.readlink(run / "output" / "checkpoint" / "latest") == f"k{k}"
    assert not (run / "output" / "failure.json").exists()          # stopped, not failed
    assert subprocess.run(["pgrep", "-f", str(run)], capture_output=True).returncode == 1   # none left
    timing = run_case(run)
    assert timing["resumed_at"] == k and timing["exchanges"] == 400 - k
    assert_continues(run, whole, [k])


def timed_run(run, env=None):
    """`sedflow run` as a job runs it: (its return code, stderr, and once it has ended, the
    start-up before its loop and the loop's wall s, from its timing.json: what a job's time
    must cover after `sedflow run` has asked squeue)."""
    p = sedflow_run(run, env)
    out, err = p.communicate(timeout=600)
    if p.returncode:
        return p.returncode, err, None, None
    t = json.loads((run / "output" / "timing.json").read_text())
    return 0, err, t["total_wall_seconds"] - t["loop_wall_seconds"], t["loop_wall_seconds"]


# long enough that a third of the loop is well above squeue's whole seconds and the
# start-up's spread (1,200 exchanges: 7-12 s of loop)
CHAIN = dict(coupling={"end_time": 0.12}, output={"particle_interval": 1, "checkpoint_interval": 1000})


@pytest.mark.solvers
def test_a_run_chained_over_three_jobs_ends_as_the_run_made_in_one(tmp_path):
    """Each `sedflow run` in a 'job' whose squeue says its start-up plus a third of its loop's
    wall time is left: stopped ahead of each limit with exit 75, run again until it ends, as
    Snakemake's retries do in a SLURM job. The job's length comes from a run timed the same
    way; a chain that ended in one job (its start-up was quicker than the timed run's: a cold
    first start) is timed and made again, up to three times."""
    from test_coupled import prepare
    whole = prepare(tmp_path, "cloud", "whole", **CHAIN)
    code, err, startup, loop = timed_run(whole)
    assert code == 0, err[-3000:]
    for attempt in range(3):
        job = startup + loop / 3
        env = {**fake_squeue(tmp_path, f"0:{max(3, round(job)):02d}"), "SEDFLOW_STOP_MARGIN": "0"}
        run = prepare(tmp_path, "cloud", f"chained{attempt}", **CHAIN)
        stops = []
        for _ in range(12):
            code, err, startup, loop = timed_run(run, env)
            if code == 0:
                break
            assert code == EXIT_STOPPED and "asked by the SLURM job's time limit" in err, err[-3000:]
            stops.append(int(re.search(r"stopped at exchange (\d+)", err).group(1)))
        if stops:
            break
    # a third of the run's loop per 'job' gives 2-3 stops on a steady machine; the load can
    # change between the runs (the real chain over SLURM jobs: tests/test_slurm.py)
    assert code == 0 and len(stops) >= 1 and stops == sorted(stops), (stops, err[-2000:])
    print(f"{len(stops) + 1} jobs of {job:.1f} s, attempt {attempt + 1}")
    assert_continues(run, whole, stops)


def spinup_records(run) -> dict:
    """The spin-up's record (output/spinup_fluid.h5) and its final fields (fluid/0)."""
    import foamlib
    from sedflow.coupling.layout import SPINUP_FLUID
    out = {}
    with h5py.File(SPINUP_FLUID.path(run)) as f:
        f.visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) else None)
    for name in ("U", "p"):
        out[f"0/{name}"] = np.asarray(foamlib.FoamFieldFile(run / "fluid" / "0" / name).internal_field)
    return out


@pytest.mark.solvers
def test_a_stopped_spinup_goes_on_from_its_checkpoint_to_the_spinup_made_in_one_go(tmp_path):
    """`sedflow spinup` asked to stop (SIGTERM, as a job's end sends it) after its first
    checkpoint: it writes one at the next exchange and exits 75, leaving fluid/0 as it was;
    run again, it takes the very steps of the spin-up made in one go (the fluid's old
    times, the deposit and the driving gradient are in the checkpoint): its record and
    final fields are bitwise those (the times to 1e-9 of their value: OpenFOAM restarts
    its clock from the time folder's name, of 10 digits), and the checkpoint is gone once
    it has ended. In between it is kept (`sedflow keep`: the spin-up's checkpoint) and the
    run folder deleted: a folder rendered elsewhere takes the kept bed and spin-up in
    (`--from-kept`) and goes on; kept once spun up, its flow is taken as it is."""
    import shutil
    from test_coupled import prepare
    from sedflow.coupling.keep import keep
    from sedflow.settle import settle
    over = dict(fluid={"initial": "rest", "spinup": 0.03, "spinup_max": 0.03}, coupling={"end_time": 0.001},
                output={"checkpoint_interval": 100})
    whole = prepare(tmp_path, "case1a_smoke", "whole", **over)
    settle(whole)
    run = tmp_path / "stopped"
    shutil.copytree(whole, run, symlinks=True)          # the same settled bed
    spin = [sys.executable, "-m", "sedflow.cli", "spinup"]
    done = subprocess.run([*spin, str(whole)], cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    initial = (run / "fluid" / "0" / "U").read_bytes()
    first = subprocess.Popen([*spin, str(run)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    latest = run / "output" / "spinup_checkpoint" / "latest"
    for _ in range(6000):
        if latest.exists() or first.poll() is not None:
            break
        time.sleep(0.01)
    first.send_signal(__import__("signal").SIGTERM)
    out, err = first.communicate(timeout=600)
    assert first.returncode == EXIT_STOPPED, err[-3000:]
    from sedflow.config import load_case
    n = int(np.ceil(0.03 / load_case(run / "case.yaml").exchange_interval - 1e-9))
    m = re.search(rf"spin-up stopped at exchange (\d+) of {n} .* on SIGTERM, its checkpoint written", err)
    assert m, err[-3000:]
    k = int(m.group(1))
    assert 100 <= k < n and os.readlink(latest) == f"k{k}"     # 100: asked while writing that one
    assert (run / "fluid" / "0" / "U").read_bytes() == initial and not (run / "output" / "spinup.json").exists()
    # kept (`sedflow keep`), the run folder gone; elsewhere a run folder rendered from the
    # entry takes the kept bed (no settling) and the kept spin-up in, and goes on
    kept = keep(run, tmp_path / "kept")
    assert (kept["stage"], kept["exchange"]) == ("spin-up", k)
    shutil.rmtree(run)
    run = prepare(tmp_path / "elsewhere", "case1a_smoke", "run", **over)
    from_kept = ["--from-kept", str(tmp_path / "kept")]
    took = subprocess.run([sys.executable, "-m", "sedflow.cli", "settle", str(run), *from_kept], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert took.returncode == 0 and "not settled again" in took.stdout, took.stderr[-3000:]
    assert (run / "dem" / "bed.data").read_bytes() == (whole / "dem" / "bed.data").read_bytes()
    again = subprocess.run([*spin, str(run), *from_kept], cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert again.returncode == 0, again.stderr[-3000:]
    assert "continuing the kept spin-up" in again.stdout
    assert f"resuming from its checkpoint at exchange {k}" in again.stdout
    info = json.loads((run / "output" / "spinup.json").read_text())
    assert info["resumed_at"] == k and info["exchanges"] == n
    a, b = spinup_records(whole), spinup_records(run)
    assert a.keys() == b.keys() and len(a) > 4
    for name in a:      # OpenFOAM's clock restarts from the folder's name (timePrecision 10 digits)
        if name.endswith("time"):
            np.testing.assert_allclose(b[name], a[name], rtol=1e-9, atol=0, err_msg=name)
        else:
            np.testing.assert_array_equal(b[name], a[name], err_msg=name)
    assert not (run / "output" / "spinup_checkpoint").exists()
    assert [p.name for p in (run / "fluid").iterdir() if p.name.replace(".", "").isdigit()] == ["0"]
    # kept once spun up: another rendered folder takes the spun-up flow, with nothing to spin up
    assert keep(run, tmp_path / "spun")["stage"] == "spun up"
    third = prepare(tmp_path / "third", "case1a_smoke", "run", **over)
    for cmd in ("settle", "spinup"):
        took = subprocess.run([sys.executable, "-m", "sedflow.cli", cmd, str(third), "--from-kept",
                               str(tmp_path / "spun")], cwd=ROOT, capture_output=True, text=True, timeout=300)
        assert took.returncode == 0, took.stderr[-3000:]
    assert "nothing to spin up" in took.stdout and not (third / "fluid" / "log.spinup").exists()
    for name in ("U", "p"):
        assert (third / "fluid" / "0" / name).read_bytes() == (whole / "fluid" / "0" / name).read_bytes()
