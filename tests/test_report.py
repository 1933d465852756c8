"""`pedaling report`: one HTML file that opens from disk with no server, drawn by a real headless
Chromium: every section, the figures, a scene that draws the linkage and moves, and a PDF of
every table when printed."""

import re

import numpy as np
import pytest

from pedaling.cli import main
from pedaling.viz.screenshot import chromium, print_pdf, screenshot

from test_viz import _colour_masks

needs_chromium = pytest.mark.skipif(chromium() is None, reason="chromium is not installed (.ci/run installs it)")
SECTIONS = ("scene", "inputs-default", "summary-default", "metrics", "figures")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "report.html"
    assert main(["report", "--solver", "reference", "--out", str(out)]) == 0
    return out


def test_report_is_one_self_contained_file_with_every_section_and_figure(report):
    text = report.read_text()
    for section in SECTIONS:
        assert f"id='{section}'" in text
    assert len(re.findall(r"<figure id=\"figure-", text)) == 4 and text.count("<svg") == 4
    assert not re.search(r"<(script|img|link)[^>]+(src|href)=[\"']?https?:", text)  # nothing from a network
    assert "@media print" in text and "pedaling 0." in text


def test_a_comparison_report_has_the_change_table(tmp_path):
    saddle = tmp_path / "high.toml"
    saddle.write_text("[bike]\nhip_height = 0.69\n")
    out = tmp_path / "cmp.html"
    assert main(["report", "--compare", str(saddle), "--labels", "now", "higher", "--solver", "reference",
                 "--out", str(out)]) == 0
    text = out.read_text()
    assert "<th>higher - now</th>" in text and "<th>higher change %</th>" in text
    assert "id='inputs-now'" in text and "id='inputs-higher'" in text


@needs_chromium
def test_report_opened_from_disk_draws_its_scene_and_the_scene_moves(report, tmp_path):
    first = screenshot(report, tmp_path / "a.png", virtual_time_ms=2500, size=(1000, 900))
    second = screenshot(report, tmp_path / "b.png", virtual_time_ms=4000, size=(1000, 900))  # 1.5 s later: 280° of crank
    right, left, arrows, rgb = _colour_masks(first)
    scene = (slice(150, 760), slice(0, 965))  # the iframe under the header
    assert right[scene].sum() > 3000 and left[scene].sum() > 1500, (right[scene].sum(), left[scene].sum())
    _, _, _, rgb2 = _colour_masks(second)
    changed = (np.abs(rgb[scene] - rgb2[scene]).sum(axis=-1) > 60).mean()
    assert changed > 0.005, "the scene did not move"


@needs_chromium
def test_report_printed_to_pdf_by_chromium_has_every_table(report, tmp_path):
    pypdf = pytest.importorskip("pypdf")
    pdf = print_pdf(report, tmp_path / "report.pdf")
    reader = pypdf.PdfReader(pdf)
    text = "\n".join(page.extract_text() for page in reader.pages)
    for heading in ("Inputs: default", "segment", "moment [N·m]", "joint angle [deg]", "Metrics", "moment_cost_Nm",
                    "Figures"):
        assert heading in text, heading
    assert len(reader.pages) >= len(SECTIONS)  # one section a page at least
