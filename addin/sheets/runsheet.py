"""Run sheets: one sheet per finished run, complete on its own (data and charts).

Name: finish time and kind, ``"13 05 01 v"`` (vertical) / ``"13 05 01 s"`` (steering) /
``"13 05 01 r"`` (roll) / ``"13 05 01 m"`` (bump-steer map), ``"13 05 01 v2"``, ``"... v3"``
when that name is taken (two runs in the same second).

Layout (rows 1-6 stay in view; the markers of ``addin.sheets.tables`` find it again)::

    A1 title (kind, name and the suspension type, "Vertical run 13 05 01 v - double
    wishbone, rear axle") | A2 date, time, the type with its options, the design wheel
    and the comment | A3 result: complete / stopped, largest residual
    against the tolerance | A4 the sheet's frame and where the signs are | A5 what changed
    since the previous run of the same kind
    A6   "Charts": the graphs of the run kind (``addin.sheets.kinds``), 3 across; each
         title gives the value at design and the gain
    E4   "Design values and signs": per characteristic (key, name, unit) its value at
         design next to its gain (steering: at design and at both ends of the rack), and
         what + means; below it the settings (key, name, value, unit) and the list of
         changes
    then "Per-step results" (header in rows 4-6): x, the charted characteristics,
         residual, the other characteristics, every solved hardpoint (x, y, z per code,
         mm); one row per step, x = 0 included
    then "Input hardpoints" (code, name, x, y, z)

Every number on the sheet is in the frame of the hardpoints (``Run.frame``): a
characteristic that is a component along X or Y (wheel-centre X, rack travel) is turned
from the engine's ISO value into that frame (``addin.sheets.kinds``). The tables hold
the keys the engine gives the run's design (engine.vertical_keys: anti-dive / anti-lift
for a front axle, anti-squat for a rear one). Printing: the title
and charts on one landscape page; the design values, the settings and the per-step
table's charted characteristics and residual on a second.
"""

from __future__ import annotations

from dataclasses import field
from functools import cached_property
from datetime import datetime

from engine.mechanisms import MECHANISMS

from addin.sheets import suspension as types
from addin.sheets.charts import RUN_GRID, chart_specs
from addin.sheets.kinds import (FRAME_NAMES, MISSING, RUN_KINDS, WHOLE_RUN, RunKind, gain_format,
                                key_in_frame, matching, quantity)
from addin.sheets.layout import fit
from addin.sheets.spec import Block, SheetSpec, Value, cell, column_letter
from addin.sheets.steps import rack_of
from addin.sheets.tables import (CHARTS_MARKER, DESIGN_MARKER, DataTable, Grid, KeyedTable,
                                 read_data_tables)
from engine.records import record

#: The names of the points the engine derives (every suspension type's DERIVED_CODES).
DERIVED_NAMES = {code: f"{m.HARDPOINT_NAMES[code].capitalize()} (derived)"
                 for m in MECHANISMS.values() for code in m.DERIVED_CODES}
SETTINGS_MARKER = "Settings"
HARDPOINTS_MARKER = "Input hardpoints"
CHANGES_MARKER = "Changes since the previous run"
HEAD_ROWS = 6              # rows 1-6 stay in view (frozen)
TABLE_ROW = 4              # marker row of the design-value and per-step tables
CHARTS_CELL = (HEAD_ROWS, 1)
STACK_COL = 5              # column E: design values, settings, hardpoints, changes
#: Said on a steering run that stopped early (see docs/engine_api.md).
OTHER_WHEEL_NOTE = "other wheel's steer angles blank where its mirrored rack travel was not solved"


@record(frozen=True)
class Run:
    """Everything a run sheet shows, as plain values.

    ``settings``: rows (label, value, unit, key); ``hardpoints``: rows (name, code, x, y,
    z) in the input frame; ``result``: the engine result's ``to_dict()`` (ISO signs);
    ``side``: "left" or "right" (the design wheel); ``previous``: the run the changes
    are counted from (None for the first run of its kind); ``changes``: what changed;
    ``setup``: the suspension type and axle as a tag ("DW rear", ``addin.sheets.suspension``)
    and ``setup_text`` the same with its options in words ("" when not known).
    """

    name: str
    kind: str
    comment: str
    finished: datetime
    frame: str
    side: str
    settings: list[tuple[str, Value, str, str]]
    hardpoints: list[tuple[str, str, float, float, float]]
    result: dict
    previous: str | None = None
    changes: list[str] = field(default_factory=list)
    setup: str = ""
    setup_text: str = ""

    @property
    def setting(self) -> dict[str, Value]:
        return {key: value for _, value, _, key in self.settings}

    @cached_property
    def steps(self) -> dict:
        """The result as one table of steps (``RunKind.steps``; ISO signs)."""
        return RUN_KINDS[self.kind].steps(self.result)


