"""The coupled run's rules that need no solver (moved out of test_coupled.py's module-wide
`solvers` marker, so that they run, and can fail, where LIGGGHTS and OpenFOAM are missing):
the adaptive timeout, orphaned exchange folders, the fluid's start folder, a checkpoint
that does not match its manifest, the heartbeat, OpenFOAM's last words, rank 0's MPI
variables (the last two moved from test_dem_transports.py)."""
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


def test_last_words_of_an_openfoam_log(tmp_path):
    from sedflow.coupling.exchange import last_words
    log = tmp_path / "log"
    log.write_text("Time = 0.001\n\nCourant Number mean: 0.01 max: 0.2\nsmoothSolver ...\nTime = 0.0012\n\n"
                   "Courant Number mean: 0.5 max: 41.5\n#0  Foam::error::printStack\n"
                   "#1  Foam::sigFpe::sigHandler(int) at ??:?\n")
    assert last_words(log).startswith("floating-point exception at Time = 0.0012, last Courant number 41.5")
    log.write_text("Time = 0.5\n--> FOAM FATAL ERROR: \n\n    Unknown coupling command 'x'\n")
    assert last_words(log) == "fatal error at Time = 0.5: Unknown coupling command 'x'"
    assert last_words(tmp_path / "none") == ""
    # a log cut short inside a line (a full disk): the whole lines are read, no IndexError
    log.write_text("Time = 0.002\n\nCourant Number mean: 0.01 max: 0.2\nTime = 0.0021\n\nCourant Number mean: 0.0")
    assert last_words(log) == "last step begun at Time = 0.0021"


def test_rank_0_drops_mpiruns_variables_but_the_users():
    # rank 0 of a library run on N ranks starts the fluid solver, which must not take
    # itself for a rank of the coupling job; what the user set (listed by run_case) stays
    from sedflow.mpi import OWN_MPI_VARS, leave_mpi_job
    env = {"OMPI_MCA_btl": "self,vader", "OMPI_COMM_WORLD_SIZE": "2", "PMIX_RANK": "0",
           "PATH": "/usr/bin", OWN_MPI_VARS: "OMPI_MCA_btl"}
    leave_mpi_job(env)
    assert env == {"OMPI_MCA_btl": "self,vader", "PATH": "/usr/bin", OWN_MPI_VARS: "OMPI_MCA_btl"}
