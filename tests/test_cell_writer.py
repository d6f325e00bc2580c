"""The faster save path (addin.sheets.cell_writer.fast_cells, render_openpyxl's number
cells) writes exactly the bytes openpyxl's own code writes, for every kind of cell."""
from __future__ import annotations

import io
import zipfile
from datetime import date, datetime
from decimal import Decimal

import numpy as np
import openpyxl
import pytest
from openpyxl.cell.rich_text import CellRichText, TextBlock
from openpyxl.cell.text import InlineFont
from openpyxl.comments import Comment
from openpyxl.styles import Border, Font, Side
from openpyxl.worksheet import _writer as sheet_writer

from addin import commands
from addin.sheets import cell_writer
from addin.sheets.render_openpyxl import write_blocks
from addin.sheets.spec import Block

ODD_VALUES = [1.5, -0.0, 3, 10**20, 1e-300, 123456789.123456789, np.float64(2.25), np.int64(7),
              True, False, float("nan"), float("inf"), Decimal("1.25"), "text", "a<b & c>d",
              " leading", "trailing ", "", "=A1+1", "#N/A", date(2026, 12, 16),
              datetime(2026, 12, 16, 12, 0), None, "two\nlines", "tab\tinside", "µ ° ±"]


def parts(wb: openpyxl.Workbook) -> dict[str, bytes]:
    """Every zip part of ``wb`` saved to memory, but the timestamped docProps/core.xml."""
    buffer = io.BytesIO()
    wb.save(buffer)
    with zipfile.ZipFile(buffer) as z:
        return {n: z.read(n) for n in z.namelist() if n != "docProps/core.xml"}


def same_both_ways(wb: openpyxl.Workbook) -> None:
    parts(wb)   # a first save settles what openpyxl sets on saving (outline levels ...)
    own = parts(wb)
    with cell_writer.fast_cells():
        fast = parts(wb)
    assert fast.keys() == own.keys()
    assert [n for n in own if fast[n] != own[n]] == []


def odd_workbook() -> openpyxl.Workbook:
    wb = openpyxl.Workbook()
    ws = wb.active
    for i, value in enumerate(ODD_VALUES, start=1):
        ws.cell(i, 1, value)
        styled = ws.cell(i, 2, value)
        styled.font = Font(bold=True)
        styled.number_format = "0.00"
    ws.cell(1, 3).number_format = "0.0"                      # styled, empty
    ws.cell(2, 3, "link").hyperlink = "https://example.com"
    ws.cell(3, 3, 4.5).comment = Comment("a note", "suskin")
    ws.cell(4, 3).value = CellRichText(["plain ", TextBlock(InlineFont(b=True), "bold")])
    ws.row_dimensions[5].height = 30
    ws.cell(6, 3, "=SUM(A1:A3)")
    notes = wb.create_sheet("My notes")           # a user's bordered merged title
    notes["A1"] = "Notes"
    notes["A1"].border = Border(bottom=Side(style="thin"))
    notes.merge_cells("A1:D1")
    return wb


def test_fast_cells_write_every_kind_of_cell_as_openpyxl_does(tmp_path):
    wb = odd_workbook()
    same_both_ways(wb)
    wb.save(tmp_path / "odd.xlsx")    # loaded, the merged range's cells are styled MergedCells
    same_both_ways(openpyxl.load_workbook(tmp_path / "odd.xlsx"))


def test_fast_cells_write_the_tool_workbook_as_openpyxl_does(tmp_path):
    out = tmp_path / "run.xlsx"
    commands.run_command(None, out, "a comment", clock=lambda: datetime(2026, 12, 16, 12, 0, 0))
    same_both_ways(openpyxl.load_workbook(out))


def test_fast_cells_put_openpyxl_back_after_the_block_even_on_an_error():
    own = sheet_writer.WorksheetWriter.write_row
    with pytest.raises(ZeroDivisionError):
        with cell_writer.fast_cells():
            assert sheet_writer.WorksheetWriter.write_row is cell_writer.write_plain_row
            1 / 0
    assert sheet_writer.WorksheetWriter.write_row is own


def test_plain_cell_text_leaves_what_is_not_plain_to_openpyxl():
    ws = openpyxl.Workbook().active
    for value in (True, float("nan"), float("inf"), Decimal("1"), np.int64(3), " pad", "", "=A1",
                  date(2026, 1, 1)):
        assert cell_writer.plain_cell_text(ws.cell(1, 1, value), "") is None, value
    linked = ws.cell(2, 1, "x")
    linked.hyperlink = "https://example.com"
    assert cell_writer.plain_cell_text(linked, "") is None
    assert cell_writer.plain_cell_text(ws.cell(3, 1, 0.1), ' s="2"') == '<c r="A3" s="2" t="n"><v>0.1</v></c>'
    assert cell_writer.plain_cell_text(ws.cell(4, 2, "a&b"), "") == \
        '<c r="B4" t="inlineStr"><is><t>a&amp;b</t></is></c>'


def test_number_cells_of_write_blocks_are_the_cells_openpyxl_makes():
    """write_blocks makes the second and later cells of a look without openpyxl's per-value
    dispatch: the same value, type and style as openpyxl's Cell(); a bool stays a bool."""
    values = [[1.5, 2, True, "x", None, np.float64(0.25), -3.0]] * 3
    fast = openpyxl.Workbook().active
    write_blocks(fast, [Block("B2", values, style="header")], {c: [(2, 4, "0.00")] for c in range(2, 9)})
    for (row, column), cell in fast._cells.items():
        own = openpyxl.cell.Cell(fast, row=row, column=column, value=cell.value)
        assert (cell.value, cell.data_type) == (own.value, own.data_type), (row, column)
        assert type(cell.value) is type(own.value)
        assert cell.font.b and cell.number_format == "0.00"
        assert cell._style is not fast.cell(2, 2)._style or (row, column) == (2, 2)   # no shared style array
    assert fast.cell(3, 4).data_type == "b" and fast.cell(3, 2).data_type == "n"
    assert fast._current_row == 4
