"""Lossless export into the template: only new cells, every other byte as it was."""

import os
import re
import shutil
import stat
import zipfile
from datetime import datetime
from pathlib import Path

import openpyxl
import pytest

from addin.errors import WorkbookError
from addin.templateio.export import add_cells, export_hardpoints
from addin.templateio.template import TEMPLATE_SHEET, read_template

TEMPLATE = Path(__file__).resolve().parent.parent / "templates" / "example_template.xlsx"
SHEET_PART = "xl/worksheets/sheet1.xml"
WHEN = datetime(2026, 12, 14, 13, 5, 1)


@pytest.fixture
def template(tmp_path):
    path = tmp_path / "template.xlsx"
    shutil.copy(TEMPLATE, path)
    return path


def moved_points(path, dz=5.0):
    return {r.code: (r.xyz[0], r.xyz[1], r.xyz[2] + dz) for r in read_template(path).rows}


def members(path):
    with zipfile.ZipFile(path) as z:
        return [(i.filename, z.read(i)) for i in z.infolist()]


def cell_elements(xml: str) -> list[str]:
    return re.findall(r"<c\b[^>]*?(?:/>|>.*?</c>)", xml, re.S)


def test_every_other_zip_member_is_byte_identical(template):
    before = members(template)
    export_hardpoints(template, moved_points(template), "stiffer top mount", WHEN)
    after = members(template)
    assert [n for n, _ in after] == [n for n, _ in before]
    changed = [n for (n, a), (_, b) in zip(before, after) if a != b]
    assert changed == [SHEET_PART]


def test_old_cells_of_the_edited_sheet_are_identical(template):
    old_xml = dict(members(template))[SHEET_PART].decode()
    old_values = {c.coordinate: (c.value, c.number_format, c.comment and c.comment.text)
                  for row in openpyxl.load_workbook(template)[TEMPLATE_SHEET].iter_rows()
                  for c in row}
    export_hardpoints(template, moved_points(template), "", WHEN)
    new_xml = dict(members(template))[SHEET_PART].decode()
    for element in cell_elements(old_xml):
        assert element in new_xml
    ws = openpyxl.load_workbook(template)[TEMPLATE_SHEET]
    for ref, value in old_values.items():
        c = ws[ref]
        assert (c.value, c.number_format, c.comment and c.comment.text) == value, ref


def test_new_columns_hold_header_comment_codes_and_values(template):
    points = moved_points(template, dz=7.5)
    done = export_hardpoints(template, points, "stiffer top mount", WHEN)
    ws = openpyxl.load_workbook(template)[TEMPLATE_SHEET]
    col = openpyxl.utils.column_index_from_string(done.first_column)
    # right of every cell and of the picture (anchored I2 to M18)
    assert col > 13
    assert ws.cell(row=29, column=col).value == "stiffer top mount"
    assert [ws.cell(row=30, column=col + i).value for i in range(4)] == \
        ["Export 2026-12-14 13:05", "X", "Y", "Z"]
    for row in read_template(TEMPLATE).rows:
        got = [ws.cell(row=row.row, column=col + i).value for i in range(4)]
        assert got == [row.code, *points[row.code]]


def test_second_export_goes_further_right_and_keeps_the_first(template):
    first = export_hardpoints(template, moved_points(template, 1.0), "one", WHEN)
    after_first = dict(members(template))[SHEET_PART].decode()
    second = export_hardpoints(template, moved_points(template, 2.0), "two", WHEN)
    assert second.first_column > first.first_column
    after_second = dict(members(template))[SHEET_PART].decode()
    for element in cell_elements(after_first):
        assert element in after_second
    # the template still reads (the table's own cells are unchanged)
    assert read_template(template).points() == read_template(TEMPLATE).points()


def test_open_in_excel_is_refused_and_nothing_changes(template):
    (template.parent / ("~$" + template.name)).write_bytes(b"lock")
    before = template.read_bytes()
    with pytest.raises(WorkbookError, match=r"open in Excel \(lock file ~\$template.xlsx\)"):
        export_hardpoints(template, moved_points(template), "", WHEN)
    assert template.read_bytes() == before


def test_read_only_file_is_refused_and_nothing_changes(template):
    before = template.read_bytes()
    os.chmod(template, stat.S_IRUSR | stat.S_IRGRP)
    try:
        with pytest.raises(WorkbookError, match="read-only"):
            export_hardpoints(template, moved_points(template), "", WHEN)
    finally:
        os.chmod(template, 0o644)
    assert template.read_bytes() == before
    assert [p.name for p in template.parent.iterdir()] == ["template.xlsx"]


def test_incomplete_or_foreign_points_are_refused(template):
    before = template.read_bytes()
    points = moved_points(template)
    del points["hp7"]
    with pytest.raises(WorkbookError, match="no value to export for hp7"):
        export_hardpoints(template, points, "", WHEN)
    points = moved_points(template)
    points["hp99"] = (0.0, 0.0, 0.0)
    with pytest.raises(WorkbookError, match="hp99 is not in the template's table"):
        export_hardpoints(template, points, "", WHEN)
    assert template.read_bytes() == before


def test_file_permissions_are_kept(template):
    os.chmod(template, 0o640)
    export_hardpoints(template, moved_points(template), "", WHEN)
    assert stat.S_IMODE(template.stat().st_mode) == 0o640


def test_add_cells_inserts_missing_rows_in_order_and_widens_dimension():
    xml = ('<?xml version="1.0"?><worksheet xmlns="main"><dimension ref="A1:B3"/>'
           '<sheetData><row r="1" spans="1:2"><c r="A1"><v>1</v></c></row>'
           '<row r="3"/></sheetData></worksheet>')
    out = add_cells(xml, {(2, 4): "a<b", (3, 4): 2.5, (5, 4): 7.0})
    assert '<row r="1" spans="1:2"><c r="A1"><v>1</v></c></row>' in out
    rows = re.findall(r'<row r="(\d+)"', out)
    assert rows == ["1", "2", "3", "5"]
    assert '<c r="D2" t="inlineStr"><is><t xml:space="preserve">a&lt;b</t></is></c>' in out
    assert '<row r="3"><c r="D3"><v>2.5</v></c></row>' in out
    assert '<dimension ref="A1:D5"/>' in out


def test_add_cells_keeps_a_namespace_prefix():
    xml = ('<x:worksheet xmlns:x="main"><x:sheetData><x:row r="2"><x:c r="A2"><x:v>1</x:v>'
           '</x:c></x:row></x:sheetData></x:worksheet>')
    out = add_cells(xml, {(2, 3): 4.0})
    assert '<x:c r="A2"><x:v>1</x:v></x:c><x:c r="C2"><x:v>4.0</x:v></x:c></x:row>' in out
