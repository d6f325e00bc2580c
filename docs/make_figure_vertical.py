"""Make the PNGs in docs/: every sheet kind as LibreOffice prints it.

The scenario, on the bundled example template (a SYNTHETIC stand-in vehicle, not CEVT
data): read it, a vertical run of the design as read, a second vertical run with the
tie rod outer point (hp12) 10 mm higher and 0.1 deg static toe (its comment is left
empty, so it lists those changes), a steering run, and both figures plotted.

* docs/figure_vertical.png - the Vertical figure comparing the two vertical runs (README);
* docs/sheets/cover.png, input.png, run_vertical-1.png / -2.png (the two printed pages of a run
  sheet), run_steering-1.png / -2.png, figure_vertical.png, figure_steering.png.

Needs LibreOffice (soffice) and poppler-utils (pdftoppm, pdfinfo).

    python docs/make_figure_vertical.py
"""

import shutil
import tempfile
from pathlib import Path

import openpyxl

from addin.commands import (EXAMPLE_TEMPLATE, plot_command, read_command, steering_command,
                            vertical_command)
from addin.sheets.libreoffice import render_sheet_png, render_sheet_pngs

DOCS = Path(__file__).resolve().parent
OUT = DOCS / "figure_vertical.png"
SHEETS = DOCS / "sheets"


def example_tool(folder: Path) -> tuple[Path, list[str]]:
    """The scenario's tool workbook and its run sheet names (vertical, vertical, steering)."""
    tool = folder / "tool.xlsx"
    read_command(EXAMPLE_TEMPLATE, tool)
    first = vertical_command(tool, "as designed")
    wb = openpyxl.load_workbook(tool)
    ws = wb["Input"]
    row = next(r for r in range(7, ws.max_row + 1) if ws.cell(row=r, column=7).value == "hp12")
    ws.cell(row=row, column=11).value += 10.0          # hp12 Z (column K), mm
    toe = next(r for r in range(7, 30) if ws.cell(row=r, column=4).value == "static_toe_deg")
    ws.cell(row=toe, column=2).value = 0.1
    wb.save(tool)
    second = vertical_command(tool)                    # comment: what changed
    steer = steering_command(tool, "as designed")
    plot_command(tool, [first.name, second.name, steer.name])
    return tool, [first.name, second.name, steer.name]


def main() -> list[Path]:
    SHEETS.mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        tool, (v1, v2, s1) = example_tool(Path(tmp))
        made = [render_sheet_png(tool, "Vertical figure", OUT)]
        for sheet, stem in (("Cover", "cover"), ("Input", "input"), (v2, "run_vertical"), (s1, "run_steering"),
                            ("Vertical figure", "figure_vertical"),
                            ("Steering figure", "figure_steering")):
            pages = render_sheet_pngs(tool, sheet, SHEETS / stem)
            if len(pages) == 1:
                shutil.move(str(pages[0]), SHEETS / f"{stem}.png")
                pages = [SHEETS / f"{stem}.png"]
            made += pages
    return made


if __name__ == "__main__":
    for path in main():
        print(path)
