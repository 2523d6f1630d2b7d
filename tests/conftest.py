"""Test markers. `solvers`: the test runs LIGGGHTS and/or sedflowFoam (and OpenFOAM's
utilities); where they are missing it is skipped with the reason, not failed. Install
them with `bash scripts/setup.sh`.

Under CI (CI=true, as .ci/run sets and CI services do) a skipped test fails instead,
whatever skipped it (solvers or SLURM not found, not root): a CI run whose set-up
silently missed a step must not stay green."""
import ctypes.util
import os
import shutil
from pathlib import Path

import pytest


def under_ci(env=os.environ) -> bool:
    return env.get("CI", "").strip().lower() in ("true", "1", "yes")



def _missing_solvers() -> str | None:
    from sedflow.foam import PREFIX
    missing = [name for name, found in (
        ("LIGGGHTS (liggghts)", shutil.which("liggghts")),
        ("libliggghts.so", ctypes.util.find_library("liggghts")),
        ("OpenFOAM (blockMesh)", shutil.which("blockMesh")),
        ("sedflowFoam", (PREFIX / "bin" / "sedflowFoam").exists()),
    ) if not found]
    return ", ".join(missing) + " not found (bash scripts/setup.sh installs them)" if missing else None


def pytest_configure(config):
    config.addinivalue_line("markers", "solvers: runs LIGGGHTS and/or OpenFOAM (skipped where they are missing)")


def pytest_collection_modifyitems(config, items):
    reason = _missing_solvers()
    if reason:
        skip = pytest.mark.skip(reason=reason)
        for item in items:
            if "solvers" in item.keywords:
                item.add_marker(skip)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.skipped and under_ci():
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = f"skipped under CI (CI={os.environ['CI']}), which must run every test: {reason}"


@pytest.fixture
def drawn(monkeypatch):
    """What each figure saved through analysis.figures.save shows: per axes its x and y
    labels and the number of data points drawn (lines, markers, patches, images)."""
    from sedflow.analysis import figures, figures_transport
    seen = {}
    real = figures.save

    def spy(fig, out_dir, name):
        seen[name] = [{"xlabel": ax.get_xlabel(), "ylabel": ax.get_ylabel(),
                       "points": sum(len(line.get_xdata()) for line in ax.lines)
                       + sum(len(c.get_offsets()) for c in ax.collections) + len(ax.patches) + len(ax.images)}
                      for ax in fig.axes if ax.get_label() != "<colorbar>"]
        return real(fig, out_dir, name)
    monkeypatch.setattr(figures, "save", spy)
    monkeypatch.setattr(figures_transport, "save", spy)
    return seen


@pytest.fixture
def workflow_copy(tmp_path):
    """tmp_path holding a copy of the project's workflow (Snakefile, workflow/, config/),
    for a Snakemake run whose runs/ and results/ stay out of the checkout."""
    root = Path(__file__).resolve().parent.parent
    for item in ("Snakefile", "workflow", "config"):
        src = root / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, tmp_path / item)
    return tmp_path
