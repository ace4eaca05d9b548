"""The HTML view in headless Chromium: no console errors, and a picture that is not blank."""

import html as html_module
import json
import re
import shutil
import subprocess

import numpy as np
import pytest
from test_html import demo_view

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--window-size=1000,800", "--virtual-time-budget=10000"]


@pytest.fixture(scope="module")
def chromium():
    """The Chromium on the PATH (installs nothing): these tests fail in one line saying how to get it."""
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        pytest.fail("these tests need Chromium on the PATH: apt-get install chromium (.ci/run installs it)",
                    pytrace=False)
    return found


RECORDER = """<script>
window.__errors = [];
const __error = console.error;
console.error = function (...args) { window.__errors.push(args.join(" ")); __error.apply(console, args); };
window.addEventListener("error", e => window.__errors.push(e.message || ("failed to load " + (e.target.src || e.target.href))), true);
window.addEventListener("unhandledrejection", e => window.__errors.push(String(e.reason)));
</script>"""
REPORT = """<script>setTimeout(() => document.body.setAttribute("data-errors", JSON.stringify(window.__errors)), 3000);</script>"""


def run_chromium(chromium, page, tmp_path, *extra):
    return subprocess.run([chromium, *FLAGS, f"--user-data-dir={tmp_path / 'profile'}", *extra, page.as_uri()],
                          capture_output=True, text=True, timeout=120)


def console_errors(chromium, page, tmp_path):
    """Errors the page raised or logged with console.error, read back from the rendered DOM."""
    html = page.read_text()
    probe = tmp_path / f"probe-{page.name}"
    probe.write_text(html.replace("<head>", "<head>" + RECORDER, 1).replace("</body>", REPORT + "</body>", 1))
    dom = run_chromium(chromium, probe, tmp_path, "--dump-dom").stdout
    found = re.search(r'data-errors="([^"]*)"', dom)
    assert found, "the page never reported back"
    return json.loads(html_module.unescape(found.group(1)))


def test_view_renders_without_console_errors(chromium, tmp_path):
    import matplotlib.image

    _, _, _, page = demo_view(tmp_path)
    assert console_errors(chromium, page, tmp_path) == []
    shot = tmp_path / "shot.png"
    run_chromium(chromium, page, tmp_path, f"--screenshot={shot}")
    image = matplotlib.image.imread(shot)[..., :3]
    drawn = np.mean(np.abs(image - 1.0).sum(axis=-1) > 0.1)
    assert drawn > 0.2


def test_console_errors_are_caught(chromium, tmp_path):
    page = tmp_path / "bad.html"
    page.write_text("<html><head></head><body><script>console.error('boom'); undefinedCall();</script></body></html>")
    errors = console_errors(chromium, page, tmp_path)
    assert errors[0] == "boom" and "undefinedCall" in errors[1] and len(errors) == 2


def path_pixels(shot) -> int:
    """Pixels within a small distance of the path colour."""
    import matplotlib.image

    from pierguard.viz.html import PATH_COLOUR

    image = matplotlib.image.imread(shot)[..., :3]
    target = np.array([int(PATH_COLOUR[i:i + 2], 16) for i in (1, 3, 5)]) / 255.0
    return int(np.count_nonzero(np.abs(image - target).max(axis=-1) < 0.12))


def test_the_path_shows_from_the_default_camera(chromium, tmp_path):
    from test_html import demo_view

    from pierguard.viz.html import scene_figure, write_html

    grid, result, region, page = demo_view(tmp_path)
    shot = tmp_path / "with.png"
    run_chromium(chromium, page, tmp_path, f"--screenshot={shot}")
    bare = write_html(scene_figure(grid, region=region, trees=result.trees), tmp_path / "bare.html")
    run_chromium(chromium, bare, tmp_path, f"--screenshot={tmp_path / 'without.png'}")
    # Without the path nothing is drawn in its colour; with it, its whole length shows, piles notwithstanding.
    assert path_pixels(tmp_path / "without.png") < 50
    assert path_pixels(shot) > 1500