def run_sheet_name(finished: datetime, kind: str, taken) -> str:
    """"13 05 01 v", or with a number appended if ``taken`` already holds that name."""
    return unique_sheet_name(f"{finished:%H %M %S} {RUN_KINDS[kind].letter}", taken)


def unique_sheet_name(base: str, taken) -> str:
    """``base``, or ``base`` with 2, 3, ... appended until no name of ``taken`` is it
    (ignoring case, as Excel does)."""
    taken = {t.casefold() for t in taken}
    name, n = base, 1
    while name.casefold() in taken:
        n += 1
        name = f"{base}{n}"
    return name


def _float(value) -> float | None:
    return None if value is None else float(value)


def x_range(kind: RunKind, settings: dict[str, Value], frame: str) -> tuple[float, float]:
    """The run's x axis range in the sheet's frame."""
    q = quantity(kind.x_key)
    lo, hi = (q.in_frame(v, frame) for v in kind.x_range(settings))
    return min(lo, hi), max(lo, hi)


def results_table(run: Run) -> DataTable:
    """The per-step table in the run's frame: x, the printed characteristics, residual
    (the part that is printed), the other charted ones, the other characteristics, every
    solved point; rows in increasing x."""
    res, kind = run.steps, RUN_KINDS[run.kind]
    chars = _in_rack_order({key_in_frame(k, run.frame): v for k, v in res["characteristics"].items()})
    printed = kind.printed_keys(list(chars))
    charted = [k for k in kind.graph_keys(list(chars)) if k not in printed]
    columns = [(kind.x_key, res[kind.x_key])]         # ISO signs: turned into the frame
    columns += [(k, chars[k]) for k in printed]       # what is printed, then residual:
    columns.append(("residual_mm", res["residual_mm"]))
    columns += [(k, chars[k]) for k in charted]
    columns += [(k, v) for k, v in chars.items() if k not in printed and k not in charted]
    iso = len(columns)
    for code, xyz in res["points"].items():           # already in the input frame
        base, at, where = code.partition("@")
        for i, axis in enumerate("xyz"):
            key = f"{base}_{axis}" + (f"@{where}" if at else "")
            columns.append((key_in_frame(key, run.frame), [p[i] for p in xyz]))
    keys = [k for k, _ in columns]
    quantities = [quantity(k) for k in keys]
    labels = [q.heading for q in quantities]
    n = len(res[kind.x_key])
    shown = []                                        # column by column, in the sheet's frame
    for j, (q, (_, col)) in enumerate(zip(quantities, columns)):
        values = [_float(v) for v in col[:n]] + [None] * (n - len(col))
        frame = run.frame if j < iso else "iso"
        shown.append([q.in_frame(v, frame) for v in values] if q.sign_in(frame) < 0 else values)
    rows = sorted((list(r) for r in zip(*shown)), key=lambda r: r[0])
    return DataTable(run.name, run.kind, run.comment, keys, labels, rows, run.frame, run.side,
                     x_range(kind, run.setting, run.frame), run.setup)


def _in_rack_order(columns: dict) -> dict:
    """``columns`` with the rack positions of each key in increasing order (a map shown
    in a frame whose rack axis is the engine's turned round)."""
    bases = list(dict.fromkeys(rack_of(k)[0] if rack_of(k) else k for k in columns))

    def order(key):
        found = rack_of(key)
        return (bases.index(found[0]), found[1]) if found else (bases.index(key), 0.0)
    return dict(sorted(columns.items(), key=lambda item: order(item[0])))


