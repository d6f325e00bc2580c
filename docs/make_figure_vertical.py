"""Make docs/figure_vertical.png: the Vertical figure sheet as LibreOffice renders it.

Two vertical runs of the bundled example template (a SYNTHETIC stand-in vehicle, not CEVT
data): the design as read, and the tie rod outer point (hp12) 10 mm higher, plotted
together. Needs LibreOffice (soffice) and pdftoppm (poppler-utils).

    python docs/make_figure_vertical.py
"""

import tempfile
from pathlib import Path

import openpyxl

from addin.commands import EXAMPLE_TEMPLATE, plot_command, read_command, vertical_command
from addin.sheets.libreoffice import render_sheet_png

OUT = Path(__file__).resolve().parent / "figure_vertical.png"


def main() -> Path:
    with tempfile.TemporaryDirectory() as tmp:
        tool = Path(tmp) / "tool.xlsx"
        read_command(EXAMPLE_TEMPLATE, tool)
        first = vertical_command(tool, "as designed")
        wb = openpyxl.load_workbook(tool)
        ws = wb["Input"]
        row = next(r for r in range(7, ws.max_row + 1) if ws.cell(row=r, column=7).value == "hp12")
        ws.cell(row=row, column=11).value += 10.0          # hp12 Z (column K), mm
        wb.save(tool)
        second = vertical_command(tool, "tie rod outer +10 mm Z")
        plot_command(tool, [first.name, second.name])
        return render_sheet_png(tool, "Vertical figure", OUT)


if __name__ == "__main__":
    print(main())
