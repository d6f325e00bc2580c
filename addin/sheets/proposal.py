"""Proposal sheets ("13 05 01 t"): what Solve targets proposes, and everything needed to
apply it or go back.

Layout (rows 1-5 stay in view; the tables left, the charts right of them)::

    A1 title | A2 date, wheel, comment, how to apply | A3 the solver's result (met, or
    which target was missed and by how much) | A4 the frame | A5 the move in one line
    ("Move hp14.z +6.132 mm (Tie rod inner Z 271.5 -> 277.632)")
    A7  "Proposed changes": per free coordinate its value on Input, the proposal, the
        change, the bounds and whether it stopped at one
    then "Targets: achieved": per target (a curve: per travel) the target, before, after,
        after - target, tolerance, met
    then "Side effects (vertical run)": each characteristic at design and its gain,
        before, after and the change
    then "Proposal hardpoints": per code of Input the proposal's X, Y, Z and Input's
        values when it was solved (to go back); Apply proposal copies the proposal's
    right: "Charts": the vertical run's graphs with the curves of Input (before) and of
        the proposal (after) overlaid; right of them the two per-step tables they draw

Every number is in the frame of Input (a characteristic along X or Y in that frame's
sign, ``kinds.Quantity.axis``). The sheet is found again by the "Proposal hardpoints"
table and its key cells (``PROPOSAL_KEY``, the frame); Input is never changed by
writing one.
"""

from __future__ import annotations

import math
from datetime import datetime

import engine
from engine.records import record
from engine.sensitivity import UNITS_AND_LABELS

from addin.errors import WorkbookError
from addin.sheets.charts import RUN_GRID, chart_specs
from addin.sheets.figures import plotted_copy
from addin.sheets.kinds import FRAME_NAMES, RUN_KINDS, gain_format, quantity
from addin.sheets.layout import fit
from addin.sheets.runsheet import Run, design_table, frame_line, results_table, unique_sheet_name
from addin.sheets.sensitivity import sign_text
from addin.sheets.spec import Block, SheetSpec, Value, cell, column_letter
from addin.sheets.tables import CHARTS_MARKER, Grid, KeyedTable, find_marker, read_keyed_table, side_by_side

LETTER = "t"
CHANGES_MARKER = "Proposed changes"
ACHIEVED_MARKER = "Targets: achieved"
EFFECTS_MARKER = "Side effects (vertical run)"
HARDPOINTS_MARKER = "Proposal hardpoints"
PROPOSAL_KEY = "proposal"
HEAD_ROWS = 5
TABLES_ROW = 7
META_COL = 4              # the key cells of the hardpoint table: its marker row, from column D
XYZ = ("x", "y", "z")
BEFORE = tuple(f"input_{a}" for a in XYZ)


@record(frozen=True)
class Proposal:
    """A solved target problem and what the sheet shows of it.

    ``result``: engine.TargetResult; ``free``: coordinate -> [lower, upper] offsets;
    ``before``: code -> (x, y, z) of Input when it was solved and ``names`` code -> name
    (Input's frame); ``settings``: Input's setting rows (label, value, unit, key) as a
    run sheet lists them; ``runs``: the vertical result dicts of Input and the proposal.
    """

    name: str
    comment: str
    finished: datetime
    frame: str
    side: str
    result: engine.TargetResult
    free: dict[str, list[float]]
    before: dict[str, tuple[float, float, float]]
    names: dict[str, str]
    settings: list[tuple[str, Value, str, str]]
    runs: tuple[dict, dict]

    @property
    def setting(self) -> dict[str, Value]:
        return {key: value for _, value, _, key in self.settings}


def proposal_name(finished: datetime, taken) -> str:
    """"13 05 01 t", numbered when taken."""
    return unique_sheet_name(f"{finished:%H %M %S} {LETTER}", taken)


def _value_now(p: Proposal, coordinate: str) -> float:
    if "." not in coordinate:                       # a static setting
        return float(p.setting[coordinate])
    code, axis = coordinate.split(".")
    return float(p.before[code][XYZ.index(axis)])


def _unit(coordinate: str) -> str:
    return "mm" if "." in coordinate else "deg"


