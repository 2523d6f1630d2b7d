"""Checkpoints that prove themselves (issue 35), on the real Checkpoint with stand-in
solvers (tests/fakes.py): a damaged latest checkpoint (flipped bytes of the same size, a
truncated or missing file, a manifest of another case's checkpoint) is passed over for
the newest intact one, in one line; where none is intact the resume stops in one line
and nothing is deleted; a save that dies half way leaves the previous one current."""
import json
import os

import pytest

from fakes import case
from sedflow.coupling import checkpoint as checkpoint_module
from sedflow.coupling.checkpoint import Checkpoint, NoIntactCheckpoint
from sedflow.coupling.exchange import SolverError
from test_coupler_books import Run


def checkpoints(folder, at=(2, 4), seed=1, **coupling):
    """A fake run of 4 exchanges checkpointed at `at` (keep 2) into `folder`."""
    cfg = case(fluid_drag="explicit", **coupling)
    run = Run(cfg)
    run.dem.x += seed * 1e-6                       # another case: other grains
    ckpt = Checkpoint(folder, setup=f"setup-{seed}")
    for k in range(1, max(at) + 1):
        run.exchange()
        if k in at:
            ckpt.save(k, run.x.flow.time, run.dem, run.coupler, {"rows": k}, run.x.pending)
    return ckpt


def flip(path, offset=None):
    """One byte changed, the size kept."""
    data = bytearray(path.read_bytes())
    i = len(data) // 2 if offset is None else offset
    data[i] ^= 0xFF
    path.write_bytes(bytes(data))


def snapshot(folder):
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None) for p in folder.rglob("*")}


def resumed_at(ckpt):
    """choose() and load() as a resume does them: (exchange resumed, lines said)."""
    said = []
    assert ckpt.choose(say=said.append)
    return ckpt.load()["meta"]["k"], said


def test_an_intact_latest_is_resumed_silently(tmp_path):
    ckpt = checkpoints(tmp_path / "ck")
    manifest = json.loads((ckpt.latest / "manifest.json").read_text())
    assert set(manifest["sha256"]) == {"dem.restart", "state.npz"} and manifest["k"] == 4
    assert resumed_at(ckpt) == (4, [])


DAMAGE = {
    "flipped bytes in state.npz": (lambda d: flip(d / "state.npz"), "state.npz does not match its checksum"),
    "flipped bytes in dem.restart": (lambda d: flip(d / "dem.restart", 200), "dem.restart does not match its checksum"),
    "truncated state.npz": (lambda d: os.truncate(d / "state.npz", 100), "state.npz has 100 bytes"),
    "missing dem.restart": (lambda d: (d / "dem.restart").unlink(), "dem.restart is missing"),
    "missing manifest": (lambda d: (d / "manifest.json").unlink(), "manifest.json is missing"),
    "manifest not JSON": (lambda d: (d / "manifest.json").write_text('{"k": 4, "fi'), "not a checkpoint's manifest"),
}


@pytest.mark.parametrize("fault", DAMAGE)
def test_a_damaged_latest_is_passed_over_for_the_one_before(tmp_path, fault):
    ckpt = checkpoints(tmp_path / "ck")
    damage, reason = DAMAGE[fault]
    damage(tmp_path / "ck" / "k4")
    k, said = resumed_at(Checkpoint(tmp_path / "ck", setup="setup-1"))
    assert k == 2
    assert len(said) == 1 and "\n" not in said[0] and reason in said[0] and "exchange 2" in said[0], said
    assert os.readlink(ckpt.latest) == "k2" and (tmp_path / "ck" / "k4").is_dir()   # kept, not deleted


def test_a_manifest_of_another_cases_checkpoint_is_not_taken_for_it(tmp_path):
    checkpoints(tmp_path / "ck")
    other = checkpoints(tmp_path / "other", seed=2)
    (tmp_path / "ck" / "k4" / "manifest.json").write_bytes((other.latest / "manifest.json").read_bytes())
    k, said = resumed_at(Checkpoint(tmp_path / "ck", setup="setup-1"))
    assert k == 2 and len(said) == 1 and "does not match its checksum" in said[0]
    # a manifest of another exchange's checkpoint of the same run
    (tmp_path / "ck" / "k4" / "manifest.json").write_bytes((tmp_path / "ck" / "k2" / "manifest.json").read_bytes())
    k, said = resumed_at(Checkpoint(tmp_path / "ck", setup="setup-1"))
    assert k == 2 and "manifest is of exchange 2" in said[0]


def test_where_none_is_intact_the_resume_stops_in_one_line_and_deletes_nothing(tmp_path):
    checkpoints(tmp_path / "ck")
    flip(tmp_path / "ck" / "k4" / "state.npz")
    os.truncate(tmp_path / "ck" / "k2" / "dem.restart", 10)
    before = snapshot(tmp_path / "ck")
    with pytest.raises(NoIntactCheckpoint) as err:
        Checkpoint(tmp_path / "ck").choose(say=pytest.fail)
    msg = str(err.value)
    assert "\n" not in msg and "exchange 4: state.npz" in msg and "exchange 2: dem.restart" in msg
    assert "nothing was deleted" in msg and "--fresh" in msg and str(tmp_path / "ck") in msg
    assert snapshot(tmp_path / "ck") == before


