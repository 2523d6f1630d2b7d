"""A run folder copied mid-run to another place (another machine, a cluster's scratch)
resumes there from its checkpoint and gives the uninterrupted run's records: the folder
is self-contained (no absolute path of where it was made is needed)."""
import shutil

import h5py
import numpy as np
import pytest
import test_coupled as tc

from sedflow.coupling.layout import PARTICLES
from sedflow.coupling.supervisor import run_case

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
