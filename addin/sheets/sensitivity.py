"""The Sensitivity sheet: which hardpoint coordinate moves which characteristic, and how much.

One row per coordinate of Input (``hp14.z``, in Input's order and frame, as typed there),
then the static camber and toe settings; one column per characteristic at design, gain,
roll coefficient and steering-package value (``engine.sensitivity``'s tables). An entry
is the change of the column's value per +1 mm of the row's coordinate in the frame of
Input (per +1 deg for the two settings). A value that is a component along X or Y
(wheel-centre X, roll-centre Y, rack gain; ``kinds.Quantity.axis``) is shown in that
frame, so its derivative turns sign with it too: on a CEVT sheet the wheel-centre X gain
is + rearward. A colour scale (blue - white - red, symmetric about 0, per column over the
hardpoint rows) makes the strong levers stand out.

Layout (rows 1-10 and columns A-E stay in view)::

    A1 title | A2 when and how to recompute | row 3 the button Sensitivity |
    A4 frame and signs | A5 the method, or why a table is missing
    A6  "Sensitivity table" and the group of each column ("At design (travel 0)", ...)
    row 7  key row: #coordinate #name #value #unit #tolerance, then each column's key (its
           table: the group heading of row 6 at or left of it)
    row 8  header: Coordinate | Hardpoint | Value on Input | Unit | Tolerance +- | <label [unit], + sign> ...
    row 9  the design's value of each column
    row 10 its spread +- (root-sum-square of entry x tolerance over the rows)
    from row 11: one row per coordinate; column E (tolerance, Input style) is read back
    below: the five strongest levers of each column ("hp14.z +1.09"), the five largest
    shares of its spread ("hp14.z 33 %"), and what is left out (columns no hardpoint
    moves, coordinates that move nothing)

Printed: one landscape page per group of columns, columns A-E repeated on each.
"""

from __future__ import annotations

import math
import re
from datetime import datetime

import numpy as np

import engine
from engine.records import record
from engine.sensitivity import SETTING_PARAMETERS, UNITS_AND_LABELS, coordinate_unit, default_tolerance

from addin.errors import WorkbookError
from addin.sheets.kinds import FRAME_NAMES, gain_format, quantity
from addin.sheets.layout import PADDING, fit, text_width
from addin.sheets.spec import Block, ButtonSpec, ColourScale, SheetSpec, Validation, Value, cell, column_letter
from addin.sheets.tables import Grid, find_marker
from addin.templateio.template import number

SHEET = "Sensitivity"
MARKER = "Sensitivity table"
GROUP_ROW = 6
KEY_ROW = GROUP_ROW + 1
HEADER_ROW = GROUP_ROW + 2
VALUE_ROW = GROUP_ROW + 3
SPREAD_ROW = GROUP_ROW + 4
FIRST_ROW = GROUP_ROW + 5
LABEL_KEYS = ("#coordinate", "#name", "#value", "#unit", "#tolerance")
TOLERANCE_COL = LABEL_KEYS.index("#tolerance") + 1      # column E
FIRST_COL = len(LABEL_KEYS) + 1                         # column F
TOP = 5
NO_LEVER = 1e-12           # |entry| at or below this: round-off, not a lever
MIN_SHARE = 0.005          # shares of the spread below 0.5 % are not listed
KEY_SIZE = 8.0 / 11.0      # the key row's font size against the body's
#: the column groups, in sheet order (the gains first: the slopes are what moving a
#: hardpoint is mostly for), and their headings
GROUPS = {"gains": "Gains: per m of wheel travel (+-10 mm)",
          "design": "At design (travel 0)",
          "roll": "Roll: per deg of roll (the coordinate moves on both wheels of the axle)",
          "steering": "Steering package (rack gain at centre, the locks)"}
#: gains that are the value at design (the anti tangents): shown once, at design
_AT_DESIGN_GAINS = frozenset(engine.results.ANTI_KEYS)
_COORDINATE = re.compile(r"^hp\d+\.[xyz]$")


@record(frozen=True)
class Column:
    """One column: ``of`` (engine table) and ``key``; label, unit and sign text in the
    sheet's frame; ``value`` the design's value, ``entries`` the derivatives by
    coordinate (sheet frame), ``spread`` the RSS +-, ``shares`` the largest contributions
    (coordinate, share of the variance 0..1)."""

    of: str
    key: str
    label: str
    unit: str
    sign: str
    value: float | None
    entries: dict[str, float]
    spread: float
    shares: list[tuple[str, float]]

    @property
    def heading(self) -> str:
        return f"{self.label} [{self.unit}]" + (f", + {self.sign}" if self.sign else "")

    def levers(self, coordinates: list[str]) -> list[tuple[str, float]]:
        """The strongest hardpoint levers among ``coordinates``: (name, entry), largest |entry| first."""
        found = [(c, self.entries[c]) for c in coordinates
                 if coordinate_unit(c) == "mm" and abs(self.entries[c]) > NO_LEVER]
        return sorted(found, key=lambda item: -abs(item[1]))[:TOP]