def design_table(run: Run, table: DataTable) -> tuple[KeyedTable, dict, dict[str, str]]:
    """The design-value table: (table, shown text of missing values, cell formats by
    (row key, column key))."""
    kind = RUN_KINDS[run.kind]
    gains = {key_in_frame(k, run.frame): v for k, v in run.steps.get("gains", {}).items()}
    once = run.steps.get("summary", {})
    lo, hi = table.x_range or (None, None)
    rows, values, missing, formats = [], {c.key: {} for c in kind.columns}, {}, {}
    first = kind.columns[0].key
    keys = [k for pattern in kind.summary_keys
            for k in (matching(pattern, table.keys + list(gains)) if pattern.endswith("*") else [pattern])]
    for key in dict.fromkeys(keys):
        if key not in table.keys and key not in gains and key not in once:
            continue
        q = quantity(key)
        if key in once:                       # one value of the whole run
            rows.append((key, [q.label, q.unit]))
            values[first][key] = q.in_frame(_float(once[key]), run.frame)
            formats[(key, first)] = q.fmt
            if once[key] is None and key in MISSING:
                missing[(key, first)] = MISSING[key]
            continue
        if key in WHOLE_RUN:
            words, summed = WHOLE_RUN[key]
            numbers = [v for v in table.column(key) if isinstance(v, (int, float))]
            rows.append((key, [f"{q.label}{words}", q.unit]))
            values[first][key] = summed(numbers) if numbers else None
            formats[(key, first)] = q.fmt
            continue
        rows.append((key, [q.label, q.unit]))
        for column in kind.columns:
            value = None
            if column.source == "design":
                value = table.at_x(key, 0.0) if key in table.keys else gains.get(key)
            elif column.source in ("min", "max") and key in table.keys and table.rows:
                value = table.column(key)[0 if column.source == "min" else -1]
            elif column.source == "gain" and kind.gain_unit(key):
                value = gains.get(key)
                formats[(key, column.key)] = gain_format(value)
            else:
                continue
            value = q.in_frame(_float(value), run.frame)
            values[column.key][key] = value
            formats.setdefault((key, column.key), q.fmt)
            if value is None and column.source == "design" and key in MISSING:
                missing[(key, column.key)] = MISSING[key]
    headers = [(c.key, c.header(lo, hi) + (f" [unit/{kind.gain_per}]" if c.source == "gain" else ""))
               for c in kind.columns]
    plus = {key: quantity(key).plus_in(run.frame) for key, _ in rows}
    return (KeyedTable(DESIGN_MARKER, ("Characteristic", "Unit"), rows, headers, values, plus),
            missing, formats)


def result_line(run: Run, table: DataTable) -> tuple[str, bool]:
    """(text, passed): complete or where it stopped, and the largest residual against
    the tolerance ("largest residual 1.8E-13 mm <= tolerance 1E-06 mm")."""
    res, kind = run.steps, RUN_KINDS[run.kind]
    residuals = [r for r in res["residual_mm"] if r is not None]
    tol = run.setting.get("tolerance")
    worst = max(residuals) if residuals else None
    x = quantity(kind.x_key)
    lo, hi = table.x_range or (0, 0)
    steps = f"{len(table.rows)} steps over {x.label.lower()} {lo:g} .. {hi:g} {x.unit} (0 = design)"
    if kind.x_key != "rack_mm" and res.get("rack_mm"):        # the map: one line per rack position
        rack = quantity("rack_mm")
        shown = ", ".join(f"{r:g}" for r in sorted(rack.in_frame(float(r), run.frame) for r in res["rack_mm"]))
        steps += f" at {len(res['rack_mm'])} rack positions {shown} mm"
    stopped = res.get("stopped")
    head = f"STOPPED: {stopped['reason']}; {steps}" if stopped else f"Complete: {steps}"
    if stopped and run.kind == "steering":
        head += f"; {OTHER_WHEEL_NOTE}"
    if worst is None:
        return f"{head}. No step solved.", False
    ok = tol is None or worst <= float(tol)
    check = (f"largest residual {worst:.1E} mm {'<=' if ok else '>'} tolerance "
             f"{float(tol):.0E} mm" if tol is not None else f"largest residual {worst:.1E} mm")
    return f"{head}. {check}: {'pass' if ok else 'FAIL'}.", ok and not stopped


def frame_line(frame: str) -> str:
    return (f"Frame of every coordinate, displacement and travel on this sheet: {frame} "
            f"({FRAME_NAMES.get(frame, frame)}), mm and deg. What + means: column '+ means' of "
            "the design values and the axis titles.")


