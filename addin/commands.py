"""Headless commands: what the thesis's buttons do, on workbook files.

=============================  =================================================
``read_command``               template hardpoints -> Input (creates the tool file)
``vertical_command``           Input -> engine.vertical -> new run sheet
``steering_command``           Input -> engine.steering -> new run sheet
``roll_command``               Input -> engine.roll (both wheels) -> new run sheet
``map_command``                Input -> engine.bump_steer_map -> new run sheet
``plot_command``               flagged (or named) runs -> figure sheets
``export_command``             Input hardpoints -> template (lossless, addin.templateio.export)
``run_command``                read + vertical + steering + roll + map + plot into a new file
``sensitivity_command``        Input -> engine.sensitivity -> the Sensitivity sheet
``targets_command``            Targets + Input -> engine.solve_targets -> new proposal sheet
``apply_command``              a proposal sheet's hardpoints -> Input (changed cells only)
=============================  =================================================

A template's hardpoint sheet is found by ``addin.templateio.template.choose_sheet`` (the
``sheet`` argument, ``--sheet`` on the command line, chooses it); a design that is not
steered (a rear axle's toe link) has no steering run: ``steering_command`` refuses it and
``run_command`` leaves it out with a note.

Every command holds the workbook's lock (``addin.safe_write``) while it loads the workbook,
rebuilds the charts openpyxl forgot on load from the sheets' own tables, changes it in
memory and saves it with ``save_workbook`` (temporary file, then replace), so concurrent
commands on one file take turns. A bad input raises ``WorkbookError`` before anything is
written.
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import datetime
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

import openpyxl
from openpyxl.workbook import Workbook

import engine

from addin import actions, safe_write
from addin.sheets import suspension as types
from addin.errors import WorkbookError
from addin.sheets.figures import FIGURE_SHEETS, read_figure
from addin.sheets.cell_writer import fast_cells
from addin.sheets.render_openpyxl import render_sheet, restore_charts
from addin.templateio.template import HardpointTable, not_readable, read_template, sheet_grid
from addin.sheets.toolbook import INPUT, cover_spec, input_spec, read_input
from engine.records import record

if TYPE_CHECKING:   # export_command imports it: no other command needs the export module
    from addin.templateio.export import ExportResult

TEMPLATES = Path(__file__).resolve().parent.parent / "templates"
EXAMPLE_TEMPLATE = TEMPLATES / "example_template.xlsx"
TOOL_XLSM = TEMPLATES / "SuspensionKinematics.xlsm"   # built by python -m addin.build
TOOL_SUFFIXES = (".xlsx", ".xlsm")
STEER_MODES = tuple(engine.STEER_MODES)   # "ground", "thesis"
RUN_ORDER = ("vertical", "steering", "roll", "map")     # the runs of ``suskin run``

Progress = Callable[[str], None]


def _quiet(_: str) -> None:
    """Progress sink that shows nothing."""


@record(frozen=True)
class RunResult:
    """A finished run: its sheet name, kind, solve time and how it ended."""

    name: str
    kind: str
    seconds: float
    steps: int
    stopped: dict | None


# --- workbook files -------------------------------------------------------------------

def new_tool_workbook() -> Workbook:
    """A fresh tool workbook: Cover, Input (default settings, no hardpoints), figures,
    Sensitivity and Targets (``actions.blank_sheets``)."""
    wb = Workbook()
    wb.remove(wb.active)
    for spec in [cover_spec(), input_spec({}, [])] + actions.blank_sheets():
        render_sheet(wb, spec)
    return wb


def load_tool_workbook(path: Path, charts: bool = True) -> Workbook:
    """Open a tool workbook (.xlsx, or .xlsm keeping its VBA) and rebuild its charts
    (``charts=False``: to read it only, nothing rebuilt)."""
    path = Path(path)
    if not path.is_file():
        raise WorkbookError(f"{path}: file not found")
    try:
        wb = openpyxl.load_workbook(path, keep_vba=path.suffix.lower() == ".xlsm")
    except OSError as exc:
        raise WorkbookError(f"{path}: cannot open the file ({exc.strerror or exc})") from None
    except Exception as exc:  # openpyxl raises whatever the damaged part makes it raise
        raise not_readable(path, exc) from None
    if INPUT not in wb.sheetnames:
        raise WorkbookError(f"{path}: sheet '{INPUT}' not found - not a tool workbook "
                            f"(make one with: suskin read TEMPLATE {path.name})")
    if charts:
        restore_charts(wb)
    return wb


def tool_suffix(path: Path) -> str:
    """The suffix of a tool workbook file, ``.xlsx`` or ``.xlsm``; anything else is refused."""
    suffix = Path(path).suffix.lower()
    if suffix not in TOOL_SUFFIXES:
        raise WorkbookError(f"{path}: a tool workbook is an .xlsx or .xlsm file")
    return suffix


def new_tool_file(path: Path) -> Workbook:
    """The workbook a new tool file starts from: the built macro-enabled tool workbook
    (buttons, VBA) for an .xlsm, a fresh headless one for an .xlsx."""
    if tool_suffix(path) == ".xlsx":
        return new_tool_workbook()
    if not TOOL_XLSM.is_file():
        raise WorkbookError(f"{path}: the macro-enabled tool workbook {TOOL_XLSM.name} is not "
                            "installed (python -m addin.build makes it); use an .xlsx name")
    return load_tool_workbook(TOOL_XLSM)


def save_workbook(wb: Workbook, path: Path) -> None:
    """Save ``wb`` to ``path`` through ``addin.safe_write`` (lock, temporary file, replace;
    refused for a read-only file, a folder, a file open in Excel, ...). An .xlsm keeps the
    VBA project loaded with ``keep_vba``. Plain cells are written by
    ``sheets.cell_writer.fast_cells`` (the same bytes as openpyxl's writer, faster)."""
    with fast_cells():
        safe_write.replace(path, lambda tmp: wb.save(tmp))


# --- in-memory operations ---------------------------------------------------------------

def apply_template(wb: Workbook, table: HardpointTable, source: str, cells: actions.Cells | None = None) -> None:
    """Put a template's hardpoints into Input (redrawn), keeping the settings typed there
    except those the template gives (its suspension type and options, ...); the Cover
    says what was read; a tool sheet the workbook lacks (one added in a later version) is
    added (``actions.read_specs``, as the Read button). ``cells``: ``snapshot(wb)``, if
    already taken."""
    for spec in actions.read_specs(table, cells or snapshot(wb), source):
        render_sheet(wb, spec)


def snapshot(wb: Workbook) -> actions.Cells:
    """The values of every sheet of ``wb`` (what the button logic reads), each sheet read
    when first asked for (``actions.LazyGrids``)."""
    return actions.Cells(actions.LazyGrids({ws.title: partial(sheet_grid, ws) for ws in wb.worksheets}))


def add_run(wb: Workbook, kind: str, comment: str = "", mode: str | None = None,
            clock: Callable[[], datetime] = datetime.now, cells: actions.Cells | None = None) -> RunResult:
    """Solve Input's design (``kind`` vertical, steering, roll or map), add its run sheet
    and list it on its figure sheet - the same layouts as the buttons of that name draw.
    ``mode``: steering mode (default: Input's steer_mode setting). ``cells``: the
    workbook's ``snapshot`` when the caller has one (runs in a row); the sheets drawn are
    put into it, so it stays the workbook's values (without one, the new sheets are not
    read back: nothing reads them)."""
    outcome = actions.run_outcome(kind, comment, cells or snapshot(wb), clock(), mode)
    for spec in outcome.specs:
        ws = render_sheet(wb, spec)
        if cells is not None:
            cells.grids[spec.name] = sheet_grid(ws)
    return RunResult(outcome.name, kind, outcome.seconds, outcome.steps, outcome.stopped)


def plot_runs(wb: Workbook, names: list[str] | None = None,
              kinds: list[str] | None = None) -> dict[str, list[str]]:
    """Redraw figure sheets for their flagged runs; returns kind -> plotted runs.

    ``names``: set the Plot flags to exactly these runs first (``[]`` clears every flag,
    the thesis's Delete); only the figure sheets that list one of them are redrawn, so
    plotting steering runs leaves the Vertical figure as it was. ``kinds``: redraw only
    these figure sheets.
    """
    kinds = [kind for kind, sheet in FIGURE_SHEETS.items()
             if sheet in wb.sheetnames and (kinds is None or kind in kinds)]
    cells = snapshot(wb)   # each figure sheet read once, here and for its plot
    listed = {kind: {r.name for r in read_figure(kind, cells.grid(FIGURE_SHEETS[kind])).runs}
              for kind in kinds}
    if names:
        unknown = [n for n in names if not any(n in runs for runs in listed.values())]
        if unknown:
            raise WorkbookError(f"run '{unknown[0]}' is not in the run list of "
                                f"{' or '.join(FIGURE_SHEETS[k] for k in kinds)}")
        kinds = [kind for kind in kinds if listed[kind] & set(names)]
    plotted = {}
    for kind in kinds:
        ws = render_sheet(wb, actions.plot_spec(kind, cells, names))
        plotted[kind] = [r.name for r in read_figure(kind, sheet_grid(ws)).runs if r.plot]
    return plotted


# --- commands on files -----------------------------------------------------------------

def read_command(template: Path, tool: Path, sheet: str | None = None) -> HardpointTable:
    """``suskin read``: template hardpoints into the tool's Input (new file if absent:
    an .xlsm name gets the macro-enabled tool workbook with its buttons). ``sheet``: the
    template's sheet (default: found, Input's template_sheet first)."""
    tool_suffix(tool)
    with safe_write.locked(tool):
        wb = load_tool_workbook(tool) if Path(tool).exists() else new_tool_file(tool)
        cells = snapshot(wb)
        table = read_template(template, sheet, prefer=actions.template_preference(cells))
        apply_template(wb, table, Path(template).name, cells)
        save_workbook(wb, tool)
    return table


def vertical_command(tool: Path, comment: str = "",
                     clock: Callable[[], datetime] = datetime.now) -> RunResult:
    """``suskin vertical``: a vertical run of Input's design onto a new run sheet."""
    return _add_run_command(tool, "vertical", comment, None, clock)


def steering_command(tool: Path, comment: str = "", mode: str | None = None,
                     clock: Callable[[], datetime] = datetime.now) -> RunResult:
    """``suskin steering``: a steering run of Input's design onto a new run sheet (refused,
    naming Input's cell, for a design that is not steered)."""
    return _add_run_command(tool, "steering", comment, mode, clock)


def roll_command(tool: Path, comment: str = "",
                 clock: Callable[[], datetime] = datetime.now) -> RunResult:
    """``suskin roll``: a roll run (both wheels, opposite travel) onto a new run sheet."""
    return _add_run_command(tool, "roll", comment, None, clock)


def map_command(tool: Path, comment: str = "",
                clock: Callable[[], datetime] = datetime.now) -> RunResult:
    """``suskin map``: a bump-steer map (wheel travel x rack positions) onto a new run sheet."""
    return _add_run_command(tool, "map", comment, None, clock)


def _add_run_command(tool: Path, kind: str, comment: str, mode: str | None,
                     clock: Callable[[], datetime]) -> RunResult:
    """Load, solve, add the run sheet, save - holding the tool's lock throughout, so a
    concurrent command's run is read back in and both runs are kept. ``mode``: the
    steering mode (None: Input's steer_mode, as the buttons take it and record it)."""
    with safe_write.locked(tool):
        wb = load_tool_workbook(tool)
        result = add_run(wb, kind, comment, mode=mode, clock=clock)
        save_workbook(wb, tool)
    return result


def plot_command(tool: Path, runs: list[str] | None = None,
                 kinds: list[str] | None = None) -> dict[str, list[str]]:
    """``suskin plot``: redraw the figure sheets (``runs`` sets the Plot flags first;
    ``kinds``: only these figures)."""
    with safe_write.locked(tool):
        wb = load_tool_workbook(tool)
        plotted = plot_runs(wb, runs, kinds)
        save_workbook(wb, tool)
    return plotted


def export_command(tool: Path, template: Path, comment: str = "",
                   clock: Callable[[], datetime] = datetime.now, sheet: str | None = None) -> ExportResult:
    """``suskin export``: Input's hardpoints into the template's next free columns, on
    ``sheet`` (default: Input's template_sheet, else the sheet of Input's suspension type,
    else found as Read finds it)."""
    from addin.templateio.export import export_hardpoints
    wb = load_tool_workbook(tool, charts=False)     # Input is all it reads
    data = read_input(sheet_grid(wb[INPUT]))
    return export_hardpoints(Path(template), actions.cevt_points(data), comment, clock(), sheet,
                             actions.export_preference(data))


def sensitivity_command(tool: Path, clock: Callable[[], datetime] = datetime.now) -> str:
    """``suskin sensitivity``: the Sensitivity sheet for Input's design (its tolerances
    kept); returns the summary line."""
    with safe_write.locked(tool):
        wb = load_tool_workbook(tool)
        spec, summary = actions.sensitivity_outcome(snapshot(wb), clock())
        render_sheet(wb, spec)
        save_workbook(wb, tool)
    return summary


def targets_command(tool: Path, comment: str = "",
                    clock: Callable[[], datetime] = datetime.now) -> actions.ProposalOutcome:
    """``suskin targets``: solve the Targets sheet's problem for Input's design; a new
    proposal sheet (Input stays as it is)."""
    with safe_write.locked(tool):
        wb = load_tool_workbook(tool)
        outcome = actions.targets_outcome(comment, snapshot(wb), clock())
        for spec in outcome.specs:
            render_sheet(wb, spec)
        save_workbook(wb, tool)
    return outcome


def apply_command(tool: Path, run: str) -> tuple[str, list[str]]:
    """``suskin apply``: the proposal ``run``'s hardpoints (and static settings) into
    Input, only the cells that change; returns (proposal, changes in words)."""
    with safe_write.locked(tool):
        wb = load_tool_workbook(tool)
        name, writes, changes = actions.apply_cells(run, snapshot(wb))
        ws = wb[INPUT]
        for (row, col), value in writes.items():
            ws.cell(row=row, column=col).value = value
        if writes:
            save_workbook(wb, tool)
    return name, changes


def run_command(template: Path | None, output: Path, comment: str = "",
                mode: str | None = None, progress: Progress = _quiet,
                clock: Callable[[], datetime] = datetime.now, sheet: str | None = None) -> list[RunResult]:
    """``suskin run``: read + every run kind (vertical, steering, roll, map) + figures into a
    new results workbook (a design that is not steered: no steering run, and a progress
    line says so).

    Every input is checked before the first progress line: the output file, the
    template, the design and the comment; a bad one raises WorkbookError alone. Progress
    lines are numbered ``[1/5] ...``.
    """
    template = Path(template) if template else EXAMPLE_TEMPLATE
    output = Path(output)
    if output.suffix.lower() != ".xlsx":
        raise WorkbookError(f"{output}: the results workbook must be an .xlsx file")
    real = safe_write.writable_target(output)
    if real.exists() and template.exists() and real.samefile(template):
        raise WorkbookError(f"{output}: the results workbook would replace the template; "
                            "choose another -o file")
    table = read_template(template, sheet)
    wb = new_tool_workbook()
    apply_template(wb, table, template.name)
    cells = snapshot(wb)
    _, design = actions.check_run_input(comment, cells)
    kinds = [kind for kind in RUN_ORDER if design.steered or kind != "steering"]
    steps = iter(range(1, len(kinds) + 4))
    total = len(kinds) + 3     # read, the runs, figures, save

    def step(text: str) -> None:
        progress(f"[{next(steps)}/{total}] {text}")
    step(f"read {len(table.rows)} hardpoints from {template.name}, sheet '{table.sheet}' "
         f"({types.words(design.suspension, design.axle)})")
    if not design.steered:
        progress("  no steering run: the design is not steered (steered = no: a toe link)")
    runs = []
    for kind in kinds:
        step(f"{kind} run")
        runs.append(add_run(wb, kind, comment, mode=mode, clock=clock, cells=cells))
    step("figures")
    plot_runs(wb, [r.name for r in runs])
    step(f"saving {output.name}")
    save_workbook(wb, output)
    return runs
