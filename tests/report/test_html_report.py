"""The self-contained HTML report renders in a real browser with all its images."""
from __future__ import annotations

import re
import subprocess

from tests.helpers import ctools
from compassgen.pipeline import write_report
from compassgen.report.html import markdown_to_html


def test_html_report_renders_with_every_image(designs, library, tmp_path):
    md, page = write_report(designs, library, tmp_path)
    for section in ("## Generated functions", "## Filter comparison", "## atan2 and heading", "## Calibration",
                    "## The spec", "## Cycle budget"):
        assert section in md.read_text()
    budget = md.read_text().split("## Cycle budget", 1)[1]    # the manifest's, measured: a row per config
    assert "| lc_compass_step | " in budget and "72 MHz clock" in budget
    text = page.read_text()
    n_images = text.count('<img ')
    assert n_images >= 10 and 'src="file' not in text and "data:image/png;base64," in text
    chromium = ctools.require_tool("chromium", ("chromium", "chromium-browser"))
    proc = subprocess.run(
        [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=10000",
         "--dump-dom", page.as_uri()],
        capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    found = re.search(r'id="image-check">images loaded: (\d+) of (\d+)<', proc.stdout)
    assert found, "the page's load script did not run"
    assert found.group(1) == found.group(2) == str(n_images)


def test_markdown_subset_is_converted_not_dropped(tmp_path):
    md = "# Title\n\nSome `code` and **bold**.\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n- item\n\nodd <tag> text\n"
    out = markdown_to_html(md, tmp_path, "t")
    for fragment in ("<h1>Title</h1>", "<code>code</code>", "<strong>bold</strong>", "<td>2</td>",
                     "<li>item</li>", "odd &lt;tag&gt; text"):
        assert fragment in out
