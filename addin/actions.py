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

Every click starts a fresh Python, so the layouts of the design assistance (Sensitivity,
Targets, proposals) and of the template export are imported inside
the functions that use them: a run, plot or read click does not load them.
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable, MutableMapping
from datetime import datetime

import engine
from engine.frames import from_iso, to_iso
from engine.records import record
from engine.sensitivity import SETTING_PARAMETERS, default_tolerance
from addin.errors import WorkbookError
from addin.sheets import suspension as types
from addin.sheets.figures import (FIGURE_SHEETS, PLOT_COL, RUNS_ROW, Figure, RunEntry, figure_spec,
                                  plotted_copy, read_figure, run_summary)
from addin.sheets.kinds import SOLVERS
from addin.sheets.runsheet import (DERIVED_NAMES, Run, describe_changes, previous_run, read_run_inputs,
                                   run_sheet_name, run_sheet_spec)
from addin.sheets.spec import SheetSpec, cell, parse_cell
from addin.sheets.tables import Grid, find_marker, read_data_tables
from addin.templateio.template import HardpointTable, cell_text, hardpoints_from_grid
from addin.sheets.toolbook import (INPUT, SETTINGS, InputData, cover_design, cover_spec, input_spec, raw_settings,
                                   read_input, template_settings)


class LazyGrids(MutableMapping):
    """Sheet name -> grid of the sheets a workbook has now, in sheet order, each sheet's
    values read (``readers[name]()``) on first use: a run reads Input, its figure sheet and
    its previous run, not every run sheet of a long-used tool workbook. Used by the
    headless commands (openpyxl) and by the Excel buttons (xlwings, where each sheet read
    is a round trip to Excel). The sheets are those of this moment: a sheet drawn anew
    later does not change what this mapping gives; a grid put in (``grids[name] = grid``)
    is kept. The rule for callers: read every sheet you will change in place before
    writing to it (Apply reads Input before it writes Input's cells; every button works
    out all it writes from these cells first)."""

    def __init__(self, readers: dict[str, Callable[[], Grid]]):
        self._readers = dict(readers)
        self._grids: dict = {}

    def __getitem__(self, name: str):
        if name not in self._grids:
            self._grids[name] = self._readers[name]()
        return self._grids[name]

    def __contains__(self, name) -> bool:     # without reading the sheet
        return name in self._readers

    def __setitem__(self, name: str, grid) -> None:
        self._readers.setdefault(name, None)
        self._grids[name] = grid

    def __delitem__(self, name: str) -> None:
        del self._readers[name]
        self._grids.pop(name, None)

    def __iter__(self):
        return iter(self._readers)

    def __len__(self) -> int:
        return len(self._readers)


@record
class Cells:
    """The values of a workbook's sheets at one moment: sheet name -> grid (a dict, or
    ``LazyGrids`` reading each sheet when first asked for)."""

    grids: MutableMapping[str, Grid]

    @property
    def names(self) -> list[str]:
        return list(self.grids)

    def grid(self, sheet: str) -> Grid:
        if sheet not in self.grids:
            raise WorkbookError(f"sheet '{sheet}' not found - click Read first to set up "
                                "the tool sheets in this workbook")
        return self.grids[sheet]


@record(frozen=True)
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


def read_settings(table: HardpointTable, cells: Cells) -> dict:
    """Input's settings after Read: those typed there, with the template's
    (``toolbook.template_settings``: the suspension type and options, the sheet, and what
    the sheet states) in their place."""
    kept = ({key: value for key, (value, _) in raw_settings(cells.grid(INPUT)).items()}
            if INPUT in cells.grids else {})
    return {**kept, **template_settings(table)}


def read_specs(table: HardpointTable, cells: Cells, source: str) -> list[SheetSpec]:
    """Read: the template's hardpoints into Input, keeping the settings typed there except
    those the template gives (``read_settings``); the Cover says what was read.

    A workbook without an Input sheet gets the whole tool (Cover, Input, figure sheets,
    Sensitivity, Targets), which is how the add-in's Read works on any open workbook; a
    missing one of those sheets is added again.
    """
    settings = read_settings(table, cells)
    specs = [cover_spec(cover_design(table, settings, source)),
             input_spec(settings, table.rows, source=source)]
    return specs + [spec for spec in blank_sheets() if spec.name not in cells.grids]


