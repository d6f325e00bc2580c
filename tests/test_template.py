"""The example CEVT template and reading hardpoints from templates by code."""

import json
import os
import re
import shutil
import sys
import zipfile
from pathlib import Path

import numpy as np
import openpyxl
import pytest

from addin.errors import WorkbookError
from addin.templateio.template import TEMPLATE_SHEET, hardpoints_from_grid, read_template

ROOT = Path(__file__).resolve().parent.parent
TEMPLATE = ROOT / "templates" / "example_template.xlsx"
STANDIN_PATH = ROOT.parent / "shared" / "reference" / "thesis_standin.json"
STANDIN = json.loads(STANDIN_PATH.read_text()) if STANDIN_PATH.exists() else None


def edited_copy(tmp_path, edit):
    """A copy of the example template with ``edit(worksheet)`` applied by openpyxl."""
    path = tmp_path / "edited.xlsx"
    wb = openpyxl.load_workbook(TEMPLATE)
    edit(wb[TEMPLATE_SHEET])
    wb.save(path)
    return path


def test_example_template_has_the_table_at_b30_g51():
    ws = openpyxl.load_workbook(TEMPLATE)[TEMPLATE_SHEET]
    assert [c.value for c in ws[30][1:7]] == ["Name", "Code", "Comment", "X", "Y", "Z"]
    codes = [ws.cell(row=r, column=3).value for r in range(31, 52)]
    assert len(codes) == 21 and all(re.fullmatch(r"hp\d+", c) for c in codes)
    assert ws.cell(row=52, column=3).value is None
    for code in ("hp3", "hp4", "hp6", "hp7", "hp9", "hp12", "hp14", "hp36", "hp44"):
        assert code in codes
    assert not {"hp20", "hp21", "hp46"} & set(codes)  # derived by the engine


def test_example_template_is_like_an_oem_file_and_says_it_is_synthetic():
    with zipfile.ZipFile(TEMPLATE) as z:
        names = z.namelist()
        assert any(n.startswith("xl/media/") and n.endswith(".png") for n in names)
        assert any(n.startswith("xl/comments") for n in names)
        workbook = z.read("xl/workbook.xml").decode()
        assert 'definedName name="HardpointTable"' in workbook
        assert "Revision history" in workbook
        assert "not CEVT data" in z.read("docProps/core.xml").decode()
    wb = openpyxl.load_workbook(TEMPLATE)
    ws = wb[TEMPLATE_SHEET]
    assert ws["C9"].value == "=2*ABS(F35)"          # front track from hp9's Y
    assert ws["C34"].comment is not None             # note on hp7
    assert "not CEVT data" in ws["B3"].value


def test_generator_reproduces_the_committed_template(tmp_path):
    if not os.environ.get("CI"):   # in CI XlsxWriter must be installed (test extra)
        pytest.importorskip("xlsxwriter")
    sys.path.insert(0, str(ROOT / "templates"))
    try:
        import make_example_template
    finally:
        sys.path.pop(0)
    out = make_example_template.build(tmp_path / "again.xlsx")
    assert out.read_bytes() == TEMPLATE.read_bytes()


@pytest.mark.skipif(STANDIN is None, reason="shared reference data not present")
def test_engine_points_are_the_thesis_standin_and_hp36_is_on_the_strut_axis():
    table = read_template(TEMPLATE)
    points = table.points()
    for code, xyz in STANDIN["hardpoints"].items():
        assert points[code] == pytest.approx(xyz)
    hp7, hp44, hp36 = (np.array(points[c]) for c in ("hp7", "hp44", "hp36"))
    axis = (hp7 - hp44) / np.linalg.norm(hp7 - hp44)
    off = hp36 - hp44
    assert np.linalg.norm(off - (off @ axis) * axis) < 0.2   # mm; engine allows 0.5
    assert (hp36 - hp7) @ axis > 0                           # above the top mount


def test_read_gives_every_row_with_name_comment_and_row_number():
    table = read_template(TEMPLATE)
    assert (table.sheet, table.header_row, table.code_col) == (TEMPLATE_SHEET, 30, 3)
    assert len(table.rows) == 21
    hp7 = next(r for r in table.rows if r.code == "hp7")
    assert (hp7.name, hp7.row) == ("Strut top mount", 34)
    assert hp7.xyz == (61.7, -577.1, 865.2)


def test_rows_moved_and_inserted_still_read_by_code(tmp_path):
    def edit(ws):
        ws.insert_rows(33, amount=4)                 # push hp6 and below down
        ws.move_range("B31:G31", rows=40)            # hp3 far below the table
    path = edited_copy(tmp_path, edit)
    assert read_template(path).points() == read_template(TEMPLATE).points()


