"""`rpsgen report` opened in a real browser: headless Chromium loads the page with no console
errors and takes a screenshot that is not blank, and the numbers the page shows are the ones
its data attributes carry (which the Rust tests compare with `rpsgen solve`'s CSV)."""

import os
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from PIL import Image

REPO = Path(__file__).resolve().parents[2]


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    pytest.fail("headless Chromium is needed (Debian's `chromium` package; .ci/run installs it)", pytrace=False)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    rpsgen = os.environ.get("RPSGEN", str(REPO / "target" / "release" / "rpsgen"))
    out = tmp_path_factory.mktemp("report") / "report.html"
    subprocess.run([rpsgen, "report", "--paper", "--out", str(out)], check=True)
    return out


def test_report_loads_in_chromium_without_console_errors(report, tmp_path):
    shot = tmp_path / "report.png"
    run = subprocess.run(
        [chromium(), "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
         "--enable-logging=stderr", "--v=0", "--window-size=1100,5000",
         f"--screenshot={shot}", report.as_uri()],
        capture_output=True, text=True, timeout=180)
    assert run.returncode == 0, run.stderr
    # Page errors and console messages of the page are logged as CONSOLE(...) lines.
    console = [line for line in run.stderr.splitlines() if "CONSOLE" in line or "Uncaught" in line]
    assert console == [], "\n".join(console)
    img = Image.open(shot).convert("RGB")
    assert img.size == (1100, 5000)
    colours = img.getcolors(maxcolors=1 << 20)
    assert colours is not None and len(colours) > 50, "the screenshot is blank or nearly so"
    white = max(colours)[0] / (img.size[0] * img.size[1])
    assert white < 0.95, f"{white:.1%} of the screenshot is one colour"
    print(f"screenshot: {len(colours)} colours, {white:.1%} background")


def test_shown_numbers_match_the_data_attributes(report):
    html = report.read_text(encoding="utf-8")
    cells = re.findall(r'data-key="([^"]+)" data-value="([^"]+)" data-t="([^"]+)">([^<]+)<', html)
    assert len(cells) >= 3 * 8 + 1
    for key, value, t, shown in cells:
        number = float(shown.split()[0])
        assert abs(number - float(value)) <= 1e-4 * max(abs(float(value)), 1e-3), (key, value, shown)
    for svg in re.findall(r"<svg.*?</svg>", html, flags=re.S):
        ET.fromstring(svg)  # well-formed XML


def test_the_distribution_ships_the_paper_report():
    """`cargo xtask dist` writes report/paper_trajectory.html (the tests run on its output)."""
    dist = os.environ.get("RPS3_DIST")
    if not dist:
        pytest.fail("RPS3_DIST is not set: run the tests through `cargo xtask test`", pytrace=False)
    html = (Path(dist) / "report" / "paper_trajectory.html").read_text(encoding="utf-8")
    assert "3-RPS design report" in html and "Workspace map" in html
    for svg in re.findall(r"<svg.*?</svg>", html, flags=re.S):
        ET.fromstring(svg)