def changes_line(run: Run) -> str:
    if run.previous is None:
        return f"First {run.kind} run: no earlier {run.kind} run to compare with."
    return f"Changes since {run.previous}: " + ("; ".join(run.changes) or "none")


def run_sheet_spec(run: Run) -> SheetSpec:
    """The complete run sheet of ``run``."""
    table = results_table(run)
    summary, missing, cell_fmts = design_table(run, table)
    text, ok = result_line(run, table)
    comment = f" Comment: {run.comment}" if run.comment else ""
    setup = f" - {types.words_of_tag(run.setup)}" if run.setup else ""
    finished = f"Finished {run.finished:%Y-%m-%d %H:%M:%S}"
    if run.setup_text:
        finished += f". {run.setup_text[:1].upper()}{run.setup_text[1:]}; {run.side} wheel."
    else:
        finished += f", {run.side} wheel."
    blocks = [Block("A1", [[f"{run.kind.capitalize()} run {run.name}{setup}"]], "title", fit=False),
              Block("A2", [[finished + comment]], fit=False),
              Block("A3", [[text]], "good" if ok else "warning", fit=False),
              Block("A4", [[frame_line(run.frame)]], "note", fit=False),
              Block(cell(*CHARTS_CELL), [[CHARTS_MARKER]], "heading", fit=False),
              Block(cell(1, STACK_COL), [[f"{run.name}: design values and per-step results"]],
                    "heading", fit=False)]
    formats: dict[str, str] = {}
    blocks += summary.blocks(TABLE_ROW, STACK_COL, missing)
    first = TABLE_ROW + 3
    for i, (key, _) in enumerate(summary.rows):
        for column_key, _ in summary.columns:
            fmt = cell_fmts.get((key, column_key))
            if fmt:
                formats[cell(first + i, summary.value_col(STACK_COL, column_key))] = fmt
    row = first + len(summary.rows)
    notes = RUN_KINDS[run.kind].notes
    if notes:
        blocks.append(Block(cell(row, STACK_COL + 1), [[note] for note in notes], "note", fit=False))
        row += len(notes)
    row += 1
    blocks += [Block(cell(row, STACK_COL), [[SETTINGS_MARKER]], "heading", fit=False),
               Block(cell(row + 1, STACK_COL), [["Key", "Setting", "Value", "Unit"]], "header"),
               Block(cell(row + 2, STACK_COL), [[key] for _, _, _, key in run.settings], "key"),
               Block(cell(row + 2, STACK_COL + 1),
                     [[label, value, unit] for label, value, unit, _ in run.settings])]
    row += 3 + len(run.settings)
    blocks += [Block(cell(row, STACK_COL), [[CHANGES_MARKER]], "heading", fit=False),
               Block(cell(row + 1, STACK_COL), [[changes_line(run)]] +
                     [[f"  {c}"] for c in run.changes], fit=False)]
    stack_end = row + 1 + len(run.changes)

    step_col = STACK_COL + summary.width + 1
    blocks += table.blocks(TABLE_ROW, step_col)
    body0, body1 = TABLE_ROW + 3, TABLE_ROW + 2 + max(len(table.rows), 1)
    for i, key in enumerate(table.keys):
        letter = column_letter(step_col + i)
        formats[f"{letter}{body0}:{letter}{body1}"] = quantity(key).fmt
    last_char = step_col + table.keys.index("residual_mm")
    hp_col = step_col + table.width + 1
    blocks += [Block(cell(TABLE_ROW + 1, hp_col), [[HARDPOINTS_MARKER + f" [mm], {run.frame}"]],
                     "heading", fit=False),
               Block(cell(TABLE_ROW + 2, hp_col), [["Code", "Name", "X", "Y", "Z"]], "header"),
               Block(cell(TABLE_ROW + 3, hp_col), [[code, name, x, y, z]
                                                   for name, code, x, y, z in run.hardpoints])]
    formats[f"{column_letter(hp_col + 2)}{TABLE_ROW + 3}:{column_letter(hp_col + 4)}"
            f"{TABLE_ROW + 2 + len(run.hardpoints)}"] = "0.0"
    blocks.append(Block("A5", [[changes_line(run) + f"  (Input hardpoints: column "
                                f"{column_letter(hp_col)}.)"]], fit=False))
    widths = {**RUN_GRID.widths(CHARTS_CELL[1]), column_letter(STACK_COL - 1): 2.0,
              column_letter(step_col - 1): 2.0, column_letter(hp_col - 1): 2.0}
    charts = chart_specs(run.name, run.kind, [(table, TABLE_ROW, step_col)], CHARTS_CELL, RUN_GRID,
                         summary.values.get("gain", {}))
    chart_end = CHARTS_CELL[0] + RUN_GRID.rows(len(charts))
    spec = SheetSpec(run.name, blocks, formats, {}, widths, charts,
                     print_areas=[f"A1:{cell(chart_end, CHARTS_CELL[1] + RUN_GRID.per_row - 1)}",
                                  f"{cell(1, STACK_COL)}:{cell(max(body1, stack_end), last_char)}"],
                     freeze=cell(HEAD_ROWS + 1, 1))
    return fit(spec)


