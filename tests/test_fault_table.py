"""The fault table of docs/validation/reliability.md (issue 35) is the suite's: each row's
"what the user sees" is made here by the code itself on a small fixture (paths as RUN,
machine-dependent sizes as N) where no solver is needed, and otherwise is the line the
named test asserts, on real solvers; every row names the test that tries the fault.
A table that differs from what the code says fails; SEDFLOW_WRITE_DOCS=1 writes it."""
from __future__ import annotations

import contextlib
import errno
import io
import os
import re
from pathlib import Path


ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "validation" / "reliability.md"
BEGIN = "<!-- fault table: written by tests/test_fault_table.py (SEDFLOW_WRITE_DOCS=1), which checks it -->"
END = "<!-- end of the fault table -->"


def _checkpoint_line(tmp, damage) -> str:
    from sedflow.coupling.checkpoint import Checkpoint
    from test_checkpoint_faults import checkpoints
    folder = tmp / "RUN" / "output" / "checkpoint"
    checkpoints(folder)
    damage(folder)
    said = []
    try:
        Checkpoint(folder, setup="setup-1").choose(say=said.append)
    except Exception as e:      # noqa: BLE001 - the line the user gets
        return f"sedflow: {type(e).__name__}: {e}"
    return f"[CASE] {said[0]}"


def _flip(path):
    from test_checkpoint_faults import flip
    flip(path)


def _other_manifest(folder):
    from test_checkpoint_faults import checkpoints
    other = checkpoints(folder.parent / "other", seed=2)
    (folder / "k4" / "manifest.json").write_bytes((other.latest / "manifest.json").read_bytes())


def _storage_line(tmp, exc) -> str:
    from sedflow.coupling.storage import explain
    run = tmp / "RUN"
    (run / "output").mkdir(parents=True, exist_ok=True)
    return f"sedflow: StorageError: {explain(exc, run)}"


def _cli_line(tmp, *args, stream="stderr") -> str:
    from sedflow.cli import main
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        main([str(a) for a in args])
    return (err if stream == "stderr" else out).getvalue().strip()


def _prepare_over_another(tmp, *extra, stream="stderr") -> str:
    run = tmp / "RUN"
    _cli_line(tmp, "prepare", "settling", run, stream="stdout")
    (run / "output").mkdir(exist_ok=True)
    (run / "output" / "particles.h5").write_bytes(b"records")
    return _cli_line(tmp, "prepare", "cloud", run, *extra, stream=stream)


def _file_as_folder(tmp) -> str:
    (tmp / "RUN").write_text("")
    return _cli_line(tmp, "run", tmp / "RUN")


RUN = "RUN"
STOPPED = ("sedflow: RunStopped: stopped at exchange K of N on SIGUSR1, its checkpoint written; "
           f"`sedflow run {RUN}` goes on from it (asked by {{why}}); exit status 75")

