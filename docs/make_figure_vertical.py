"""Make the PNGs in docs/: every sheet kind as LibreOffice prints it.

The scenario, on the bundled example template (a SYNTHETIC stand-in vehicle, not CEVT
data): read it, a vertical, a steering, a roll and a map run of the design as read, then
a second vertical, roll and map run with the tie rod outer point (hp12) 10 mm higher and
0.1 deg static toe (their comments are left empty, so they list those changes), and
every figure plotted.

* docs/figure_vertical.png - the Vertical figure comparing the two vertical runs (README);
* docs/sheets/cover.png, input.png, run_vertical-1.png / -2.png (the two printed pages of a run
  sheet), run_steering-1.png / -2.png, run_roll-1.png / -2.png, run_map-1.png / -2.png,
  figure_vertical.png, figure_steering.png, figure_roll.png, figure_map.png.

The design assistance, on a second tool workbook of the example as read (the README's
worked example, zero bump steer by moving hp14 z): the Sensitivity sheet
(sensitivity-1..4.png: gains, at design, roll, steering), the Targets sheet as a new tool
workbook holds it (targets.png) and the proposal Solve targets makes (proposal-1.png:
the changes and tables, proposal-2.png: the curves before and after).

The double wishbone, on the bundled rear example (templates/example_template_rear_dw.xlsx,
SYNTHETIC): a vertical run as designed and one with the upper wishbone's rear pivot hp54
15 mm higher, the Vertical figure comparing them, and on the front example (Chrono's generic
set, BSD-3-Clause) a steering run:

* docs/sheets/dw_figure_vertical.png, dw_input.png, dw_run_vertical-1.png / -2.png,
  dw_front_run_steering-1.png / -2.png.

Needs LibreOffice (soffice) and poppler-utils (pdftoppm, pdfinfo).

    python docs/make_figure_vertical.py
"""

import shutil
import tempfile
from pathlib import Path

import openpyxl

from addin.commands import (EXAMPLE_TEMPLATE, TEMPLATES, map_command, plot_command, read_command, roll_command,
                            sensitivity_command, steering_command, targets_command, vertical_command)
from addin.sheets.libreoffice import render_sheet_png, render_sheet_pngs

DOCS = Path(__file__).resolve().parent
OUT = DOCS / "figure_vertical.png"
SHEETS = DOCS / "sheets"


def example_tool(folder: Path) -> tuple[Path, dict[str, str]]:
    """The scenario's tool workbook and its run sheet names by role (v1, v2, s1, r1, r2,
    m1, m2: kind and first or second design)."""
    tool = folder / "tool.xlsx"
    read_command(EXAMPLE_TEMPLATE, tool)
    first = vertical_command(tool, "as designed")
    steer = steering_command(tool, "as designed")
    roll = roll_command(tool, "as designed")
    bump_steer = map_command(tool, "as designed")
    wb = openpyxl.load_workbook(tool)
    ws = wb["Input"]
    row = next(r for r in range(7, ws.max_row + 1) if ws.cell(row=r, column=7).value == "hp12")
    ws.cell(row=row, column=11).value += 10.0          # hp12 Z (column K), mm
    toe = next(r for r in range(7, 30) if ws.cell(row=r, column=4).value == "static_toe_deg")
    ws.cell(row=toe, column=2).value = 0.1
    wb.save(tool)
    second = vertical_command(tool)                    # comment: what changed
    roll2, bump_steer2 = roll_command(tool), map_command(tool)
    runs = {"v1": first, "v2": second, "s1": steer, "r1": roll, "r2": roll2, "m1": bump_steer, "m2": bump_steer2}
    plot_command(tool, [run.name for run in runs.values()])
    return tool, {role: run.name for role, run in runs.items()}


def double_wishbone_tools(folder: Path) -> tuple[Path, list[str], Path, str]:
    """(rear tool, its vertical runs, front tool, its steering run): the DW scenario."""
    rear = folder / "rear.xlsx"
    read_command(TEMPLATES / "example_template_rear_dw.xlsx", rear)
    first = vertical_command(rear, "as designed")
    wb = openpyxl.load_workbook(rear)
    ws = wb["Input"]
    row = next(r for r in range(7, ws.max_row + 1) if ws.cell(row=r, column=7).value == "hp54")
    ws.cell(row=row, column=11).value += 15.0          # hp54 Z (column K), mm
    wb.save(rear)
    second = vertical_command(rear)                    # comment: what changed
    plot_command(rear, [first.name, second.name])
    front = folder / "front.xlsx"
    read_command(TEMPLATES / "example_template_front_dw.xlsx", front)
    steer = steering_command(front, "Chrono generic, as designed")
    return rear, [first.name, second.name], front, steer.name


def design_tool(folder: Path) -> tuple[Path, str]:
    """The worked example's tool workbook (the example as read, its Sensitivity sheet and
    the proposal of the Targets sheet it starts with) and the proposal's name."""
    tool = folder / "design.xlsx"
    read_command(EXAMPLE_TEMPLATE, tool)
    sensitivity_command(tool)
    return tool, targets_command(tool, "zero bump steer").name


def sheet_pngs(workbook: Path, sheet: str, stem: str) -> list[Path]:
    """docs/sheets/<stem>.png, or <stem>-1.png, -2.png, ... for a sheet of several pages."""
    pages = render_sheet_pngs(workbook, sheet, SHEETS / stem)
    if len(pages) == 1:
        shutil.move(str(pages[0]), SHEETS / f"{stem}.png")
        pages = [SHEETS / f"{stem}.png"]
    return pages


def main() -> list[Path]:
    SHEETS.mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        tool, runs = example_tool(Path(tmp))
        made = [render_sheet_png(tool, "Vertical figure", OUT)]
        for sheet, stem in (("Cover", "cover"), ("Input", "input"), (runs["v2"], "run_vertical"),
                            (runs["s1"], "run_steering"), (runs["r1"], "run_roll"), (runs["m1"], "run_map"),
                            ("Vertical figure", "figure_vertical"), ("Steering figure", "figure_steering"),
                            ("Roll figure", "figure_roll"), ("Map figure", "figure_map")):
            made += sheet_pngs(tool, sheet, stem)
        design, proposal = design_tool(Path(tmp))
        for sheet, stem in (("Sensitivity", "sensitivity"), ("Targets", "targets"), (proposal, "proposal")):
            made += sheet_pngs(design, sheet, stem)
        rear, (_, dw2), front, steer = double_wishbone_tools(Path(tmp))
        for sheet, stem in (("Input", "dw_input"), (dw2, "dw_run_vertical"), ("Vertical figure", "dw_figure_vertical")):
            made += sheet_pngs(rear, sheet, stem)
        made += sheet_pngs(front, steer, "dw_front_run_steering")
    return made


if __name__ == "__main__":
    for path in main():
        print(path)