@record(frozen=True)
class Sensitivity:
    """What the sheet shows: the engine's result for Input's design, the coordinates in
    Input's order with their names and values (frame of Input), the tolerances used
    (coordinate -> +-) and when it was computed."""

    result: engine.SensitivityResult
    order: list[str]
    names: dict[str, str]
    values: dict[str, float]
    tolerances: dict[str, float]
    finished: datetime
    side: str

    @property
    def frame(self) -> str:
        return self.result.frame


def sign_text(key: str, frame: str) -> str:
    """A few words for what + means: the sheet quantity's (``kinds``), else the clause of
    the engine's description that starts with "+ " (roll quantities), else none."""
    short = quantity(key).short_in(frame)
    if short:
        return short
    description = engine.CHARACTERISTICS[key].description if key in engine.CHARACTERISTICS else ""
    for clause in description.split(";"):
        if clause.strip().startswith("+ "):
            return clause.strip()[2:]
    return ""


def columns(sens: Sensitivity) -> tuple[list[Column], list[str]]:
    """The shown columns in the sheet's frame, and the labels of those no hardpoint moves
    (the engine's tables hold the keys of the design's axle: a rear axle has anti-squat,
    no anti-dive / anti-lift columns)."""
    res, frame = sens.result, sens.frame
    stack = res.tolerance_stack(sens.tolerances)
    hardpoints = [i for i, c in enumerate(res.coordinates) if coordinate_unit(c) == "mm"]
    shown, left_out = [], []
    for of in GROUPS:
        for key, col in res.tables[of].items():
            if of == "gains" and key in _AT_DESIGN_GAINS:
                continue
            unit, label = UNITS_AND_LABELS[of][key]
            d = np.asarray(col, float)
            if not np.any(np.abs(np.nan_to_num(d[hardpoints])) > NO_LEVER):
                left_out.append(f"{label} ({of})")
                continue
            q = quantity(key)
            flip = q.sign_in(frame)             # -1 for an X/Y component on a CEVT sheet
            value = res.values[of].get(key)
            shown.append(Column(of, key, label, unit, sign_text(key, frame),
                                None if value is None else q.in_frame(value, frame),
                                {c: 0.0 + flip * float(v) for c, v in zip(res.coordinates, d)},
                                stack.spread[of][key],
                                [(c, share) for c, _, share in stack.worst[of][key] if share >= MIN_SHARE]))
    return shown, left_out


def listed(sens: Sensitivity, cols: list[Column]) -> tuple[list[str], list[str]]:
    """(the coordinates the sheet lists: those that move a shown column, in Input's
    order; those that move nothing)."""
    known = [c for c in sens.order if c in sens.result.coordinates]
    rows = [c for c in known if any(abs(col.entries[c]) > NO_LEVER for col in cols)]
    return rows, [c for c in known if c not in rows]


def _decimals(magnitude: float) -> int:
    fmt = gain_format(magnitude)
    return len(fmt.split(".")[1]) if "." in fmt else 0


def _shown(value: float, decimals: int) -> float | None:
    """``value``, 0 when it rounds to 0 at the column's decimals (no "-0.00"), blank when
    it is not finite (a roll centre at infinity)."""
    if not math.isfinite(value):
        return None
    return 0.0 if abs(value) < 0.5 * 10.0 ** -decimals else value


def _largest(col: Column, rows: list[str]) -> float:
    """The largest finite |entry| of ``col`` over ``rows`` (0 when there is none)."""
    return max((abs(col.entries[r]) for r in rows if math.isfinite(col.entries[r])), default=0.0)


def _lever_text(name: str, entry: float, decimals: int) -> str:
    return f"{name} {entry:+.{decimals}f}"


def empty_spec() -> SheetSpec:
    """The sheet before the first computation."""
    return fit(SheetSpec(SHEET, [Block("A1", [["Sensitivity: which hardpoint to move, and by how much"]], "title",
                                       fit=False),
                                 Block("A2", [["Nothing computed yet: click Sensitivity (suskin sensitivity "
                                               "TOOL) to compute the table from the design on Input."]], fit=False)],
                         buttons=[ButtonSpec("Sensitivity", "sensitivity", "A3")], row_heights={3: 27.0},
                         print_areas=["A1:N3"]))