def _bound_note(offset: float, lo: float, hi: float) -> str:
    near = 1e-9 * (hi - lo)
    if offset <= lo + near:
        return f"at its lower bound {lo:+g}"
    if offset >= hi - near:
        return f"at its upper bound {hi:+g}"
    return ""


def headline(p: Proposal) -> str:
    """"Move hp14.z +6.132 mm (Tie rod inner Z 271.5 -> 277.632)", all free coordinates."""
    parts = []
    for name, offset in p.result.changes.items():
        now = _value_now(p, name)
        code, _, axis = name.partition(".")
        what = f"{p.names.get(code, code)} {axis.upper()}" if axis else name
        parts.append(f"{name} {offset:+.3f} {_unit(name)} ({what} {now:g} -> {now + offset:.6g})")
    return "Move " + "; ".join(parts)


def changes_table(p: Proposal) -> KeyedTable:
    rows, values, plus = [], {k: {} for k in ("input", "proposal", "change", "lower", "upper")}, {}
    for name, offset in p.result.changes.items():
        lo, hi = p.free[name]
        now = _value_now(p, name)
        code = name.split(".")[0]
        what = f"{p.names.get(code, code)} {name.split('.')[1].upper()}" if "." in name else "static setting"
        rows.append((name, [what, _unit(name)]))
        for key, value in (("input", now), ("proposal", now + offset), ("change", offset), ("lower", lo),
                           ("upper", hi)):
            values[key][name] = value
        plus[name] = _bound_note(offset, lo, hi)
    return KeyedTable(CHANGES_MARKER, ("Hardpoint", "Unit"), rows,
                      [("input", "Input now"), ("proposal", "Proposal"), ("change", "Change"),
                       ("lower", "Lower bound"), ("upper", "Upper bound")], values, plus, "Bound")


def achieved_table(p: Proposal) -> tuple[KeyedTable, dict[tuple[str, str], str]]:
    """Targets against before and after (a curve: one row per travel), in the sheet's
    frame; and the number format of each cell."""
    columns = ("target", "before", "after", "error", "tolerance", "met")
    rows, values, plus, formats = [], {k: {} for k in columns}, {}, {}
    for i, row in enumerate(p.result.achieved, start=1):
        q = quantity(row["key"])
        curve = row["of"] == "curve"
        travels = row["travel_mm"] if curve else [None]
        for j, travel in enumerate(travels):
            at = (lambda v: v[j]) if curve else (lambda v: v)
            key = f"{i}:{row['key']}@{row['of']}" + (f"{travel:g}" if curve else "")
            label = UNITS_LABEL.get((row["of"], row["key"]), q.label)
            rows.append((key, [label, row["of"] + (f" at {travel:g} mm" if curve else ""), row["unit"]]))
            for column in ("target", "before", "after", "error"):
                value = at(row[column])
                finite = isinstance(value, (int, float)) and math.isfinite(value)
                values[column][key] = q.in_frame(float(value), p.frame) if finite else None
            values["tolerance"][key] = row["tolerance"]
            met = values["error"][key] is not None and abs(values["error"][key]) <= row["tolerance"]
            values["met"][key] = "yes" if met else "NO"
            plus[key] = sign_text(row["key"], p.frame)
            fmt = gain_format(max(abs(values[c][key] or 0.0) for c in ("target", "before", "after")) or 1.0)
            for column in ("target", "before", "after"):
                formats[(key, column)] = fmt
            formats[(key, "error")] = "0.0E+00"
            formats[(key, "tolerance")] = "General"
    table = KeyedTable(ACHIEVED_MARKER, ("Quantity", "Of", "Unit"), rows,
                       [("target", "Target"), ("before", "Before (Input)"), ("after", "After (proposal)"),
                        ("error", "After - target"), ("tolerance", "Tolerance"), ("met", "Met")],
                       values, plus)
    return table, formats


#: labels of the target kinds' values (engine.sensitivity.UNITS_AND_LABELS by kind)
UNITS_LABEL = {(of, key): label for of, table in (("design", "design"), ("curve", "design"), ("gain", "gains"),
                                                   ("roll", "roll"), ("steering", "steering"))
               for key, (_, label) in UNITS_AND_LABELS[table].items()}


