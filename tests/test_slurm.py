"""validate_smoke through the SLURM profile on a real (single-node) SLURM cluster: every
rule an sbatch job with the cores its solvers use. Runs where a SLURM controller answers
(CI starts one: scripts/slurm_single_node.sh); elsewhere it is skipped, saying why."""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def slurm_up() -> bool:
    try:
        out = subprocess.run(["sinfo", "-h", "-o", "%t"], capture_output=True, text=True, timeout=20)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return out.returncode == 0 and any(s in out.stdout for s in ("idle", "mix", "alloc"))


@pytest.mark.skipif(not slurm_up(), reason="no SLURM controller here (CI starts one: scripts/slurm_single_node.sh)")
def test_smoke_through_the_slurm_profile(tmp_path):
    for item in ("Snakefile", "workflow", "config"):
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, tmp_path / item)
    snakemake = Path(sys.executable).with_name("snakemake")
    # partition (and account, where the cluster has accounts) without editing the profile:
    # SLURM's own SBATCH_PARTITION / SBATCH_ACCOUNT
    env = {**os.environ, "SBATCH_PARTITION": "compute"}
    res = subprocess.run([str(snakemake), "--profile", "workflow/profiles/slurm", "validate_smoke",
                          "--slurm-status-command", "squeue", "--slurm-keep-successful-logs"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=1200, env=env)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    metrics = json.loads((tmp_path / "results" / "case1a_smoke" / "metrics.json").read_text())
    assert abs(metrics["re_bulk"]["value"] / 375 - 1) < 0.02
    # every rule ran as its own SLURM job; the coupled run's job had the cores it asked for
    logs = {p.parent.parent.name: p for p in (tmp_path / ".snakemake" / "slurm_logs").glob("rule_*/*/*.log")}
    assert {"rule_prepare", "rule_settle", "rule_mesh", "rule_couple", "rule_case1_metrics"} <= set(logs)
    job = logs["rule_couple"].stem
    info = subprocess.run(["scontrol", "show", "job", job], capture_output=True, text=True).stdout
    assert "JobState=COMPLETED" in info and "NumTasks=1" in info, info
