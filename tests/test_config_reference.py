"""config/README.md lists every key of a catalogue entry from the schema itself
(scripts/config_reference.py): a key added, removed or redescribed in
sedflow/config/schema.py without regenerating the page fails here."""
import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
spec = importlib.util.spec_from_file_location("config_reference", ROOT / "scripts" / "config_reference.py")
ref = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ref)


def test_the_key_reference_is_the_schema():
    page = (ROOT / "config" / "README.md").read_text()
    assert ref.rendered(page) == page, "config/README.md is stale: run `python scripts/config_reference.py`"


def test_every_section_and_its_keys_are_listed():
    keys = [k for k, *_ in ref.rows()]
    for key in ("domain.size", "fluid.nu", "particles.placement.bed_shape.height", "coupling.scheme",
                "coupling.averaging.weights", "output.progress_interval"):
        assert key in keys
    table = ref.table()
    assert "| `coupling.order` | `sequential` \\| `pipelined` | `'sequential'` |" in table
    assert "| `fluid.timestep` | float or `auto` |" in table