def _run(p: Proposal, which: int) -> Run:
    """The vertical run of Input (0) or of the proposal (1) as a run sheet would hold it."""
    run, comment = (("before", "(Input)"), ("after", f"(proposal {p.name})"))[which]
    return Run(run, "vertical", comment, p.finished, p.frame, p.side, p.settings, [], p.runs[which])


def effects_table(p: Proposal) -> tuple[KeyedTable, dict[tuple[str, str], str]]:
    """At design and gain of every vertical characteristic, before, after and the change."""
    (before, _, fmt0), (after, _, _) = (design_table(run, results_table(run)) for run in (_run(p, 0), _run(p, 1)))
    columns = [(f"{src}_{when}", f"{head}: {when}") for src, head in (("design", "At design"), ("gain", "Gain per m"))
               for when in ("before", "after", "change")]
    values = {key: {} for key, _ in columns}
    formats = {}
    for key, labels in before.rows:
        for src in ("design", "gain"):
            a, b = before.values.get(src, {}).get(key), after.values.get(src, {}).get(key)
            if not isinstance(a, (int, float)) or not isinstance(b, (int, float)):
                continue
            values[f"{src}_before"][key], values[f"{src}_after"][key] = a, b
            values[f"{src}_change"][key] = b - a
            fmt = fmt0.get((key, src), quantity(key).fmt)
            for when in ("before", "after"):
                formats[(key, f"{src}_{when}")] = fmt
            formats[(key, f"{src}_change")] = gain_format(b - a) if src == "gain" else fmt
    rows = [(key, labels) for key, labels in before.rows
            if key != "residual_mm" and any(key in v for v in values.values())]
    return KeyedTable(EFFECTS_MARKER, ("Characteristic", "Unit"), rows, columns, values,
                      {key: quantity(key).plus_in(p.frame) for key, _ in rows}), formats


def hardpoints_table(p: Proposal) -> KeyedTable:
    rows, values, plus = [], {k: {} for k in XYZ + BEFORE}, {}
    for code, now in p.before.items():
        if code not in p.result.hardpoints:
            continue
        new = p.result.hardpoints[code]
        rows.append((code, [p.names.get(code, "")]))
        for axis, a, b in zip(XYZ, now, new):
            values[axis][code], values[f"input_{axis}"][code] = float(b), float(a)
        plus[code] = ", ".join(f"{axis} {b - a:+.3f}" for axis, a, b in zip(XYZ, now, new) if abs(b - a) > 1e-9)
    return KeyedTable(HARDPOINTS_MARKER, ("Name",), rows,
                      [("x", "X"), ("y", "Y"), ("z", "Z"), ("input_x", "Input X"), ("input_y", "Input Y"),
                       ("input_z", "Input Z")], values, plus, "Moved [mm]")