def sensitivity_spec(sens: Sensitivity) -> SheetSpec:
    """The complete Sensitivity sheet of ``sens``."""
    res, frame = sens.result, sens.frame
    cols, left_out = columns(sens)
    rows, idle = listed(sens, cols)
    hardpoint_rows = [c for c in rows if coordinate_unit(c) == "mm"]
    last = FIRST_ROW + len(rows) - 1
    decimals = {(c.of, c.key): _decimals(_largest(c, hardpoint_rows)) for c in cols}
    note = (f"Each entry: change of the column's value per +1 mm of the row's coordinate, in the frame of "
            f"Input: {frame} ({FRAME_NAMES.get(frame, frame)}); the static camber/toe rows per +1 deg. A value "
            "along X or Y (wheel-centre X, roll-centre Y, rack gain) has the sign of that frame. Red: the value "
            "grows with the coordinate, blue: it falls; the deeper the colour, the stronger the lever.")
    method = ("Exact derivatives (implicit differentiation, complex step). Spread +-: root-sum-square of "
              "entry x tolerance over the rows (first order, tolerances independent); edit the tolerances "
              "in column E, then Sensitivity again.")
    blocks = [
        Block("A1", [["Sensitivity: which hardpoint to move, and by how much"]], "title", fit=False),
        Block("A2", [[f"Computed {sens.finished:%Y-%m-%d %H:%M:%S} from the design on Input ({sens.side} wheel, "
                      f"{len(res.coordinates)} coordinates). Sensitivity (suskin sensitivity TOOL) computes it "
                      "again."]], fit=False),
        Block("A4", [[note]], "note", fit=False),
        Block("A5", [[method if res.success else f"INCOMPLETE: {res.message}"]],
              "body" if res.success else "warning", fit=False),
        Block(cell(GROUP_ROW, 1), [[MARKER]], "heading", fit=False),
        Block(cell(KEY_ROW, 1), [list(LABEL_KEYS) + [c.key for c in cols]], "key", fit=False),
        Block(cell(HEADER_ROW, 1), [["Coordinate", "Hardpoint", "Value on Input", "Unit", "Tolerance +-"]
                                    + [c.heading for c in cols]], "header"),
        Block(cell(VALUE_ROW, 1), [["Value of the design"]], "heading", fit=False),
        Block(cell(SPREAD_ROW, 1), [["Spread +- (tolerances in column E)"]], "heading", fit=False),
        Block(cell(VALUE_ROW, FIRST_COL), [[c.value for c in cols],
                                           [c.spread if math.isfinite(c.spread) else None for c in cols]]),
        Block(cell(FIRST_ROW, 1), [[r, _row_name(r, sens.names), sens.values.get(r), coordinate_unit(r)]
                                   for r in rows]),
        Block(cell(FIRST_ROW, TOLERANCE_COL), [[sens.tolerances.get(r, default_tolerance(r))] for r in rows], "input"),
        Block(cell(FIRST_ROW, FIRST_COL), [[_shown(c.entries[r], decimals[(c.of, c.key)]) for c in cols]
                                           for r in rows]),
    ]
    groups, formats, scales = {}, {}, []
    for i, c in enumerate(cols):
        col = FIRST_COL + i
        groups.setdefault(c.of, col)
        letter = column_letter(col)
        d = decimals[(c.of, c.key)]
        formats[f"{letter}{FIRST_ROW}:{letter}{last}"] = "0" if d == 0 else "0." + "0" * d
        formats[cell(VALUE_ROW, col)] = gain_format(c.value) if c.unit.endswith("/m") or c.of != "design" \
            else quantity(c.key).fmt
        formats[cell(SPREAD_ROW, col)] = gain_format(c.spread)
        big = _largest(c, hardpoint_rows)
        if big > 0:
            scales.append(ColourScale(f"{letter}{FIRST_ROW}:{letter}{FIRST_ROW + len(hardpoint_rows) - 1}",
                                      -big, 0.0, big))
    blocks += [Block(cell(GROUP_ROW, col), [[GROUPS[of]]], "heading", fit=False) for of, col in groups.items()]
    # the key row is small print (8 pt): its columns need about 8/11 of a normal text's width
    widths = {"A": 10.0, **{column_letter(FIRST_COL + i): text_width(c.key) * KEY_SIZE + PADDING + 0.5
                            for i, c in enumerate(cols)}}
    for i, r in enumerate(rows):
        formats[cell(FIRST_ROW + i, 3)] = "0.0" if coordinate_unit(r) == "mm" else "0.00"
    formats[f"E{FIRST_ROW}:E{last}"] = "0.0##"
    row = last + 2
    blocks.append(Block(cell(row, 1), [["Strongest levers of each column, per mm (largest first)"]], "heading",
                        fit=False))
    levers = [c.levers(rows) for c in cols]
    blocks.append(Block(cell(row + 1, FIRST_COL),
                        [[_lever_text(*found[k], decimals[(c.of, c.key)]) if k < len(found) else None
                          for c, found in zip(cols, levers)] for k in range(TOP)]))
    blocks.append(Block(cell(row + 1, 1), [[k + 1] for k in range(TOP)], "key", fit=False))
    row += TOP + 2
    blocks.append(Block(cell(row, 1), [["Largest shares of each column's spread (of its variance)"]], "heading",
                        fit=False))
    blocks.append(Block(cell(row + 1, FIRST_COL),
                        [[f"{c.shares[k][0]} {c.shares[k][1] * 100:.0f} %" if k < len(c.shares) else None
                          for c in cols] for k in range(TOP)]))
    blocks.append(Block(cell(row + 1, 1), [[k + 1] for k in range(TOP)], "key", fit=False))
    row += TOP + 2
    notes = []
    if left_out:
        notes.append("Not shown, no hardpoint moves them: " + ", ".join(left_out)
                     + ". (Camber and toe at design are the static settings.)")
    if idle:
        whole = [code for code in dict.fromkeys(c.split(".")[0] for c in idle)
                 if all(f"{code}.{a}" in idle for a in "xyz")]       # every axis of the point
        single = [c for c in idle if c.split(".")[0] not in whole]
        notes.append("Not listed, they move nothing (points the mechanism does not use): "
                     + ", ".join(whole + single) + ".")
    notes.append("Exact values: the worksheet function SK_SENS(hardpoints, settings, key, coordinate, of) or "
                 "suskin solve DESIGN.json --analysis sensitivity --json.")
    blocks.append(Block(cell(row, 1), [[n] for n in notes], "note", fit=False))
    last_row = row + len(notes) - 1
    areas, ends = [], list(groups.values())[1:] + [FIRST_COL + len(cols)]
    for start, end in zip(groups.values(), ends):
        areas.append(f"{cell(1, 1 if start == FIRST_COL else start)}:{cell(last_row, end - 1)}")
    spec = SheetSpec(SHEET, blocks, formats, {}, widths, [], [ButtonSpec("Sensitivity", "sensitivity", "A3")],
                     print_areas=areas, row_heights={3: 27.0}, freeze=cell(FIRST_ROW, FIRST_COL),
                     colour_scales=scales, print_title_columns="A:E",
                     validations=[Validation(f"E{FIRST_ROW}:E{last}", "decimal", minimum=0.0, maximum=1000.0,
                                             title="Tolerance", prompt="+- tolerance of this coordinate, "
                                             "mm (deg for the static settings); blank: the default",
                                             error="Tolerance: a number from 0 to 1000 (the +- half-width)")])
    return fit(spec)