def blank_sheets() -> list[SheetSpec]:
    """The tool's sheets after Input as a new tool workbook holds them: the figure sheets
    without runs, Sensitivity before its first computation, Targets with the example."""
    from addin.sheets.sensitivity import empty_spec as empty_sensitivity_spec
    from addin.sheets.targets import targets_spec
    return ([figure_spec(Figure(kind, [], [])) for kind in FIGURE_SHEETS]
            + [empty_sensitivity_spec(), targets_spec()])


def template_preference(cells: Cells) -> tuple[str | None, ...]:
    """The template sheet Read looks for first: Input's template_sheet (if Input has one)."""
    if INPUT not in cells.grids:
        return ()
    value = raw_settings(cells.grid(INPUT)).get("template_sheet", (None, ""))[0]
    return (str(value).strip(),) if value not in (None, "") else ()


def export_preference(data: InputData) -> tuple[str | None, ...]:
    """The template sheets Export looks for first: Input's template_sheet, then the CEVT
    sheet of Input's suspension type and axle ("HP list Rear DW Current")."""
    return (data.template_sheet, types.template_sheet(data.suspension, data.axle))


def not_steered(cells: Cells, design: engine.Design) -> WorkbookError:
    """The refusal of a steering run for a design that is not steered, naming Input's cell."""
    raw = raw_settings(cells.grid(INPUT))
    ref = raw.get("steered", raw.get("axle", (None, "")))[1]
    where = f"{INPUT}!{ref} (steered)" if ref else INPUT
    return WorkbookError(f"{where}: no steering run - the design is a {types.words(design.suspension, design.axle)} "
                         "with a toe link (steered = no: hp14 is fixed to the body, there is no rack)")


def input_design(cells: Cells) -> tuple[InputData, engine.Design]:
    """Input's data and the engine's design built from it; errors name Input's cells."""
    grid = cells.grid(INPUT)
    data = read_input(grid)
    try:
        return data, engine.load_design(data.design_dict())
    except engine.DesignError as exc:
        raise WorkbookError(input_error(exc, grid)) from None


_SETTING = re.compile(r"^settings? (\w+)")


def input_error(error: engine.DesignError, grid: Grid) -> str:
    """The engine's message about Input's design, naming the cell of the setting it is
    about ("Input!B24 (roll_deg): 20 must be ..."), else the sheet."""
    text = str(error)
    match = _SETTING.match(text)
    found = raw_settings(grid).get(match.group(1)) if match else None
    if found is None:
        return f"{INPUT}: {text}"
    return f"{INPUT}!{found[1]} ({match.group(1)}){text[match.end():]}"


def check_run_input(comment: str, cells: Cells) -> tuple[InputData, engine.Design]:
    """Everything a run checks before solving (the comment, Input's settings and
    hardpoints, the design), so a command can refuse before it shows any progress;
    ``input_design``'s (data, design)."""
    cell_text(comment, "comment")
    return input_design(cells)


def _changes(kind: str, cells: Cells, figure: Figure, frame: str, settings: dict,
             points: dict) -> tuple[str | None, list[str]]:
    """(previous run of ``kind``, what changed since it): the last run in the figure's
    run list (else in workbook order) whose sheet still exists."""
    plotted = [r.name for r in figure.runs]
    listed = set(plotted)
    names = [n for n in cells.names if n not in listed] + plotted   # searched from the end
    previous = previous_run(cells.grids, names, kind)
    if previous is None:
        return None, []
    before = read_run_inputs(cells.grids[previous])
    old_frame = str(before[0].get("frame") or frame)

    def to_now(xyz):
        return tuple(float(v) for v in from_iso(to_iso(xyz, old_frame), frame))
    return previous, describe_changes(before, (settings, points),
                                      to_now if old_frame != frame else None)


def setting_rows(data: InputData, mode: str, design: engine.Design) -> list[tuple[str, object, str, str]]:
    """Input's settings as a run sheet lists them: (label, value, unit, key); rack
    positions as typed on Input, a setting Input lacks (a sheet made before it existed)
    with the value ``design`` (its engine design) takes, and the design's type and options
    as the engine resolved them."""
    words = {"frame": data.frame, "steer_mode": mode, "suspension": design.suspension, "axle": design.axle,
             "steered": "yes" if design.steered else "no", **design.options,
             "template_sheet": data.template_sheet}
    defaults = design.settings
    return [(s.label, words.get(s.key, data.typed.get(s.key, data.settings.get(s.key, getattr(defaults, s.key, None)))),
             s.unit, s.key) for s in SETTINGS]