def test_table_moved_as_a_whole_reads(tmp_path):
    path = edited_copy(tmp_path, lambda ws: ws.move_range("B29:G51", rows=10, cols=3))
    assert read_template(path).points() == read_template(TEMPLATE).points()


@pytest.mark.parametrize("cell, value, message", [
    ("F34", "abc", "HP list Front MacP Current!F34 (hp7 Y): 'abc' is not a number"),
    ("G38", None, "HP list Front MacP Current!G38 (hp12 Z): the cell is empty"),
    ("C34", "strut top", "HP list Front MacP Current: hardpoint hp7 not found"),
    ("C40", "hp3", "HP list Front MacP Current!C40: hardpoint code hp3 appears twice (also C31)"),
])
def test_bad_cells_are_named(tmp_path, cell, value, message):
    def edit(ws):
        ws[cell].value = value
    with pytest.raises(WorkbookError) as err:
        read_template(edited_copy(tmp_path, edit))
    assert message in str(err.value)


def test_missing_sheet_lists_the_sheets(tmp_path):
    path = tmp_path / "renamed.xlsx"
    wb = openpyxl.load_workbook(TEMPLATE)
    wb[TEMPLATE_SHEET].title = "HP list Rear"
    wb.save(path)
    with pytest.raises(WorkbookError, match=r"sheet 'HP list Front MacP Current' not found "
                                            r"\(sheets: HP list Rear, Revision history\)"):
        read_template(path)


def test_sheet_name_with_stray_blanks_and_case_is_found(tmp_path):
    path = tmp_path / "blanks.xlsx"
    shutil.copy(TEMPLATE, path)
    wb = openpyxl.load_workbook(path)
    wb[TEMPLATE_SHEET].title = "hp list front macp current "
    wb.save(path)
    assert len(read_template(path).rows) == 21


@pytest.mark.parametrize("content", [b"", b"not a workbook at all", b"PK\x03\x04broken"])
def test_file_that_is_not_a_workbook(tmp_path, content):
    path = tmp_path / "fake.xlsx"
    path.write_bytes(content)
    with pytest.raises(WorkbookError, match="fake.xlsx: not a readable workbook: "):
        read_template(path)


def test_missing_file():
    with pytest.raises(WorkbookError, match="file not found"):
        read_template(Path("/nonexistent/template.xlsx"))


def test_grid_reader_accepts_unit_headers_and_numeric_text():
    grid = [[None] * 6 for _ in range(3)]
    grid[0] = ["Name", "Code", "Comment", "X [mm]", "Y [mm]", "Z [mm]"]
    grid[1] = ["top mount", " HP7 ", None, "61.7", -577.1, 865]
    grid[2] = ["wheel centre", "hp9", "", 0, -780, 331.8]
    table = hardpoints_from_grid(grid, "S", required=("hp7", "hp9"))
    assert table.points() == {"hp7": [61.7, -577.1, 865.0], "hp9": [0.0, -780.0, 331.8]}


def test_grid_without_xyz_header_is_refused():
    grid = [["top mount", "hp7", None, 1, 2, 3]]
    with pytest.raises(WorkbookError, match="no header row with X, Y and Z"):
        hardpoints_from_grid(grid, "S", required=("hp7",))


def test_sheet_grid_is_iter_rows_without_making_cells(tmp_path):
    """sheet_grid gives openpyxl's values_only rows from A1 - on a sparse sheet, an empty
    one, merged cells and a read-only (streamed) sheet - and adds no cell to the sheet."""
    from addin.templateio.template import sheet_grid
    wb = openpyxl.Workbook()
    sparse = wb.active
    sparse["C2"], sparse["A5"], sparse["E1"] = 1.5, "text", None
    sparse["B7"] = "=A1"
    wb.create_sheet("empty")
    merged = wb.create_sheet("merged")
    merged["A1"], merged["D4"] = "head", 4
    merged.merge_cells("A1:C2")
    path = tmp_path / "grids.xlsx"
    wb.save(path)
    for book in (openpyxl.load_workbook(path), wb):
        for ws in book.worksheets:
            before = dict(ws._cells)
            grid = sheet_grid(ws)
            assert ws._cells == before, ws.title              # nothing made
            assert grid == [list(r) for r in ws.iter_rows(min_row=1, min_col=1, values_only=True)], ws.title
    assert sheet_grid(wb["Sheet"])[1][2] == 1.5 and sheet_grid(wb["empty"]) == [[None]]
    streamed = openpyxl.load_workbook(path, read_only=True)       # rows as the file's dimension says
    assert sheet_grid(streamed["Sheet"])[1][2] == 1.5 and sheet_grid(streamed["Sheet"])[4][0] == "text"
