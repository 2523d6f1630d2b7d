"""What validate_all tells a user between and during jobs: every job's Snakemake `message`
names its case and what it makes, and a coupled run prints its simulated time and ETA
(the full pipeline's output is checked in tests/test_pipeline.py)."""
import re
import subprocess
import sys
from pathlib import Path

from sedflow.coupling.loop import Progress


def test_every_job_of_the_smoke_pipeline_says_which_case_and_what(workflow_copy):
    tmp_path = workflow_copy
    snakemake = Path(sys.executable).with_name("snakemake")
    res = subprocess.run([str(snakemake), "--profile", "workflow/profiles/laptop", "-n", "validate_smoke"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=300, check=False)
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-3000:]
    jobs = re.findall(r"^Job \d+: (.*)$", out, flags=re.MULTILINE)
    for what in ("prepare", "settle", "mesh", "coupled run", "metrics of a flat bed"):
        assert any(j.startswith(f"[case1a_smoke] {what}") for j in jobs), (what, jobs)
    assert any("ETA" in j and "runs/case1a_smoke/couple.log" in j for j in jobs), jobs
    assert any(j.startswith("[report]") for j in jobs), jobs


def test_a_coupled_run_prints_its_time_and_eta(capsys):
    p = Progress("case1x", 3.0, 1e9)
    p.update(0.0, 0, 100)
    p.update(1.5, 50, 100, force=True)
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert re.match(r"\[case1x\] t = 1\.5000/3 s  exchange 50/100 .* ETA (\d+|inf) s$", line), line