def run_outcome(kind: str, comment: str, cells: Cells, finished: datetime,
                mode: str | None = None) -> RunOutcome:
    """A run of ``kind`` (vertical, steering, roll, map): solve Input's design; its run
    sheet and the updated figure sheet.

    ``mode``: the steering mode (default: Input's ``steer_mode``). An empty ``comment``
    becomes the list of changes since the previous run of the same kind.
    """
    cell_text(comment, "comment")
    data, design = input_design(cells)
    if kind == "steering" and not design.steered:
        raise not_steered(cells, design)
    mode = mode or data.steer_mode
    figure = read_figure(kind, cells.grids.get(FIGURE_SHEETS[kind], []))  # a deleted one comes back
    try:
        start = time.perf_counter()
        res = SOLVERS[kind](design, mode)
        seconds = time.perf_counter() - start
    except engine.DesignError as exc:
        raise WorkbookError(input_error(exc, cells.grid(INPUT))) from None
    result = res.to_dict()
    names = {row.code: row.name for row in data.table.rows}
    settings = setting_rows(data, mode, design)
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
        setup=types.tag(design.suspension, design.axle), setup_text=types.describe(design),
    )
    figure.runs.append(RunEntry(run.name, comment, False, f"{finished:%Y-%m-%d}"))
    steps = len(run.steps["residual_mm"])
    stopped = result.get("stopped")
    summary = f"{run.name}: {kind} run, {steps} steps" + (f"; stopped early: {stopped['reason']}" if stopped else "")
    return RunOutcome(run.name, [run_sheet_spec(run), figure_spec(figure)], summary, seconds, steps, stopped)


def figure_kind(sheet: str) -> str:
    """The kind of the figure sheet ``sheet``; refused for any other sheet."""
    for kind, name in FIGURE_SHEETS.items():
        if name == sheet:
            return kind
    names = [f"'{name}'" for name in FIGURE_SHEETS.values()]
    raise WorkbookError(f"'{sheet}' is not a figure sheet: select {', '.join(names[:-1])} or {names[-1]} first")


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
    from addin.templateio.export import check_complete, hardpoint_columns
    data = read_input(cells.grid(INPUT))
    table = hardpoints_from_grid(template_grid, template_sheet)
    points = cevt_points(data)
    check_complete(table, points, f"{INPUT} -> {template_sheet}: ")
    return hardpoint_columns(table, points, comment, when, used_columns + 2)


# --- design assistance: the Sensitivity sheet, Solve targets, Apply proposal --------------

def _coordinates(data: InputData) -> tuple[list[str], dict[str, str], dict[str, float]]:
    """Input's coordinates in its order ("hp3.x", ..., then the static camber and toe),
    code -> name, and coordinate -> value as on Input."""
    order = [f"{r.code}.{a}" for r in data.table.rows for a in "xyz"] + list(SETTING_PARAMETERS)
    values = {f"{r.code}.{a}": v for r in data.table.rows for a, v in zip("xyz", r.xyz)}
    values.update({k: float(data.settings[k]) for k in SETTING_PARAMETERS if k in data.settings})
    return order, {r.code: r.name for r in data.table.rows}, values


def sensitivity_outcome(cells: Cells, finished: datetime) -> tuple[SheetSpec, str]:
    """Sensitivity: the Sensitivity sheet for Input's design (the tolerances typed on the
    present sheet kept), and a one-line summary."""
    from addin.sheets.sensitivity import SHEET as SENSITIVITY_SHEET
    from addin.sheets.sensitivity import Sensitivity, listed, read_tolerances, sensitivity_spec
    from addin.sheets.sensitivity import columns as sensitivity_columns
    data, design = input_design(cells)
    typed = read_tolerances(cells.grids.get(SENSITIVITY_SHEET, []))
    try:
        res = engine.sensitivity(design, data.steer_mode)
    except engine.DesignError as exc:
        raise WorkbookError(f"{INPUT}: {exc}") from None
    order, names, values = _coordinates(data)
    tolerances = {c: typed.get(c, default_tolerance(c)) for c in res.coordinates}
    sens = Sensitivity(res, order, names, values, tolerances, finished, design.side_name)
    shown, _ = sensitivity_columns(sens)
    rows, idle = listed(sens, shown)
    summary = (f"sheet '{SENSITIVITY_SHEET}': {len(shown)} values x {len(rows)} coordinates"
               + (f" ({len(idle)} more move nothing)" if idle else ""))
    toe = next((c for c in shown if (c.of, c.key) == ("gains", "toe_deg")), None)
    if toe is not None and toe.levers(order):
        name, entry = toe.levers(order)[0]
        summary += f"; strongest lever of the toe gain: {name} {entry:+.3g} deg/m per mm"
    return sensitivity_spec(sens), summary + ("" if res.success else f"; INCOMPLETE: {res.message}")


