"""A full disk, an unwritable folder, a run folder over another case's (issue 35): each
ends in one line naming the path and the fix, keeps what was written, and the next
`sedflow run` goes on. The real full disk is a small tmpfs (mounting needs root; CI runs
as root); the pure-Python parts run everywhere."""
import errno
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from sedflow.coupling import failure
from sedflow.coupling.layout import PARTICLES
from sedflow.coupling.storage import MB, explain, fault_errno, space_needed

ROOT = Path(__file__).resolve().parent.parent
ROOT_ONLY = pytest.mark.skipif(os.geteuid() != 0, reason="mounting a small tmpfs needs root (CI runs as root)")


def sedflow(*args, timeout=900):
    return subprocess.run([sys.executable, "-m", "sedflow.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout, cwd=ROOT)


def one_line(res) -> str:
    """The run's stderr: one line, no traceback."""
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in res.stdout + res.stderr, res.stderr[-3000:]
    return lines[0]


class Tmpfs:
    """A tmpfs of `size` at `path` (unmounted on exit), to fill for real."""

    def __init__(self, path: Path, size: str):
        self.path = path
        path.mkdir()
        subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)], check=True)

    def resize(self, size: str) -> None:
        subprocess.run(["mount", "-o", f"remount,size={size}", str(self.path)], check=True)

    def __enter__(self):
        return self

    def __exit__(self, *_):
        subprocess.run(["umount", "-l", str(self.path)], check=True)


def test_storage_faults_are_told_by_their_errno_or_h5pys_text(tmp_path):
    assert fault_errno(OSError(errno.ENOSPC, "No space left on device")) == errno.ENOSPC
    h5 = OSError("Can't write data (file write failed: time = Thu Dec 24 10:00:00 2026, filename = 'particles.h5', "
                 "file descriptor = 5, errno = 28, error message = 'No space left on device', buf = 0x1, ...)")
    assert h5.errno is None and fault_errno(h5) == errno.ENOSPC
    assert fault_errno(PermissionError(errno.EACCES, "Permission denied")) == errno.EACCES
    assert fault_errno(OSError(errno.EIO, "Input/output error")) is None
    assert fault_errno(FileNotFoundError(errno.ENOENT, "No such file")) is None


def test_the_disk_full_line_names_the_path_and_the_space(tmp_path):
    run = tmp_path / "run"
    (run / "output" / "checkpoint" / "k100").mkdir(parents=True)
    (run / "output" / "particles.h5").write_bytes(b"x" * (6 * MB))
    (run / "output" / "checkpoint" / "k100" / "state.npz").write_bytes(b"x" * (2 * MB))
    manifest = json.dumps({"k": 100, "fluid_time": 0.01})
    (run / "output" / "checkpoint" / "k100" / "manifest.json").write_text(manifest)
    (run / "output" / "checkpoint" / "latest").symlink_to("k100")
    (run / "fluid" / "0.01").mkdir(parents=True)
    (run / "fluid" / "0.01" / "U").write_bytes(b"x" * MB)
    (run / "case.yaml").write_text("output: {checkpoint_interval: 50}\n")
    # the records of 50 exchanges at 6 MB per 100, and a checkpoint: its files and OpenFOAM's fields
    assert space_needed(run) == 3 * MB + 2 * MB + len(manifest) + MB
    line = explain(OSError(errno.ENOSPC, "No space left on device", str(run / "output" / "fluid.h5")), run)
    assert "\n" not in line and f"the disk at {run / 'output'} is full" in line
    assert re.search(r"\(\d+ MB free; writing .*fluid.h5\): free at least \d+ MB", line), line
    assert f"sedflow run {run}" in line and "last checkpoint" in line
    line = explain(PermissionError(errno.EACCES, "Permission denied", str(run / "output" / "fluid.h5")), run)
    assert line.startswith(f"cannot write {run / 'output' / 'fluid.h5'} (Permission denied): make {run / 'output'} writable")


@ROOT_ONLY
def test_the_childs_report_is_written_on_a_full_disk(tmp_path, monkeypatch):
    """The tester's empty failure.json: the report goes into the blanks reserved for it."""
    with Tmpfs(tmp_path / "disk", "64k") as disk:
        path = disk.path / "failure.json"
        failure.reserve_file(path)
        with pytest.raises(OSError) as full, open(disk.path / "filler", "wb") as fh:
            while True:
                fh.write(b"x" * 4096)
                fh.flush()
        assert full.value.errno == errno.ENOSPC
        with pytest.raises(OSError):                 # a new file cannot be written ...
            (disk.path / "new.json").write_text("{" + "x" * 8192 + "}")
        monkeypatch.setenv(failure.ENV, str(path))
        failure.report("StorageError", "the disk is full")    # ... the reserved one can
        assert json.loads(path.read_text()) == {"type": "StorageError", "message": "the disk is full"}
        assert not Path(failure.reserve(path)).exists()


def test_prepare_over_another_cases_output_is_refused_unless_forced(tmp_path):
    run = tmp_path / "run"
    assert sedflow("prepare", "settling", run).returncode == 0
    (run / "output").mkdir()
    (run / "output" / "particles.h5").write_bytes(b"records")
    res = sedflow("prepare", "cloud", run)
    assert res.returncode == 2 and "holds the output of case settling" in one_line(res) and str(run) in res.stderr
    assert json.loads((run / "metadata.json").read_text())["case"] == "settling"      # untouched
    res = sedflow("prepare", "settling", run, "--set", "coupling.end_time=0.1")       # its own case: allowed
    assert res.returncode == 0 and res.stderr == ""
    res = sedflow("prepare", "cloud", run, "--force")
    assert res.returncode == 0 and "left as they are" in res.stdout and str(run / "output") in res.stdout
    assert (run / "output" / "particles.h5").read_bytes() == b"records"
    assert json.loads((run / "metadata.json").read_text())["case"] == "cloud"


