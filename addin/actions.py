"""What the tool workbook's buttons do in Excel, as pure functions: cell values in, sheet
specs out. ``addin.excel.entry`` reads the cells from live Excel, calls these, and draws
the specs with ``addin.excel.render``; nothing here touches Excel, so all of it is tested
on workbooks built headless.

A workbook is seen through a :class:`Cells` snapshot: sheet name -> grid of values
(``grid[0][0]`` is A1), read once at the start of a button's work. Every check happens
while the specs are built, so a bad input raises :class:`addin.errors.WorkbookError`
before Excel is changed at all.

The layouts are the headless ones (``addin.sheets.toolbook``, ``addin.sheets.runsheet``,
``addin.sheets.figures``), so a run made in Excel and one made by ``suskin`` look the same.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from datetime import datetime

import engine
from engine.frames import from_iso, to_iso
from addin.errors import WorkbookError
from addin.templateio.export import check_complete, hardpoint_columns
from addin.sheets.figures import (FIGURE_SHEETS, PLOT_COL, RUNS_ROW, Figure, RunEntry, figure_spec,
                                  plotted_copy, read_figure, run_summary)
from addin.sheets.runsheet import (DERIVED_NAMES, Run, describe_changes, previous_run, read_run_inputs,
                                   run_sheet_name, run_sheet_spec)
from addin.sheets.spec import SheetSpec, cell
from addin.sheets.tables import Grid, read_data_tables
from addin.templateio.template import HardpointTable, cell_text, hardpoints_from_grid
from addin.sheets.toolbook import INPUT, SETTINGS, InputData, cover_spec, input_spec, raw_settings, read_input

#: How each run kind is solved: kind -> f(design, steering mode) -> engine result.
SOLVERS = {"vertical": lambda design, mode: engine.vertical(design),
           "steering": lambda design, mode: engine.steering(design, mode=mode)}


@dataclass
class Cells:
    """The values of a workbook's sheets at one moment: sheet name -> grid."""

    grids: dict[str, Grid]

    @property
    def names(self) -> list[str]:
        return list(self.grids)

    def grid(self, sheet: str) -> Grid:
        if sheet not in self.grids:
            raise WorkbookError(f"sheet '{sheet}' not found - click Read first to set up "
                                "the tool sheets in this workbook")
        return self.grids[sheet]


@dataclass(frozen=True)
class RunOutcome:
    """A solved run: the sheets to draw (run sheet, then its figure sheet), a summary, the
    engine's solve time (s), the number of solved steps and why it stopped early (or None)."""

    name: str
    specs: list[SheetSpec]
    summary: str
    seconds: float
    steps: int
    stopped: dict | None


def cevt_points(data) -> dict[str, tuple[float, float, float]]:
    """Input's hardpoints (``toolbook.read_input`` data) in the CEVT frame of the templates."""
    return {code: tuple(float(v) for v in from_iso(to_iso(xyz, data.frame), "cevt"))
            for code, xyz in data.table.points().items()}


def read_specs(table: HardpointTable, cells: Cells, source: str) -> list[SheetSpec]:
    """Read: the template's hardpoints into Input, keeping the settings typed there.

    A workbook without an Input sheet gets the whole tool (Cover, Input, figure sheets),
    which is how the add-in's Read works on any open workbook; a missing figure sheet is
    added again.
    """
    if INPUT in cells.grids:
        kept = {key: value for key, (value, _) in raw_settings(cells.grid(INPUT)).items()}
        specs = [input_spec(kept, table.rows, source=source)]
    else:
        specs = [cover_spec(), input_spec({}, table.rows, source=source)]
    return specs + [figure_spec(Figure(kind, [], [])) for kind, sheet in FIGURE_SHEETS.items()
                    if sheet not in cells.grids]


def input_design(cells: Cells) -> tuple[InputData, engine.Design]:
    """Input's data and the engine's design built from it; errors name Input's cells."""
    data = read_input(cells.grid(INPUT))
    try:
        return data, engine.load_design(data.design_dict())
    except engine.DesignError as exc:
        raise WorkbookError(f"{INPUT}: {exc}") from None


def check_run_input(comment: str, cells: Cells) -> None:
    """Everything a run checks before solving (the comment, Input's settings and
    hardpoints, the design), so a command can refuse before it shows any progress."""
    cell_text(comment, "comment")
    input_design(cells)


def _changes(kind: str, cells: Cells, figure: Figure, frame: str, settings: dict,
             points: dict) -> tuple[str | None, list[str]]:
    """(previous run of ``kind``, what changed since it): the last run in the figure's
    run list (else in workbook order) whose sheet still exists."""
    names = [r.name for r in figure.runs] + [n for n in cells.names if n not in
                                             {r.name for r in figure.runs}]
    previous = previous_run(cells.grids, names, kind)
    if previous is None:
        return None, []
    before = read_run_inputs(cells.grids[previous])
    old_frame = str(before[0].get("frame") or frame)

    def to_now(xyz):
        return tuple(float(v) for v in from_iso(to_iso(xyz, old_frame), frame))
    return previous, describe_changes(before, (settings, points),
                                      to_now if old_frame != frame else None)