def _row_name(coordinate: str, names: dict[str, str]) -> str:
    if coordinate in SETTING_PARAMETERS:
        return coordinate.removeprefix("static_").removesuffix("_deg").capitalize() + " (static setting)"
    return names.get(coordinate.split(".")[0], "")


# --- reading the sheet back -------------------------------------------------------------

def read_tolerances(grid: Grid) -> dict[str, float]:
    """The tolerances of column E by coordinate (blank: the default); {} for a sheet
    without a table. WorkbookError naming the cell of a bad one."""
    marks = find_marker(grid, "#tolerance")
    if not marks:
        return {}
    row, col = marks[0]
    out = {}
    for r in range(row + 2, len(grid) + 1):
        values = grid[r - 1]
        name = values[0] if values else None
        if not isinstance(name, str) or not (_COORDINATE.match(name.strip()) or name.strip() in SETTING_PARAMETERS):
            continue
        name = name.strip()
        value = values[col - 1] if len(values) >= col else None
        if value is None or isinstance(value, str) and not value.strip():
            continue
        where = f"{SHEET}!{cell(r, col)} ({name} tolerance)"
        x = number(value, where)
        if x < 0 or not math.isfinite(x):
            raise WorkbookError(f"{where}: {x:g} must not be negative (give the +- half-width)")
        out[name] = x
    return out


def table_values(grid: Grid) -> dict[tuple[str, str], Value]:
    """(coordinate, "<table>.<key>") -> entry as shown on a Sensitivity sheet's cells."""
    marks = find_marker(grid, "#coordinate")
    if not marks:
        return {}
    row, col = marks[0]
    tables = {heading: of for of, heading in GROUPS.items()}
    keys, of = {}, None
    for j, (group, key) in enumerate(zip(grid[row - 2], grid[row - 1])):
        of = tables.get(group, of)
        if isinstance(key, str) and not key.startswith("#") and of:
            keys[j] = f"{of}.{key}"
    out = {}
    for values in grid[row + 1:]:
        name = values[col - 1] if len(values) >= col else None
        if isinstance(name, str) and (_COORDINATE.match(name) or name in SETTING_PARAMETERS):
            out.update({(name, key): values[j] for j, key in keys.items() if j < len(values)})
    return out
