"""LibreOffice headless reads what we write: results charts and an exported template.

Skipped only on a machine without LibreOffice outside CI; in CI (``CI`` set) a missing
``soffice`` is a failure, since .ci/run installs it (Debian libreoffice-calc-nogui).
"""

import os
import re
import shutil
import subprocess
import zipfile
from datetime import datetime

import openpyxl
import pytest

from addin.commands import run_command
from addin.templateio.export import export_hardpoints
from addin.sheets.libreoffice import convert, pdf_pages, soffice
from addin.templateio.template import read_template
from test_template import TEMPLATE
from xlsx_inspect import charts_by_sheet

if soffice() is None and not os.environ.get("CI"):
    pytest.skip("LibreOffice (soffice) is not installed", allow_module_level=True)


def test_soffice_is_installed():
    assert soffice() is not None, "CI must install libreoffice-calc-nogui"


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    path = tmp_path_factory.mktemp("lo") / "results.xlsx"
    run_command(None, path, comment="example")
    return path


def test_charts_and_all_their_series_survive_libreoffice(results, tmp_path):
    back = tmp_path / "back"
    back.mkdir()
    converted = convert(results, "xlsx:Calc MS Excel 2007 XML", back)
    ours, theirs = charts_by_sheet(results), charts_by_sheet(converted)
    assert set(theirs) == set(ours)
    # run sheets and figures: vertical, steering, roll, map (the Map figure: toe and camber per rack position)
    assert sum(len(c) for c in ours.values()) == (10 + 10 + 9 + 6) + (10 + 10 + 9 + 2 * 5)
    for sheet, charts in ours.items():
        assert [c.series for c in theirs[sheet]] == [c.series for c in charts], sheet
        assert [c.title for c in theirs[sheet]] == [c.title for c in charts], sheet
        # every data range of every series still points at the same cells
        for mine, lo in zip(charts, theirs[sheet]):
            assert set(lo.refs) >= set(mine.refs), (sheet, mine.title)


@pytest.fixture(scope="module")
def pages(results, tmp_path_factory):
    """The text of every page of results.xlsx printed by LibreOffice."""
    folder = tmp_path_factory.mktemp("pdf")
    pdf = convert(results, "pdf", folder)
    assert pdf.read_bytes().startswith(b"%PDF") and pdf.stat().st_size > 50_000
    texts = []
    for page in range(1, pdf_pages(pdf) + 1):
        done = subprocess.run(["pdftotext", "-layout", "-f", str(page), "-l", str(page), str(pdf), "-"],
                              capture_output=True, text=True, check=True, timeout=60)
        texts.append(done.stdout)
    return texts


def test_results_print_on_few_pages(results, pages):
    """suskin run -o results.xlsx: Cover and Input one page each, a figure sheet one,
    Sensitivity (not computed yet) and Targets one each, a run sheet two (charts; design
    values and the per-step table), for every run kind (vertical, steering, roll, map).
    It was 97."""
    names = openpyxl.load_workbook(results, read_only=True).sheetnames
    runs = [n for n in names if re.fullmatch(r"\d\d \d\d \d\d [vsrm]", n)]
    heads = [next((line.strip() for line in text.splitlines() if line.strip()), "") for text in pages]
    expected = ["Suspension kinematics", "Input", "Vertical figure", "Steering figure", "Roll figure", "Map figure",
                "Sensitivity:", "Targets:"]
    kinds = {"v": "Vertical", "s": "Steering", "r": "Roll", "m": "Map"}
    for run in runs:
        expected += [f"{kinds[run[-1]]} run {run}", f"{run}: design values and per-step results"]
    assert len(runs) == 4 and len(pages) == len(expected) == 16
    for head, start in zip(heads, expected):
        assert head.startswith(start), (head, start)


def test_no_cell_prints_as_hashes(pages):
    """LibreOffice prints ### for a number wider than its column: none on any page."""
    for number, text in enumerate(pages, start=1):
        assert "###" not in text, f"page {number}"
    # the table headers print whole (wrapped), with their units
    def printed(kind):
        return next(p for p in pages if re.match(rf"\s*\d\d \d\d \d\d {kind}: design values", p))
    for kind, headers in (("v", ("Wheel travel [mm]", "Roll centre height [mm]", "Constraint residual [mm]",
                                 "Wheel centre X displacement [mm]", "Caster trail [mm]")),
                          ("r", ("Roll angle [deg]", "Camber to ground, left wheel [deg]", "Roll steer",
                                 "Roll centre lateral position [mm]", "Gain per deg of roll")),
                          ("m", ("Toe change, rack \u221282.6 mm [deg]", "Toe, rack 41.3 mm", "At bump +80 mm",
                                 "Gain per m travel"))):
        steps = printed(kind)
        for header in headers:
            assert all(word in steps for word in header.split()), (kind, header)


def test_exported_template_opens_in_libreoffice_with_picture_and_notes(tmp_path):
    template = tmp_path / "template.xlsx"
    shutil.copy(TEMPLATE, template)
    points = read_template(template).points()
    export_hardpoints(template, points, "round trip", datetime(2026, 12, 14, 13, 5))
    out = tmp_path / "lo"
    out.mkdir()
    converted = convert(template, "xlsx:Calc MS Excel 2007 XML", out)
    with zipfile.ZipFile(converted) as z:
        names = z.namelist()
    assert any(n.startswith("xl/media/") for n in names)
    assert any(n.startswith("xl/comments") for n in names)
    assert read_template(converted).points() == points
