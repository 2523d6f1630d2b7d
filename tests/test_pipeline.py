"""CI smoke: a tiny Case 1 through the whole Snakemake pipeline to the HTML report
(settle in LIGGGHTS -> mesh -> coupled run -> metrics -> figures -> report)."""
import json
import re
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from sedflow.bed import FROZEN
from sedflow.coupling.layout import PARTICLES

pytestmark = pytest.mark.solvers


def test_smoke_case_through_snakemake(workflow_copy):
    tmp_path = workflow_copy
    snakemake = Path(sys.executable).with_name("snakemake")
    res = subprocess.run([str(snakemake), "--profile", "workflow/profiles/laptop", "validate_smoke"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    # what the user sees between and during jobs: the case and step, the run's time and ETA
    out = res.stdout + res.stderr
    assert "[case1a_smoke] coupled run" in out and "[case1a_smoke] settle" in out
    assert re.search(r"^\[case1a_smoke\] t = [\d.]+/[\d.]+ s  exchange \d+/\d+ .* ETA ", out, flags=re.M), out[-3000:]
    run = tmp_path / "runs" / "case1a_smoke"
    bed = json.loads((run / "dem" / "bed.json").read_text())
    assert bed["grains"] == 560 and bed["frozen"] > 50
    metrics = json.loads((tmp_path / "results" / "case1a_smoke" / "metrics.json").read_text())
    for name in ("phi_pois", "qp_over_qviscD", "hm_over_dp", "eps_bed_abs", "hf_over_dp"):
        assert set(metrics[name]) >= {"value", "reference", "tolerance", "unit", "pass"}
    # Re_bulk is what meanVelocityForce holds: it must be the configured one
    assert abs(metrics["re_bulk"]["value"] / 375 - 1) < 0.02
    html = (tmp_path / "results" / "smoke_report.html").read_text()
    assert "qp_over_qviscD" in html and "data:image/png;base64" in html
    with h5py.File(PARTICLES.path(run)) as h5:
        fluid, grains = h5[PARTICLES.momentum_fluid][1:], h5[PARTICLES.momentum_particles][1:]
        assert (h5[PARTICLES.type][:] == FROZEN).sum() == bed["frozen"]
    np.testing.assert_allclose(fluid, -grains, rtol=0, atol=1e-12 * np.abs(grains).max())
    # what ParaView opens: particle snapshots (VTK) and the OpenFOAM case
    import meshio
    snaps = sorted((run / "output" / "vtk").glob("particles_*.vtu"))
    assert len(snaps) >= 3 and (run / "output" / "vtk" / "particles.pvd").exists()
    mesh = meshio.read(snaps[-1])
    assert mesh.points.shape == (560, 3) and mesh.point_data["velocity"].shape == (560, 3)
    fluid_vtk = meshio.read(sorted((run / "output" / "vtk").glob("fluid_*.vtu"))[-1])
    assert fluid_vtk.cells[0].data.shape == (4 * 50 * 2, 8)
    eps = fluid_vtk.cell_data["eps_s"][0]
    assert 0.3 < eps.max() < 1.0 and (eps >= -1e-12).all()     # the bed is there
    assert (run / "fluid" / "fluid.foam").exists()
    times = [float(d.name) for d in (run / "fluid").iterdir() if d.name.replace(".", "").isdigit()]
    assert max(times) > 0.029      # the fluid's last state, written at stop
