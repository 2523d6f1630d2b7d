"""The HTML report as a reviewer reads it: the summary first (the paper beside sedflow per
regime), one-sided targets as "≤ a" / "≥ a", reduced runs apart, figures beside their
metrics; then opened in headless chromium (skipped where chromium is not installed;
scripts/setup.sh installs it): every image loads and the summary is on the first screen."""
import json
import struct
from pathlib import Path

import pytest

from sedflow.analysis import report_browser
from sedflow.analysis.report import make_report, metric_rows, target_text

ROOT = Path(__file__).resolve().parent.parent
VALIDATION = ROOT / "docs" / "validation"
needs_chromium = pytest.mark.skipif(report_browser.chromium() is None,
                                    reason="chromium is not installed (scripts/setup.sh installs it)")


def _row(name, **m):
    return metric_rows("c", {name: {"value": 1.0, "reference": 1.1, "tolerance": 0.0, "unit": "-",
                                    "pass": False, **m}}, False)[0]


def test_targets_are_written_as_a_reader_states_them():
    assert target_text(_row("overhead_ratio", upper_limit=True)) == "≤ 1.1"
    assert target_text(_row("suspended_fraction", comparison="at least")) == "≥ 1.1"
    assert target_text(_row("speedup_two_cores")) == "≥ 1.1"              # older metrics.json
    assert target_text(_row("hf_over_dp", tolerance=0.05)) == "1.1 ± 5 %"
    assert target_text(_row("eps_bed_abs", tolerance=0.03)) == "1.1 ± 0.03"
    assert "tolerance 0" not in target_text(_row("crest_travel_dp", comparison="at least"))


@pytest.fixture(scope="module")
def committed_report(tmp_path_factory):
    """The report of the committed results (docs/validation, its figures), as publishing
    makes it."""
    out = tmp_path_factory.mktemp("report") / "report.html"
    make_report(VALIDATION, out, runs_dir=VALIDATION, figures_dir=VALIDATION / "figures")
    return out


def test_the_summary_comes_first_and_reduced_runs_are_apart(committed_report):
    html = committed_report.read_text()
    summary = html.index('id="summary"')
    assert summary < html.index("<h2>What fell short</h2>") < html.index('id="group_case1"')
    head = html[summary:html.index("<h2>What fell short</h2>")]
    for regime in ("Case 1: flat bed in motion", "Case 2: dunes", "Case 3: suspended load"):
        assert regime in head
    assert "1a 1.06×" in head and "<img" in head                       # numbers and a figure beside them
    short = html.split("<h2>What fell short</h2>")[1].split("<h2>")[0]
    assert "overhead_ratio: 1.146  against\n      ≤ 1.1" in short and "tolerance 0" not in html
    # reduced rows below their own line, in every block that has them
    assert html.count('class="reduced-head"') >= 3 and "case2b_seeded_laptop <i>(reduced)</i>" in html
    # each figure once, in the block of its metrics: Fig. 3a beside the flux rows
    flux = html.index("<h3>Sediment flux</h3>")
    assert flux < html.index('id="fig3a_flux"') < html.index("<h3>Mobile layer</h3>")
    assert html.count('id="fig3a_flux"') == 1
    assert 'src="http' not in html and "href=" not in html and "<script" not in html     # self-contained


def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


@needs_chromium
@pytest.mark.parametrize("which", ["built", "committed"])
def test_in_a_browser_every_image_loads_and_the_summary_is_on_the_first_screen(committed_report, which):
    report = committed_report if which == "built" else VALIDATION / "report.html"
    seen = report_browser.inspect(report)
    assert seen["images"] >= 10 and seen["broken"] == [], seen
    assert seen["first_h2"].startswith("Summary"), seen
    height = seen["viewport"][1]
    assert 0 <= seen["summary_top"] < height / 4, seen                # the summary opens the page
    assert seen["summary_table_bottom"] <= height, seen               # its first table fits the first screen


@needs_chromium
def test_the_browser_check_sees_a_broken_image(tmp_path):
    page = tmp_path / "broken.html"
    page.write_text('<html><body><h2>x</h2><div id="summary"><table><tr><td>a</td></tr></table></div>'
                    '<img alt="bad" src="data:image/png;base64,AAAA"></body></html>')
    seen = report_browser.inspect(page)
    assert seen["broken"] == ["bad"]


@needs_chromium
def test_a_screenshot_of_the_first_screen(committed_report, tmp_path):
    png = report_browser.screenshot(committed_report, tmp_path / "shot.png")
    assert _png_size(png) == report_browser.SCREEN
    # the committed one (scripts/publish_validation.py --report-only) is of the same screen
    assert _png_size(VALIDATION / "report_screenshot.png") == report_browser.SCREEN


def test_the_committed_report_is_of_the_committed_results():
    """docs/validation/report.html shows the committed metrics: every case folder's
    metrics.json is in it (rebuilt by scripts/publish_validation.py --report-only)."""
    html = (VALIDATION / "report.html").read_text()
    assert 'id="summary"' in html
    for f in sorted(VALIDATION.glob("*/metrics.json")):
        m = json.loads(f.read_text())
        assert f"<td>{f.parent.name}" in html, f.parent.name
        assert m
