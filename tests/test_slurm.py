"""validate_smoke through the SLURM profile on a real (single-node) SLURM cluster: every
rule an sbatch job with the cores its solvers use. Runs where a SLURM controller answers
(CI starts one: scripts/slurm_single_node.sh); elsewhere it is skipped, saying why."""
import json
import os
import re
import subprocess
import sys
import time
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
def test_smoke_through_the_slurm_profile(workflow_copy):
    tmp_path = workflow_copy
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


@pytest.mark.skipif(not slurm_up(), reason="no SLURM controller here (CI starts one: scripts/slurm_single_node.sh)")
def test_a_run_longer_than_its_job_is_chained_over_jobs_by_the_profile(workflow_copy):
    """The cloud for 0.9 s (9000 exchanges) through the SLURM profile with 1-minute jobs:
    each `sedflow run` stops ahead of its job's limit with a checkpoint (exit 75), the
    profile's retries submit the next job, which goes on from it. How many exchanges fit
    in a job depends on the machine (CI's ran all 9000 in one minute), so the same run is
    first made in one go outside SLURM and timed, and the stop margin is set so that each
    job works about a quarter of that: 2-5 jobs on any machine (here, idle: one go 45 s, a
    third of it per job gave 2). The records are those
    of the one-go run: bitwise to 10 exchanges past the first stop, then to round-off grown
    by the collisions (a restart rebuilds LIGGGHTS' neighbour lists, and puts a grain that
    left the periodic box back at once: measured 1.4e-7 m over 2000 exchanges, grains
    0.5 mm), held within 1e-6 m for 2000 exchanges past the first stop; further on the
    colliding cloud amplifies round-off, and the records are held to the same exchanges."""
    import h5py
    import numpy as np
    import yaml
    tmp_path = workflow_copy
    from sedflow.case import render
    from sedflow.config import load_case
    from sedflow.coupling.layout import PARTICLES
    from sedflow.coupling.supervisor import run_case
    from sedflow.foam import run_utility
    whole = tmp_path / "whole"
    render(load_case(ROOT / "config" / "cases.yaml", "cloud",
                     {"coupling": {"end_time": 0.9}, "output": {"checkpoint_interval": 1000}}), whole)
    run_utility(["blockMesh"], whole / "fluid", "log.blockMesh")
    start = time.monotonic()
    run_case(whole)
    one_go = time.monotonic() - start
    # a job's working time is what squeue says is left when `sedflow run` starts (the
    # minute less ~5 s of job and Snakemake startup) less the margin: here a quarter of the
    # one-go run, 8 to 40 s
    margin = 50 - min(40.0, max(8.0, one_go / 4))
    over = {"coupling.end_time": 0.9, "output.checkpoint_interval": 1000}
    wf = tmp_path / "workflow" / "config.yaml"
    settings = yaml.safe_load(wf.read_text())
    settings["overrides"]["paper"] = {"cloud": over}        # the profile's scale
    wf.write_text(yaml.safe_dump(settings))
    snakemake = Path(sys.executable).with_name("snakemake")
    env = {**os.environ, "SBATCH_PARTITION": "compute", "SEDFLOW_STOP_MARGIN": f"{margin:.0f}"}
    res = subprocess.run([str(snakemake), "--profile", "workflow/profiles/slurm", "runs/cloud/output/timing.json",
                          "--set-resources", "couple:runtime=1", "--slurm-status-command", "squeue",
                          "--slurm-keep-successful-logs"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=2400, env=env)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    jobs = sorted((tmp_path / ".snakemake" / "slurm_logs" / "rule_couple").glob("*/*.log"))
    stopped = [j for j in jobs if "RunStopped: stopped at exchange" in j.read_text(errors="replace")]
    print(f"one go {one_go:.0f} s, stop margin {margin:.0f} s: {len(jobs)} couple jobs, "
          f"{len(stopped)} stopped ahead of their limit")
    assert len(jobs) >= 2 and len(stopped) == len(jobs) - 1, [j.read_text()[-500:] for j in jobs]
    first = min(int(re.search(r"stopped at exchange (\d+)", j.read_text(errors="replace")).group(1)) for j in stopped)
    box = np.array(load_case(whole / "case.yaml").domain.size)
    with h5py.File(PARTICLES.path(whole)) as a, h5py.File(PARTICLES.path(tmp_path / "runs" / "cloud")) as b:
        assert np.array_equal(a[PARTICLES.exchange][:], b[PARTICLES.exchange][:])
        same = sorted(k for k in a if isinstance(a[k], h5py.Dataset) and np.array_equal(a[k][()], b[k][()]))
        # a grain that left the periodic box is put back at the next neighbour-list build,
        # which a restart makes at once: x may differ by the box, and by round-off after
        d = b[PARTICLES.x][:] - a[PARTICLES.x][:]
        wrapped = d - box * np.round(d / box)
        print(f"chained over {len(jobs)} jobs against one go: bitwise equal {same}; largest x difference "
              f"{np.abs(d).max():.3g} m, {np.abs(wrapped).max():.3g} m but for whole boxes")
        early = a[PARTICLES.exchange][:] <= first + 10
        assert early.sum() > 1 and not wrapped[early].any()
        np.testing.assert_array_equal(b[PARTICLES.v][:][early], a[PARTICLES.v][:][early])
        near = a[PARTICLES.exchange][:] <= first + 2000
        np.testing.assert_allclose(wrapped[near], 0, rtol=0, atol=1e-6)
