"""The suite cannot pass by accident (issue 35): under CI a skipped test fails the run,
here a `solvers` test skipped as on a machine without them, and any other skip."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

SUITE = '''
import pytest

@pytest.mark.solvers
@pytest.mark.skip(reason="LIGGGHTS (liggghts) not found (bash scripts/setup.sh installs them)")
def test_needs_the_solvers():
    pass

@pytest.mark.skipif(True, reason="no SLURM controller here")
def test_needs_slurm():
    pass

def test_pure_python():
    assert 1 + 1 == 2
'''


def pytest_in(folder, ci):
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    if ci is not None:
        env["CI"] = ci
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-rfEs", str(folder)],
                          capture_output=True, text=True, env=env, cwd=folder, timeout=300)


def test_a_skip_fails_under_ci_and_only_there(tmp_path):
    shutil.copy(HERE / "conftest.py", tmp_path / "conftest.py")
    (tmp_path / "test_sample.py").write_text(SUITE)
    res = pytest_in(tmp_path, None)
    assert res.returncode == 0 and "1 passed, 2 skipped" in res.stdout, res.stdout
    for ci in ("true", "1"):
        res = pytest_in(tmp_path, ci)
        assert res.returncode == 1 and "1 passed, 2 errors" in res.stdout, res.stdout    # failed at set-up
        assert "skipped under CI" in res.stdout and "LIGGGHTS (liggghts) not found" in res.stdout
        assert "no SLURM controller here" in res.stdout
    assert pytest_in(tmp_path, "false").returncode == 0
