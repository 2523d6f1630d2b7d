"""The HTML report as a reader's browser shows it: headless chromium (Debian's `chromium`,
installed by scripts/setup.sh) opens the report, says whether every image loaded and
where the summary sits on the first screen, and takes a screenshot of that screen.

    python -m sedflow.analysis.report_browser REPORT.html [SCREENSHOT.png]

The check runs on a copy of the report with a small script appended (the report itself has
no script); `--dump-dom` returns the page after its load event with the script's answer.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

__all__ = ["CHECK_SCRIPT", "SCREEN", "chromium", "inspect", "screenshot"]

SCREEN = (1280, 900)          # a laptop's browser window: the "first screen"

CHECK_SCRIPT = """<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var broken = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); })
                   .map(function (i) { return i.alt || i.src.slice(0, 40); });
  function top(el) { return el ? el.getBoundingClientRect().top : null; }
  var s = document.getElementById('summary');
  var out = {images: imgs.length, broken: broken, viewport: [window.innerWidth, window.innerHeight],
             summary_top: top(s), summary_table_top: top(s ? s.querySelector('table') : null),
             summary_table_bottom: s && s.querySelector('table') ?
                 s.querySelector('table').getBoundingClientRect().bottom : null,
             first_h2: (document.querySelector('h2') || {}).textContent || null};
  var pre = document.createElement('pre');
  pre.id = 'sedflow-check';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>
"""


def chromium() -> str | None:
    """The chromium binary on PATH (Debian: chromium), or None."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def _run(args: list[str], timeout: float) -> subprocess.CompletedProcess:
    exe = chromium()
    if exe is None:
        raise FileNotFoundError("chromium is not installed (Debian: apt-get install chromium)")
    with tempfile.TemporaryDirectory() as profile:
        # --no-sandbox: chromium refuses to run as root otherwise (CI, the set-up machine)
        cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
               "--no-first-run", "--disable-extensions", "--disable-dev-shm-usage", f"--user-data-dir={profile}",
               f"--window-size={SCREEN[0]},{SCREEN[1]}", "--virtual-time-budget=10000", *args]
        env = {**os.environ, "HOME": profile}
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env, check=False)


def inspect(report: Path, timeout: float = 120) -> dict:
    """Open the report; return {images, broken, viewport, summary_top, summary_table_top,
    summary_table_bottom, first_h2} as the page's own script measured them."""
    html = Path(report).read_text()
    at = html.rfind("</body>")
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / "report_check.html"
        copy.write_text(html[:at] + CHECK_SCRIPT + html[at:] if at >= 0 else html + CHECK_SCRIPT)
        out = _run(["--dump-dom", copy.as_uri()], timeout)
    start = out.stdout.find('<pre id="sedflow-check">')
    if start < 0:
        raise RuntimeError(f"chromium returned no check (exit {out.returncode}): {out.stderr[-2000:]}")
    start += len('<pre id="sedflow-check">')
    text = out.stdout[start:out.stdout.find("</pre>", start)]
    return json.loads(text.replace("&quot;", '"').replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&"))


def screenshot(report: Path, png: Path, timeout: float = 120) -> Path:
    """The report's first screen (SCREEN) as a PNG."""
    png = Path(png).resolve()
    png.parent.mkdir(parents=True, exist_ok=True)
    out = _run([f"--screenshot={png}", Path(report).resolve().as_uri()], timeout)
    if not png.is_file():
        raise RuntimeError(f"chromium wrote no screenshot (exit {out.returncode}): {out.stderr[-2000:]}")
    return png


if __name__ == "__main__":
    print(json.dumps(inspect(Path(sys.argv[1]))))
    if len(sys.argv) > 2:
        print(screenshot(Path(sys.argv[1]), Path(sys.argv[2])))