@record(frozen=True)
class ProposalOutcome:
    """Solve targets: the proposal sheet, a summary and the engine's result."""

    name: str
    specs: list[SheetSpec]
    summary: str
    result: engine.TargetResult


def targets_outcome(comment: str, cells: Cells, finished: datetime) -> ProposalOutcome:
    """Solve targets: the targets and free coordinates of the Targets sheet for Input's
    design; a new proposal sheet. Input is not changed."""
    from addin.sheets.proposal import Proposal, headline, proposal_name, proposal_spec
    from addin.sheets.targets import SHEET as TARGETS_SHEET
    from addin.sheets.targets import read_problem
    cell_text(comment, "comment")
    data, design = input_design(cells)
    targets, free, options = read_problem(cells.grid(TARGETS_SHEET), design)
    try:
        res = engine.solve_targets(design, targets, free, options)
        runs = (engine.vertical(design).to_dict(), engine.vertical(res.design).to_dict())
    except engine.DesignError as exc:
        raise WorkbookError(f"{TARGETS_SHEET}: {exc}") from None
    name = proposal_name(finished, cells.names)
    _, names, _ = _coordinates(data)
    proposal = Proposal(name, comment, finished, data.frame, design.side_name, res, free,
                        {r.code: r.xyz for r in data.table.rows}, names, setting_rows(data, data.steer_mode, design), runs)
    summary = f"proposal '{name}': {'met' if res.success else 'NOT MET'} - {res.message}; {headline(proposal)}"
    return ProposalOutcome(name, [proposal_spec(proposal)], summary, res)


def latest_proposal(cells: Cells) -> str:
    """The last proposal sheet of the workbook (sheet order); WorkbookError if there is none."""
    from addin.sheets.proposal import HARDPOINTS_MARKER as PROPOSAL_HARDPOINTS
    for name in reversed(cells.names):
        if find_marker(cells.grids[name], PROPOSAL_HARDPOINTS):
            return name
    raise WorkbookError("no proposal sheet in this workbook yet: click Solve targets (suskin targets TOOL) first")


def apply_cells(name: str, cells: Cells) -> tuple[str, dict[tuple[int, int], float], list[str]]:
    """Apply proposal: (the proposal sheet, (row, col) -> value of every Input cell that
    changes, the changes in words "hp14 z 271.5 -> 277.632") for the proposal ``name``
    (blank: the last one): its coordinates and static settings. Only differing cells
    are written."""
    from addin.sheets.proposal import read_proposal
    name = name.strip() or latest_proposal(cells)
    sheet = next((n for n in cells.names if n.strip().casefold() == name.casefold()), name)
    proposal = read_proposal(sheet, cells.grids.get(sheet))
    grid = cells.grid(INPUT)
    data = read_input(grid)
    if data.frame != proposal.frame:
        raise WorkbookError(f"{INPUT}: the frame is {data.frame}, proposal '{sheet}' is in {proposal.frame}: set "
                            f"the frame back to {proposal.frame}, or solve the targets again")
    rows = {r.code: r for r in data.table.rows}
    missing = [code for code in proposal.hardpoints if code not in rows]
    if missing:
        raise WorkbookError(f"{INPUT}: hardpoint {', '.join(missing)} of proposal '{sheet}' is not on Input")
    writes, changes = {}, []
    for code, xyz in proposal.hardpoints.items():
        row = rows[code]
        for axis, col, old, new in zip("xyz", data.table.xyz_cols, row.xyz, xyz):
            if new != old:
                writes[(row.row, col)] = new
                changes.append(f"{code} {axis} {old:g} -> {new:.6g}")
    raw = raw_settings(grid)
    for key, new in proposal.settings.items():
        old, ref = data.settings[key], raw[key][1]
        if new != old:
            writes[parse_cell(ref)] = new
            changes.append(f"{key} {old:g} -> {new:.6g}")
    return sheet, writes, changes