# --- reading a run sheet back: its inputs, for the changes of the next run ----------------

def _table_below(grid: Grid, marker: str, width: int) -> list[list[Value]]:
    """Rows of the table whose heading starts with ``marker`` (header skipped), up to
    the first row with a blank first cell."""
    found = [(r, c) for r, values in enumerate(grid, start=1) for c, v in enumerate(values, start=1)
             if isinstance(v, str) and v.startswith(marker)]
    if not found:
        return []
    row, col = found[0]
    out = []
    for values in grid[row + 1:]:
        cells = (list(values) + [None] * (col + width))[col - 1:col - 1 + width]
        if cells[0] in (None, ""):
            break
        out.append(cells)
    return out


def read_run_inputs(grid: Grid) -> tuple[dict[str, Value], dict[str, tuple[float, float, float]]]:
    """(settings key -> value, code -> (x, y, z) in the run's frame) of a run sheet;
    the derived points (hp20, hp21, hp46) are left out."""
    settings = {str(row[0]): row[2] for row in _table_below(grid, SETTINGS_MARKER, 4)}
    points = {}
    for code, name, x, y, z in _table_below(grid, HARDPOINTS_MARKER, 5):
        if isinstance(code, str) and code not in DERIVED_NAMES and all(
                isinstance(v, (int, float)) for v in (x, y, z)):
            points[code] = (float(x), float(y), float(z))
    return settings, points


def _show(value: Value) -> str:
    if value is None or value == "":
        return "blank"
    return f"{value:g}" if isinstance(value, float) else str(value)


def describe_changes(before: tuple[dict, dict], after: tuple[dict, dict],
                     to_after_frame=None) -> list[str]:
    """What changed from one run's inputs to the next: hardpoint moves ("hp12 z +10.0
    mm"), added or removed points, settings ("static_toe_deg 0.04 -> 0.1").

    ``before`` / ``after``: (settings, points) as ``read_run_inputs`` gives them;
    ``to_after_frame(xyz)``: turns a point of ``before`` into the frame of ``after``
    (when the frame setting changed).
    """
    (s0, p0), (s1, p1) = before, after
    out = []
    for code in sorted(set(p0) | set(p1), key=lambda c: (len(c), c)):
        if code not in p0:
            out.append(f"{code} added")
        elif code not in p1:
            out.append(f"{code} removed")
        else:
            old = to_after_frame(p0[code]) if to_after_frame else p0[code]
            for axis, a, b in zip("xyz", old, p1[code]):
                d = b - a
                if abs(d) > 1e-9:
                    shown = f"{d:+.1f}" if abs(d) >= 0.05 else f"{d:+.3g}"
                    out.append(f"{code} {axis} {shown} mm")
    for key in list(s1) + [k for k in s0 if k not in s1]:
        a, b = s0.get(key), s1.get(key)
        same = a == b or (isinstance(a, (int, float)) and isinstance(b, (int, float))
                          and abs(float(a) - float(b)) <= 1e-12 * max(1.0, abs(float(a))))
        if not same and not (a in (None, "") and b in (None, "")):
            out.append(f"{key} {_show(a)} -> {_show(b)}")
    return out


def previous_run(grids: dict[str, Grid], names: list[str], kind: str) -> str | None:
    """The last of ``names`` (in run order) that is a run sheet of ``kind`` in ``grids``:
    a sheet holding its own per-step table of that kind (not a figure sheet's or a
    proposal sheet's copies of other runs)."""
    for name in reversed(names):
        if name in grids and any(t.kind == kind and t.run == name for t, _, _ in read_data_tables(grids[name])):
            return name
    return None
