"""A run folder copied mid-run to another place (another machine, a cluster's scratch)
resumes there from its checkpoint and gives the uninterrupted run's records: the folder
is self-contained (no absolute path of where it was made is needed)."""
import shutil

import h5py
import numpy as np
import pytest
import test_coupled as tc

from sedflow.config import load_case
from sedflow.coupling.layout import PARTICLES
from sedflow.coupling.supervisor import run_case
from sedflow.settle import settle

pytestmark = pytest.mark.solvers


def test_a_run_folder_copied_elsewhere_resumes_as_the_uninterrupted_run(tmp_path):
    over = dict(fluid={"mean_velocity": 0.02}, coupling={"end_time": 0.03},
                output={"particle_interval": 1, "checkpoint_interval": 100})
    whole = tc.prepare(tmp_path, "cloud", "whole", **over)
    run_case(whole)
    here = tc.prepare(tmp_path, "cloud", "here", **{**over, "coupling": {"end_time": 0.02}})
    run_case(here)                                      # checkpoints at 100 and 200 (its end)
    there = tmp_path / "elsewhere" / "deeper" / "run"
    shutil.copytree(here, there, symlinks=True)
    shutil.rmtree(here)                                 # nothing of the old place is left to read
    case = there / "case.yaml"
    case.write_text(case.read_text().replace("end_time: 0.02", "end_time: 0.03"))
    assert run_case(there)["resumed_at"] == 200
    with h5py.File(PARTICLES.path(whole)) as a, h5py.File(PARTICLES.path(there)) as b:
        assert b[PARTICLES.x].shape == a[PARTICLES.x].shape
        # bitwise for the exchanges after the resume (the uninterrupted run's own steps),
        # then LIGGGHTS' rebuilt neighbour lists leave round-off (test_coupled's 1e-12 m
        # nudge bounds it)
        np.testing.assert_array_equal(b[PARTICLES.x][:211], a[PARTICLES.x][:211])
        np.testing.assert_array_equal(b[PARTICLES.v][:211], a[PARTICLES.v][:211])
        assert np.abs(b[PARTICLES.x][-1] - a[PARTICLES.x][-1]).max() < 1e-12


def test_a_kept_run_continues_elsewhere_with_its_bed_record(tmp_path):
    """`sedflow keep` copies what continues a stopped run (its latest checkpoint, the bed
    and fluid records, not particles.h5); a run folder rendered elsewhere takes it in
    (`sedflow run --from-kept`, `adopt`) and goes on, its bed record the uninterrupted
    run's; a run folder of another setup refuses it."""
    from sedflow.coupling.exchange import SolverError
    from sedflow.coupling.keep import adopt, keep
    from sedflow.coupling.layout import BED, FLUID
    over = dict(coupling={"end_time": 0.03},
                output={"particle_interval": 50, "bed_interval": 10, "checkpoint_interval": 100})
    whole = tc.prepare(tmp_path, "case1a_smoke", "whole", **over)
    settle(whole)
    run_case(whole)
    # stopped at exchange 400, a checkpoint of the uninterrupted run too (a checkpoint moves
    # the grains by the neighbour order's round-off: checkpoint.py)
    here = tc.prepare(tmp_path, "case1a_smoke", "here", **{**over, "coupling": {"end_time": 0.0172}})
    for name in ("bed.data", "bed.json"):             # the same settled bed
        shutil.copy2(whole / "dem" / name, here / "dem" / name)
    run_case(here)
    kept = keep(here, tmp_path / "kept")
    k, n = kept["exchange"], load_case(whole / "case.yaml").n_exchanges     # 400 of 698
    assert k == load_case(here / "case.yaml").n_exchanges and 0 < kept["bytes"] < 0.5 * sum(
        f.stat().st_size for f in here.rglob("*") if f.is_file())
    shutil.rmtree(here)                                # nothing of the first place is left
    # another machine: the run folder rendered from the catalogue entry (end time 0.03 s),
    # not settled, then the kept checkpoint taken in
    with pytest.raises(SolverError, match="another setup"):
        adopt(tmp_path / "kept", tc.prepare(tmp_path, "case1a_smoke", "other", **over, contact={"friction": 0.3}))
    there = tc.prepare(tmp_path / "elsewhere", "case1a_smoke", "run", **over)
    assert adopt(tmp_path / "kept", there) == k
    assert not PARTICLES.path(there).exists() and not (there / "output" / "timing.json").exists()
    assert run_case(there)["resumed_at"] == k
    assert adopt(tmp_path / "kept", there) is None         # the run folder is further now
    near = k // 10 + 3          # the bed records to 20 exchanges past the resume
    with h5py.File(BED.path(whole)) as a, h5py.File(BED.path(there)) as b:
        assert b[BED.time].shape == a[BED.time].shape == (n // 10 + 1,)
        for name in (BED.time, BED.h, BED.q, BED.sums):
            np.testing.assert_array_equal(b[name][:near], a[name][:near])
            np.testing.assert_allclose(b[name][:], a[name][:], rtol=1e-9, atol=1e-12)
    with h5py.File(FLUID.path(whole)) as a, h5py.File(FLUID.path(there)) as b:
        np.testing.assert_array_equal(b[FLUID.Ux][:near], a[FLUID.Ux][:near])
    with h5py.File(PARTICLES.path(there)) as b:         # the grains' record starts at the checkpoint
        assert list(b[PARTICLES.exchange][:]) == list(range(50 * (k // 50 + 1), n + 1, 50))