def test_load_refuses_a_damaged_latest_it_was_not_told_is_intact(tmp_path):
    ckpt = checkpoints(tmp_path / "ck")
    flip(ckpt.latest / "state.npz")
    with pytest.raises(SolverError, match="damaged .state.npz does not match its checksum"):
        Checkpoint(tmp_path / "ck").load()


def test_a_checkpoint_from_before_checksums_is_checked_by_size_and_crc(tmp_path):
    ckpt = checkpoints(tmp_path / "ck")
    for d in ("k2", "k4"):                          # the manifests such runs wrote: sizes only
        m = json.loads((tmp_path / "ck" / d / "manifest.json").read_text())
        del m["sha256"]
        (tmp_path / "ck" / d / "manifest.json").write_text(json.dumps(m))
    assert resumed_at(Checkpoint(tmp_path / "ck"))[0] == 4
    flip(ckpt.latest / "state.npz")                 # BadZipFile: Bad CRC-32 in the tester's run
    k, said = resumed_at(Checkpoint(tmp_path / "ck"))
    assert k == 2 and "state.npz is damaged" in said[0]


def test_a_save_that_dies_half_way_leaves_the_previous_checkpoint_current(tmp_path, monkeypatch):
    ckpt = checkpoints(tmp_path / "ck", at=(2,))
    run = Run(case(fluid_drag="explicit"))
    run.exchange()

    def full_disk(*a, **kw):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(checkpoint_module.np, "savez", full_disk)
    with pytest.raises(OSError):
        ckpt.save(3, 0.0, run.dem, run.coupler, {"rows": 3})
    assert os.readlink(ckpt.latest) == "k2" and (tmp_path / "ck" / "k3.tmp").is_dir()
    assert resumed_at(Checkpoint(tmp_path / "ck")) == (2, [])


def test_each_file_is_on_the_disk_before_the_rename_that_makes_it_current(tmp_path, monkeypatch):
    events = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(checkpoint_module.os, "fsync",
                        lambda fd: (events.append(("fsync", os.readlink(f"/proc/self/fd/{fd}"))), real_fsync(fd)))
    monkeypatch.setattr(checkpoint_module.os, "replace",
                        lambda a, b: (events.append(("replace", str(a))), real_replace(a, b)))
    checkpoints(tmp_path / "ck", at=(2,))
    tmp = str(tmp_path / "ck" / "k2.tmp")
    renamed = events.index(("replace", tmp))
    synced = {path for what, path in events[:renamed] if what == "fsync"}
    assert {f"{tmp}/dem.restart", f"{tmp}/state.npz", f"{tmp}/manifest.json", tmp} <= synced
    assert ("fsync", str(tmp_path / "ck")) in events[renamed:]      # the rename itself, then the link


def test_the_fluid_fields_of_a_checkpoint_are_part_of_it(tmp_path):
    """A checkpoint whose OpenFOAM time folder is gone cannot be resumed: the one before is."""
    fluid = tmp_path / "fluid"
    cfg = case(fluid_drag="explicit")
    run = Run(cfg)
    ckpt = Checkpoint(tmp_path / "ck", fluid=fluid)
    for k in (1, 2):
        run.exchange()
        (fluid / f"0.00{k}").mkdir(parents=True)
        (fluid / f"0.00{k}" / "U").write_text("fields")
        ckpt.save(k, k * 1e-3, run.dem, run.coupler, {"rows": k})
    (fluid / "0.002" / "U").unlink()
    (fluid / "0.002").rmdir()
    k, said = resumed_at(Checkpoint(tmp_path / "ck", fluid=fluid))
    assert k == 1 and "OpenFOAM's fields of t = 0.002 s are gone" in said[0]


def test_a_setting_added_later_at_its_default_keeps_an_older_runs_fingerprint(tmp_path):
    """A run kept before fluid.les_model (or particles.placement.settle_quantile) existed
    (its case.yaml lacks the key) continues under today's rendering of the same entry
    (which writes les_model: kEqn, settle_quantile: 1.0); a run that sets another value is
    another setup."""
    import yaml

    from sedflow.coupling.checkpoint import ADDED_SETTINGS, setup_fingerprint
    today = {"fluid": {"nu": 1e-6, "les_model": "kEqn"}, "coupling": {"end_time": 1.0},
             "particles": {"placement": {"kind": "bed", "settle_quantile": 1.0}}}
    older = {"fluid": {"nu": 1e-6}, "coupling": {"end_time": 2.0}, "particles": {"placement": {"kind": "bed"}}}
    other = {"fluid": {"nu": 1e-6, "les_model": "WALE"}, "coupling": {"end_time": 1.0}}
    rattlers = {**today, "particles": {"placement": {"kind": "bed", "settle_quantile": 0.999}}}
    prints = {}
    for name, content in (("today", today), ("older", older), ("other", other), ("rattlers", rattlers)):
        (tmp_path / name).mkdir()
        (tmp_path / name / "case.yaml").write_text(yaml.safe_dump(content))
        prints[name] = setup_fingerprint(tmp_path / name)
    from sedflow.config import schema
    for (section, key), default in ADDED_SETTINGS.items():       # the schema's own defaults
        model = {"fluid": schema.Fluid, "particles.placement": schema.Placement}[section]
        assert model.model_fields[key].default == default
    assert prints["today"] == prints["older"]
    assert prints["other"] != prints["older"] != prints["rattlers"]