def proposal_spec(p: Proposal) -> SheetSpec:
    """The complete proposal sheet of ``p``."""
    res = p.result
    comment = f" Comment: {p.comment}" if p.comment else ""
    blocks = [
        Block("A1", [[f"Target proposal {p.name}"]], "title", fit=False),
        Block("A2", [[f"Finished {p.finished:%Y-%m-%d %H:%M:%S}, {p.side} wheel. Input is not changed: Apply "
                      f"proposal (suskin apply TOOL '{p.name}') copies the proposal hardpoints into Input; "
                      f"Input's values when it was solved are listed beside them, to go back.{comment}"]],
              fit=False),
        Block("A3", [[("Met: " if res.success else "NOT MET: ") + res.message]],
              "good" if res.success else "warning", fit=False),
        Block("A4", [[frame_line(p.frame)]], "note", fit=False),
        Block("A5", [[headline(p)]], "heading", fit=False),
    ]
    formats: dict[str, str] = {}
    row = TABLES_ROW
    changes = changes_table(p)
    achieved, achieved_fmt = achieved_table(p)
    effects, effects_fmt = effects_table(p)
    hardpoints = hardpoints_table(p)
    widths = []
    for table, cell_fmts in ((changes, {}), (achieved, achieved_fmt), (effects, effects_fmt), (hardpoints, {})):
        blocks += table.blocks(row, 1)
        for i, (key, _) in enumerate(table.rows):
            for column, _ in table.columns:
                fmt = cell_fmts.get((key, column))
                if fmt is None and table is changes:
                    fmt = "0.000" if column in ("proposal", "change") else "0.0##"
                if fmt is None and table is hardpoints:
                    fmt = "0.000"
                if fmt:
                    formats[cell(row + 3 + i, table.value_col(1, column))] = fmt
        if table is hardpoints:
            blocks.append(Block(cell(row, META_COL), [[PROPOSAL_KEY, p.frame, p.name]], "key"))
        widths.append(table.width)
        row += 3 + len(table.rows) + 1
    last_row = row - 2
    chart_col = max(widths) + 2
    heading = (TABLES_ROW - 1, chart_col)
    chart_end = heading[0] + RUN_GRID.rows(len(RUN_KINDS["vertical"].graphs))
    # the two per-step tables the charts draw, right of the charts and below every
    # table on the left (their wrapped headers make their own row tall)
    data_row, data_col = max(last_row, chart_end) + 2, chart_col + RUN_GRID.per_row + 1
    copies, placed, copy_formats = side_by_side([plotted_copy(results_table(_run(p, which))) for which in (0, 1)],
                                                data_row, data_col)
    blocks += copies
    formats.update(copy_formats)
    blocks.append(Block(cell(*heading), [[CHARTS_MARKER]], "heading", fit=False))
    charts = chart_specs(p.name, "vertical", placed, heading, RUN_GRID)
    column_widths = {**RUN_GRID.widths(chart_col), column_letter(chart_col - 1): 2.0}
    spec = SheetSpec(p.name, blocks, formats, {}, column_widths, charts,
                     print_areas=[f"A1:{cell(last_row, max(widths))}",
                                  f"{cell(heading[0], chart_col)}:{cell(chart_end, chart_col + RUN_GRID.per_row - 1)}"],
                     freeze=cell(HEAD_ROWS + 1, 1))
    return fit(spec)


# --- reading a proposal sheet back ----------------------------------------------------------

@record(frozen=True)
class ProposalData:
    """What Apply proposal copies: the frame, code -> (x, y, z), and the static settings
    the proposal changed (key -> value)."""

    name: str
    frame: str
    hardpoints: dict[str, tuple[float, float, float]]
    settings: dict[str, float]


def read_proposal(name: str, grid: Grid | None) -> ProposalData:
    """The proposal on the sheet ``name``; WorkbookError when the sheet is missing or is
    not a proposal sheet."""
    if grid is None:
        raise WorkbookError(f"no sheet '{name}' - a proposal sheet is named like '13 05 01 t' "
                            "(made by Solve targets / suskin targets)")
    marks = find_marker(grid, HARDPOINTS_MARKER)
    table = read_keyed_table(grid, HARDPOINTS_MARKER)
    meta = (list(grid[marks[0][0] - 1]) + [None] * META_COL)[META_COL - 1:META_COL + 2] if marks else []
    if table is None or not meta or meta[0] != PROPOSAL_KEY:
        raise WorkbookError(f"sheet '{name}' is not a target proposal (a proposal sheet is made by "
                            "Solve targets / suskin targets and named like '13 05 01 t')")
    frame = str(meta[1])
    if frame not in FRAME_NAMES:
        raise WorkbookError(f"{name}: the proposal's frame cell holds {frame!r}, not cevt or iso")
    points = {}
    for code, _ in table.rows:
        xyz = tuple(table.values[axis].get(code) for axis in XYZ)
        if not all(isinstance(v, (int, float)) for v in xyz):
            raise WorkbookError(f"{name}: proposal hardpoint {code} has a blank or text coordinate")
        points[code] = tuple(float(v) for v in xyz)
    changes = read_keyed_table(grid, CHANGES_MARKER)
    settings = {}
    if changes is not None:
        for key, _ in changes.rows:
            value = changes.values.get("proposal", {}).get(key)
            if "." not in key and isinstance(value, (int, float)):
                settings[key] = float(value)
    return ProposalData(name, frame, points, settings)
