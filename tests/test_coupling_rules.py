"""The coupled run's rules that need no solver (moved out of test_coupled.py's module-wide
`solvers` marker, so that they run, and can fail, where LIGGGHTS and OpenFOAM are missing):
the adaptive timeout, orphaned exchange folders, the fluid's start folder, a checkpoint
that does not match its manifest."""
import json
import os
import subprocess

import pytest

from sedflow.coupling.exchange import SolverError


def test_adaptive_timeout_rule():
    from sedflow.coupling.loop import AdaptiveTimeout
    t = AdaptiveTimeout(600.0)
    for _ in range(19):
        t.add("dem", 0.05), t.add("fluid", 0.02)
    assert t.current() == 600.0                   # too few exchanges yet
    t.add("dem", 0.05), t.add("fluid", 0.02)
    assert t.current() == 30.0                    # 20 x 0.05 s is below the 30 s floor
    for _ in range(200):
        t.add("fluid", 4.0)
    assert t.current() == 80.0                    # 20 x the slower solver's median
    assert AdaptiveTimeout(50.0).current() == 50.0


def test_orphaned_exchange_folders_are_removed(tmp_path):
    from sedflow.coupling.fluid import remove_orphans
    dead = subprocess.Popen(["true"])
    dead.wait()
    for name, pid in (("sedflow-dead", dead.pid), ("sedflow-alive", os.getpid())):
        (tmp_path / name).mkdir()
        (tmp_path / name / "owner").write_text(str(pid))
    (tmp_path / "sedflow-young-unowned").mkdir()
    assert remove_orphans(tmp_path) == [tmp_path / "sedflow-dead"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sedflow-alive", "sedflow-young-unowned"]


def test_start_time_is_the_name_of_the_checkpoints_folder(tmp_path):
    """Late in a run OpenFOAM names its folders to 16 digits; the solver reports the
    checkpoint's time to 12, and OpenFOAM finds the folder only by its name (Case 1d,
    extended past 3 s from its checkpoint at 2.92644412559 s: "cannot find file
    2.926444126/p")."""
    from sedflow.coupling.fluid import set_start_time
    import foamlib
    (tmp_path / "system").mkdir()
    (tmp_path / "system" / "controlDict").write_text(
        "FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }\n"
        "startFrom latestTime;\nstartTime 0;\n")
    for name in ("0", "2.900020056576569", "2.926444125592975", "3.000035588163094"):
        (tmp_path / name).mkdir()
    set_start_time(tmp_path, 2.92644412559)
    cd = foamlib.FoamFile(tmp_path / "system" / "controlDict")
    assert cd["startFrom"] == "startTime" and repr(cd["startTime"]) == "2.926444125592975"
    with pytest.raises(SolverError, match="2.95"):
        set_start_time(tmp_path, 2.95)              # its folder gone: said before OpenFOAM starts


def test_an_incomplete_checkpoint_is_refused(tmp_path):
    from sedflow.coupling.checkpoint import Checkpoint
    ck = Checkpoint(tmp_path / "checkpoint")
    (tmp_path / "checkpoint" / "k5").mkdir(parents=True)
    (tmp_path / "checkpoint" / "k5" / "dem.restart").write_bytes(b"12")
    (tmp_path / "checkpoint" / "k5" / "manifest.json").write_text(
        json.dumps({"k": 5, "files": {"dem.restart": 3, "state.npz": 10}}))
    (tmp_path / "checkpoint" / "latest").symlink_to("k5")
    assert ck.exists()
    with pytest.raises(SolverError, match="damaged .dem.restart has 2 bytes, its manifest 3"):
        ck.load()




def test_a_heartbeat_is_stale_only_past_its_allowance(tmp_path):
    """The supervisor's rule, by the beat file's age (no waiting): quiet within the
    allowance it holds, overdue by the seconds past it."""
    import time
    from sedflow.coupling.supervisor import Heartbeat
    beat = tmp_path / "heartbeat"
    assert Heartbeat.stale(beat) is None                        # not beaten yet
    Heartbeat(beat).beat(14, force=True)
    assert beat.read_text() == "14\n" and Heartbeat.stale(beat) is None
    now = time.time()
    os.utime(beat, (now - 13, now - 13))
    assert Heartbeat.stale(beat) is None
    os.utime(beat, (now - 20, now - 20))
    assert 6 - 1 < Heartbeat.stale(beat) < 6 + 1
    beat.write_text("not a number")
    assert Heartbeat.stale(beat) is None