def test_a_run_folder_that_is_a_file_is_one_line(tmp_path):
    (tmp_path / "file").write_text("")
    for args in (("prepare", "cloud", tmp_path / "file"), ("run", tmp_path / "file"),
                 ("settle", tmp_path / "file" / "below")):
        res = sedflow(*args)
        assert res.returncode == 2 and f"{tmp_path / 'file'} is a file, not a folder" in one_line(res)


@pytest.mark.solvers
@ROOT_ONLY
def test_a_full_disk_ends_the_run_in_one_line_and_the_next_run_goes_on(tmp_path):
    """The cloud to 400 exchanges (checkpoints every 100) on a 2 MB disk, which fills
    half way (its records reach 3 MB): one line naming the disk and the space, the records
    readable and continuous up to the last exchange written; with the disk made larger
    the next `sedflow run` goes on from the last checkpoint and ends as the run that had
    the room (bitwise up to the checkpoint, to round-off after: test_coupled.py says why)."""
    from test_coupled import prepare
    from sedflow.coupling.supervisor import run_case
    over = dict(coupling={"end_time": 0.04}, output={"particle_interval": 1, "checkpoint_interval": 100})
    whole = prepare(tmp_path, "cloud", "whole", **over)
    run_case(whole)
    with Tmpfs(tmp_path / "disk", "2m") as disk:
        run = prepare(disk.path, "cloud", "full", **over)
        res = sedflow("run", run)
        line = one_line(res)
        assert res.returncode == 1 and f"the disk at {disk.path}" in line and "is full" in line, line
        assert "free at least" in line and f"sedflow run {run}" in line
        with h5py.File(PARTICLES.path(run)) as h5:
            written = h5[PARTICLES.exchange][:]
        assert 100 <= written.size < 401 and (np.diff(written) == 1).all() and written[0] == 0
        disk.resize("64m")
        timing = run_case(run)
        assert timing["resumed_at"] in (100, 200, 300) and timing["resumed_at"] <= written[-1]
        with h5py.File(PARTICLES.path(whole)) as a, h5py.File(PARTICLES.path(run)) as b:
            assert np.array_equal(b[PARTICLES.exchange][:], a[PARTICLES.exchange][:])
            assert b[PARTICLES.momentum_fluid].shape == a[PARTICLES.momentum_fluid].shape
            k0 = timing["resumed_at"]
            np.testing.assert_array_equal(b[PARTICLES.x][:k0 + 1], a[PARTICLES.x][:k0 + 1])
            np.testing.assert_allclose(b[PARTICLES.x][-1], a[PARTICLES.x][-1], rtol=0, atol=1e-12)
        print(f"full disk: {written.size} records written, resumed at {timing['resumed_at']}: {line}")


FAKE_WRITER = '''
import errno, os
from sedflow.coupling import record
real, calls = record.Recorder._append, [0]

def failing(self, name, rows):
    calls[0] += 1
    if calls[0] > int(os.environ["SEDFLOW_FAIL_AFTER"]):
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(self.path))
    return real(self, name, rows)
record.Recorder._append = failing
'''


@pytest.mark.solvers
def test_an_unwritable_record_ends_the_run_in_one_line_and_the_next_run_goes_on(tmp_path):
    """A fake writer (loaded into the coupling child through sitecustomize) refuses the
    records with EACCES after 2400 appends (some 16 an exchange: past exchange 100 of 400,
    checkpoints every 100): one line naming the file and the folder to make writable; the
    records up to there
    readable; the next run, writable again, goes on from its last checkpoint and ends as
    the run made in one go."""
    from test_coupled import prepare
    from sedflow.coupling.supervisor import run_case
    over = dict(coupling={"end_time": 0.04}, output={"particle_interval": 1, "checkpoint_interval": 100})
    whole = prepare(tmp_path, "cloud", "whole", **over)
    run_case(whole)
    run = prepare(tmp_path, "cloud", "refused", **over)
    (tmp_path / "site").mkdir()
    (tmp_path / "site" / "sitecustomize.py").write_text(FAKE_WRITER)
    env = {**os.environ, "PYTHONPATH": f"{tmp_path / 'site'}:{os.environ.get('PYTHONPATH', '')}",
           "SEDFLOW_FAIL_AFTER": "2400"}
    res = subprocess.run([sys.executable, "-m", "sedflow.cli", "run", str(run)], capture_output=True, text=True,
                         timeout=900, cwd=ROOT, env=env)
    line = one_line(res)
    assert res.returncode == 1 and line.startswith("sedflow: StorageError: cannot write ") and "Permission denied" in line
    assert f"make {run / 'output'} writable" in line and f"sedflow run {run}" in line, line
    with h5py.File(PARTICLES.path(run)) as h5:
        written = h5[PARTICLES.exchange][:]
    assert 100 < written.size < 400 and (np.diff(written) == 1).all()
    timing = run_case(run)
    k0 = timing["resumed_at"]
    assert k0 in (100, 200, 300) and k0 < written.size
    with h5py.File(PARTICLES.path(whole)) as a, h5py.File(PARTICLES.path(run)) as b:
        assert np.array_equal(b[PARTICLES.exchange][:], a[PARTICLES.exchange][:])
        np.testing.assert_array_equal(b[PARTICLES.x][:k0 + 11], a[PARTICLES.x][:k0 + 11])
        np.testing.assert_allclose(b[PARTICLES.x][-1], a[PARTICLES.x][-1], rtol=0, atol=1e-12)