# (fault, what the user sees: made by the code, or the line its test asserts; what is kept; test)
ROWS = [
    ("latest checkpoint: bytes flipped, size kept", lambda t: _checkpoint_line(t, lambda f: _flip(f / "k4" / "state.npz")),
     "both checkpoints (the damaged one left in place); the run goes on from the one before, its records "
     "cut back to it", "test_checkpoint_faults.py::test_a_damaged_latest_is_passed_over_for_the_one_before"),
    ("latest checkpoint: a file truncated", lambda t: _checkpoint_line(t, lambda f: os.truncate(f / "k4" / "state.npz", 100)),
     "as above", "test_checkpoint_faults.py::test_a_damaged_latest_is_passed_over_for_the_one_before"),
    ("latest checkpoint: a file missing", lambda t: _checkpoint_line(t, lambda f: (f / "k4" / "dem.restart").unlink()),
     "as above", "test_checkpoint_faults.py::test_a_damaged_latest_is_passed_over_for_the_one_before"),
    ("latest checkpoint: another case's manifest", lambda t: _checkpoint_line(t, _other_manifest),
     "as above", "test_checkpoint_faults.py::test_a_manifest_of_another_cases_checkpoint_is_not_taken_for_it"),
    ("no checkpoint intact",
     lambda t: _checkpoint_line(t, lambda f: (_flip(f / "k4" / "state.npz"), os.truncate(f / "k2" / "dem.restart", 10))),
     "everything: nothing is deleted, the run does not start",
     "test_checkpoint_faults.py::test_where_none_is_intact_the_resume_stops_in_one_line_and_deletes_nothing"),
    ("a checkpoint's OpenFOAM fields gone", None, "the checkpoint before, resumed instead",
     "test_checkpoint_faults.py::test_the_fluid_fields_of_a_checkpoint_are_part_of_it"),
    ("disk full during a run (a 2 MB tmpfs, at exchange ~177 of 400)",
     lambda t: _storage_line(t, OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))),
     "records readable and continuous to the last exchange written, the checkpoints; with room made, the "
     "next `sedflow run` goes on from the last checkpoint and ends as the run that had the room",
     "test_storage_faults.py::test_a_full_disk_ends_the_run_in_one_line_and_the_next_run_goes_on"),
    ("disk full, met by a writer that names its file",
     lambda t: _storage_line(t, OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(t / "RUN" / "output" / "particles.h5"))),
     "as above", "test_storage_faults.py::test_the_disk_full_line_names_the_path_and_the_space"),
    ("a folder that cannot be written",
     lambda t: _storage_line(t, PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(t / "RUN" / "output" / "fluid.h5"))),
     "as above", "test_storage_faults.py::test_the_disk_full_line_names_the_path_and_the_space, "
     "test_storage_faults.py::test_an_unwritable_record_ends_the_run_in_one_line_and_the_next_run_goes_on"),
    ("`sedflow prepare` over another case's output", _prepare_over_another,
     "the folder as it was (nothing rendered)", "test_storage_faults.py::test_prepare_over_another_cases_output_is_refused_unless_forced"),
    ("... with --force", lambda t: _prepare_over_another(t, "--force", stream="stdout"),
     "the other case's output and fluid time folders", "test_storage_faults.py::test_prepare_over_another_cases_output_is_refused_unless_forced"),
    ("a run-folder path that is a file", _file_as_folder, "the file",
     "test_storage_faults.py::test_a_run_folder_that_is_a_file_is_one_line"),
    ("SIGUSR1 or SIGTERM to `sedflow run`", lambda t: STOPPED.format(why="SIGUSR1"),
     "a checkpoint at the next exchange; `sedflow run` goes on from it: positions bitwise equal to the run "
     "made in one go over 400 exchanges; over longer runs round-off after each restart (1.4e-7 m after "
     "2000 exchanges of colliding grains)", "test_chained.py::test_a_signal_stops_the_run_with_a_checkpoint_and_the_next_run_goes_on"),
    ("the SLURM job's time limit near (SEDFLOW_STOP_MARGIN s before it)",
     lambda t: STOPPED.format(why="the SLURM job's time limit"),
     "as above; the profile's retries submit the next job", "test_chained.py::test_a_run_chained_over_three_jobs_ends_as_the_run_made_in_one, "
     "test_slurm.py::test_a_run_longer_than_its_job_is_chained_over_jobs_by_the_profile"),
]


def _normalised(line: str, tmp: Path) -> str:
    line = line.replace(str(tmp / "RUN"), RUN).replace(str(tmp), "TMP")
    line = re.sub(r"its manifest \d+", "its manifest N", line)
    return re.sub(r"\d+ MB", "N MB", line)


def table(tmp: Path) -> str:
    rows = ["| fault | what the user sees (one line) | what is kept | tried by (tests/) |", "|---|---|---|---|"]
    for i, (fault, sees, kept, test) in enumerate(ROWS):
        folder = tmp / f"row{i}"
        folder.mkdir()
        line = "the line above, for the checkpoint before" if sees is None else _normalised(sees(folder), folder)
        assert "\n" not in line and "Traceback" not in line, (fault, line)
        cell = line.replace("|", "\\|")
        tests = ", ".join(f"`{t.strip()}`" for t in test.split(","))
        rows.append(f"| {fault} | `` {cell} `` | {kept} | {tests} |" if sees else f"| {fault} | {cell} | {kept} | {tests} |")
    return "\n".join(rows)


def test_every_row_names_a_test_that_exists():
    for *_, tests in ROWS:
        for t in tests.split(","):
            file, name = t.strip().split("::")
            assert re.search(rf"^def {name}\(", (ROOT / "tests" / file).read_text(), re.M), t


def test_the_fault_table_in_the_docs_is_what_the_code_says(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)            # sedflow prepare's default catalogue
    made = table(tmp_path)
    text = DOC.read_text() if DOC.exists() else ""
    if os.environ.get("SEDFLOW_WRITE_DOCS"):
        head, _, rest = text.partition(BEGIN)
        tail = rest.partition(END)[2] if rest else "\n"
        DOC.write_text(f"{head}{BEGIN}\n{made}\n{END}{tail}")
        text = DOC.read_text()
    assert BEGIN in text and END in text, f"{DOC} has no fault table; SEDFLOW_WRITE_DOCS=1 writes it"
    written = text.partition(BEGIN)[2].partition(END)[0].strip()
    assert written == made, f"{DOC}'s fault table is not what the code says; SEDFLOW_WRITE_DOCS=1 rewrites it"