def run_outcome(kind: str, comment: str, cells: Cells, finished: datetime,
                mode: str | None = None) -> RunOutcome:
    """Vertical or Steering: solve Input's design; its run sheet and the updated figure sheet.

    ``mode``: the steering mode (default: Input's ``steer_mode``). An empty ``comment``
    becomes the list of changes since the previous run of the same kind.
    """
    cell_text(comment, "comment")
    data, design = input_design(cells)
    mode = mode or data.steer_mode
    figure = read_figure(kind, cells.grids.get(FIGURE_SHEETS[kind], []))  # a deleted one comes back
    try:
        start = time.perf_counter()
        res = SOLVERS[kind](design, mode)
        seconds = time.perf_counter() - start
    except engine.DesignError as exc:
        raise WorkbookError(f"{INPUT}: {exc}") from None
    result = res.to_dict()
    names = {row.code: row.name for row in data.table.rows}
    words = {"frame": data.frame, "steer_mode": mode}
    settings = [(s.label, words.get(s.key, data.settings.get(s.key)), s.unit, s.key) for s in SETTINGS]
    previous, changes = _changes(kind, cells, figure, data.frame,
                                 {key: value for _, value, _, key in settings}, data.table.points())
    if not comment.strip():
        comment = ("; ".join(changes) or "no change") if previous else f"first {kind} run"
    run = Run(
        name=run_sheet_name(finished, kind, cells.names),
        kind=kind, comment=comment, finished=finished, frame=data.frame,
        side=design.side_name, settings=settings,
        hardpoints=[(names.get(code) or DERIVED_NAMES.get(code, code), code, *xyz)
                    for code, xyz in design.input_points.items()],
        result=result, previous=previous, changes=changes,
    )
    figure.runs.append(RunEntry(run.name, comment, False, f"{finished:%Y-%m-%d}"))
    steps = len(result["residual_mm"])
    stopped = result.get("stopped")
    summary = f"{run.name}: {kind} run, {steps} steps" + (f"; stopped early: {stopped['reason']}" if stopped else "")
    return RunOutcome(run.name, [run_sheet_spec(run), figure_spec(figure)], summary, seconds, steps, stopped)


def figure_kind(sheet: str) -> str:
    """The kind of the figure sheet ``sheet``; refused for any other sheet."""
    for kind, name in FIGURE_SHEETS.items():
        if name == sheet:
            return kind
    raise WorkbookError(f"'{sheet}' is not a figure sheet: select '{FIGURE_SHEETS['vertical']}' "
                        f"or '{FIGURE_SHEETS['steering']}' first")


def plot_spec(kind: str, cells: Cells, names: list[str] | None = None) -> SheetSpec:
    """Plot: the figure sheet redrawn for its flagged runs (data from the run sheets, or the
    figure sheet's own copy when a run sheet is gone). ``names``: set the Plot flags to
    exactly these runs first (``[]`` clears them all, as the thesis's Delete)."""
    sheet = FIGURE_SHEETS[kind]
    figure = read_figure(kind, cells.grid(sheet))
    if names is not None:
        figure.runs = [RunEntry(r.name, r.comment, r.name in names, r.date) for r in figure.runs]
    copies = {t.run: t for t in figure.tables}
    tables, summaries = [], {}
    for i, entry in enumerate(figure.runs):
        if not entry.plot:
            continue
        table, summary = None, None
        if entry.name in cells.grids:
            grid = cells.grids[entry.name]
            table = next((t for t, _, _ in read_data_tables(grid) if t.kind == kind), None)
            summary = run_summary(grid)
        if table is None:
            table = copies.get(entry.name)
            summary = figure.summaries.get(entry.name)
        if table is None:
            raise WorkbookError(f"{sheet}!{cell(RUNS_ROW + 2 + i, PLOT_COL)}: run '{entry.name}' is "
                                "flagged but neither its sheet nor a copy of its data exists")
        tables.append(plotted_copy(table))
        summaries[entry.name] = summary or {}
    figure.tables, figure.summaries = tables, summaries
    return figure_spec(figure)


def delete_spec(kind: str, cells: Cells) -> SheetSpec:
    """Delete: the figure sheet without figures (every Plot flag cleared, as the thesis's Delete)."""
    return plot_spec(kind, cells, names=[])


def export_cells(cells: Cells, template_sheet: str, template_grid: Grid, used_columns: int,
                 comment: str, when: datetime) -> dict[tuple[int, int], str | float]:
    """Export: (row, col) -> value of every new cell of the template's hardpoint sheet.

    ``used_columns`` is the last column holding anything (cells, merged cells, pictures);
    the export goes one blank column to its right. Input's hardpoints must be exactly the
    template's codes, so an export is a complete hardpoint set.
    """
    data = read_input(cells.grid(INPUT))
    table = hardpoints_from_grid(template_grid, template_sheet)
    points = cevt_points(data)
    check_complete(table, points, f"{INPUT} -> {template_sheet}: ")
    return hardpoint_columns(table, points, comment, when, used_columns + 2)
