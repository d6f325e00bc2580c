"""The Targets sheet: what to reach (targets) and what may move (free coordinates).

Layout::

    A1 title | A2 how to use it | row 3 the buttons Solve targets and Apply proposal |
    A4 frame, signs and bounds | A5 weights and tolerances
    A6  "Targets to meet": header Key | Of | Value | Weight | Tolerance | Travel [mm],
        then TARGET_ROWS rows to fill (Input style); a row with a blank key is not used
    then "Free coordinates": header Coordinate | Lower | Upper, FREE_ROWS rows
    then "Solver options": header Option | Value | Meaning (starts, max_evaluations, seed)
    H6  "What you can target": every key, its name, its unit for each kind of target
        (blank: that kind has no such key) and what + means; the Key column's drop-down
        list comes from here

The tables are found again by their headings, so rows may be inserted. Numbers are in
the frame of Input: a target value along X or Y (wheel-centre X, roll-centre Y, rack gain;
``kinds.Quantity.axis``) has the sign of that frame and is turned into the engine's ISO
sign when read; a coordinate (``hp14.z``) is in Input's frame, its bounds are offsets in
mm from its value on Input (deg for static_camber_deg / static_toe_deg). A new tool
workbook holds the zero-bump-steer example: toe gain 0 by moving hp14.z within +-20 mm.
"""

from __future__ import annotations

import re

import engine
from engine.errors import quoted
from engine.sensitivity import STEERING_TABLE_KEYS, TABLE_OF, UNITS_AND_LABELS, check_coordinate, table_keys
from engine.targets import DEFAULT_TOLERANCE, KINDS, OPTIONS

from addin.errors import WorkbookError
from addin.sheets.kinds import quantity
from addin.sheets.layout import fit
from addin.sheets.sensitivity import sign_text
from addin.sheets.spec import Block, ButtonSpec, SheetSpec, Validation, Value, cell, column_letter
from addin.sheets.tables import Grid, find_marker
from addin.templateio.template import number

SHEET = "Targets"
TARGETS_MARKER = "Targets to meet"
FREE_MARKER = "Free coordinates"
OPTIONS_MARKER = "Solver options"
KEYS_MARKER = "What you can target"
TARGET_HEADER = ("Key", "Of", "Value", "Weight", "Tolerance", "Travel [mm] (curve)")
FREE_HEADER = ("Coordinate (hp14.z)", "Lower bound", "Upper bound")
TARGET_ROWS = 10
FREE_ROWS = 8
FIRST_ROW = 6
KEYS_COL = 8                      # column H: the reference of keys
MAX_OFFSET = 1000.0               # a bound further than this from Input's value is a typing error
#: the example a new tool workbook starts with (templates/zero_bump_steer.json)
DEFAULT_TARGETS = (("toe_deg", "gain", 0.0, 1.0, DEFAULT_TOLERANCE, None),)
DEFAULT_FREE = (("hp14.z", -20.0, 20.0),)
OPTION_MEANINGS = {"starts": "start points: Input, the bounds' centre, random",
                   "max_evaluations": "evaluations per start",
                   "seed": "seed of the random starts"}
OF_MEANINGS = {"design": "value at design (travel 0)", "gain": "the +-10 mm gain (per m of travel)",
               "curve": "values at the travels in column F", "roll": "per deg of roll (both wheels)",
               "steering": "steering package (rack gain, locks)"}
#: reference columns: kind of target, the engine table whose unit it shows, header
KIND_COLUMNS = tuple((kind, TABLE_OF[kind], header) for kind, header in (
    ("design", "At design, curve"), ("gain", "Gain"), ("roll", "Roll"), ("steering", "Steering")))
_LIST = re.compile(r"[;,]")


def keys_by_kind(design: engine.Design | None = None) -> dict[str, list[str]]:
    """kind of target -> its keys (those of ``design``'s type, or every key a design may have)."""
    if design is None:
        design_keys = list(UNITS_AND_LABELS["design"])
        gain_keys = list(UNITS_AND_LABELS["gains"])
    else:
        design_keys = list(table_keys(design, "design"))
        gain_keys = list(table_keys(design, "gains"))
    steering = list(STEERING_TABLE_KEYS) if design is None or design.steered else []
    return {"design": design_keys, "curve": design_keys, "gain": gain_keys,
            "roll": list(UNITS_AND_LABELS["roll"]), "steering": steering}


def reference_rows() -> list[list[Value]]:
    """Key | quantity | unit per kind (blank: no such key) | + means, one row per key."""
    keys = keys_by_kind()
    order = list(dict.fromkeys(keys["design"] + keys["gain"] + keys["roll"] + keys["steering"]))
    rows = []
    for key in order:
        units = [UNITS_AND_LABELS[table][key][0] if key in keys[kind] else None for kind, table, _ in KIND_COLUMNS]
        label = next(UNITS_AND_LABELS[table][key][1] for kind, table, _ in KIND_COLUMNS if key in keys[kind])
        q = quantity(key)
        sign = (f"along +{q.axis.upper()} of Input's frame" if q.axis in ("x", "y") and isinstance(q.short, dict)
                else sign_text(key, "iso"))
        rows.append([key, label, *units, sign])
    return rows


def targets_spec(targets=DEFAULT_TARGETS, free=DEFAULT_FREE, options: dict | None = None) -> SheetSpec:
    """The Targets sheet holding ``targets`` (rows key, of, value, weight, tolerance,
    travel), ``free`` (rows coordinate, lower, upper) and ``options``."""
    options = {**OPTIONS, **(options or {})}
    t0 = FIRST_ROW
    f0 = t0 + 2 + TARGET_ROWS + 1
    o0 = f0 + 2 + FREE_ROWS + 1
    target_rows = [list(r) for r in targets] + [[None] * 6 for _ in range(TARGET_ROWS - len(targets))]
    free_rows = [list(r) for r in free] + [[None] * 3 for _ in range(FREE_ROWS - len(free))]
    reference = reference_rows()
    ref0 = t0 + 2
    blocks = [
        Block("A1", [["Targets: which coordinates to move, and by how much, to meet them"]], "title", fit=False),
        Block("A2", [["Fill in the targets and the free coordinates, then Solve targets (suskin targets TOOL): "
                      "a proposal sheet 'HH MM SS t' shows the changes and the curves before and after; Input "
                      "stays as it is until Apply proposal (suskin apply TOOL RUN)."]], fit=False),
        Block("A4", [["Values in the frame of Input: one along X or Y (wheel-centre X, roll-centre Y, rack gain) has "
                      "the sign of that frame; travel + bump. A free coordinate: code.axis of Input (hp14.z) or "
                      "static_camber_deg / static_toe_deg; its bounds: offsets from its value on Input, mm (deg)."]],
              "note", fit=False),
        Block("A5", [["Weight: what 1 unit of this target is worth against the others (default 1); tolerance: "
                      f"met within it (default {DEFAULT_TOLERANCE:g} in its unit). A curve: values (one for all, or "
                      "one per travel) at the travels in column F, e.g. -50, 0, 50."]], "note", fit=False),
        Block(cell(t0, 1), [[TARGETS_MARKER]], "heading", fit=False),
        Block(cell(t0 + 1, 1), [list(TARGET_HEADER)], "header"),
        Block(cell(t0 + 2, 1), target_rows, "input"),
        Block(cell(f0, 1), [[FREE_MARKER]], "heading", fit=False),
        Block(cell(f0 + 1, 1), [list(FREE_HEADER)], "header"),
        Block(cell(f0 + 2, 1), free_rows, "input"),
        Block(cell(o0, 1), [[OPTIONS_MARKER]], "heading", fit=False),
        Block(cell(o0 + 1, 1), [["Option", "Value", "Meaning"]], "header"),
        Block(cell(o0 + 2, 1), [[name] for name in OPTIONS]),
        Block(cell(o0 + 2, 2), [[options[name]] for name in OPTIONS], "input"),
        Block(cell(o0 + 2, 3), [[OPTION_MEANINGS[name]] for name in OPTIONS], fit=False),
        Block(cell(t0, KEYS_COL), [[KEYS_MARKER]], "heading", fit=False),
        Block(cell(t0 + 1, KEYS_COL), [["Key", "Quantity", *(h for _, _, h in KIND_COLUMNS), "+ means"]], "header"),
        Block(cell(ref0, KEYS_COL), reference),
    ]
    last_target, last_free = t0 + 1 + TARGET_ROWS, f0 + 1 + FREE_ROWS
    of_prompt = "; ".join(f"{k}: {v}" for k, v in OF_MEANINGS.items())
    validations = [
        Validation(f"A{t0 + 2}:A{last_target}", "list", source=f"{cell(ref0, KEYS_COL)}:"
                   f"{cell(ref0 + len(reference) - 1, KEYS_COL)}", title="Key",
                   prompt="A key of the list 'What you can target' (column H)",
                   error="Key: one of the keys in column H"),
        Validation(f"B{t0 + 2}:B{last_target}", "list", KINDS, title="Of", prompt=of_prompt[:255],
                   error="Of: one of " + ", ".join(KINDS)),
        Validation(f"D{t0 + 2}:D{last_target}", "decimal", minimum=1e-12, title="Weight",
                   prompt="A number > 0 (blank: 1)", error="Weight: a number greater than 0"),
        Validation(f"E{t0 + 2}:E{last_target}", "decimal", minimum=1e-12, title="Tolerance",
                   prompt=f"A number > 0 in the target's unit (blank: {DEFAULT_TOLERANCE:g})",
                   error="Tolerance: a number greater than 0"),
        Validation(f"B{f0 + 2}:C{last_free}", "decimal", minimum=-MAX_OFFSET, maximum=MAX_OFFSET, title="Bound",
                   prompt="Offset from the value on Input, mm (deg for static camber/toe)",
                   error=f"Bound: a number between {-MAX_OFFSET:g} and {MAX_OFFSET:g} (an offset from the "
                         "value on Input)"),
        Validation(f"B{o0 + 2}:B{o0 + 1 + len(OPTIONS)}", "whole", minimum=0, maximum=10000, title="Option",
                   prompt="A whole number", error="Option: a whole number"),
    ]
    # no cell notes: the explanations are the validation prompts (and openpyxl numbers the
    # note drawings of two sheets alike, which a macro workbook's button drawings must not share)
    widths = {"A": 22.0, "B": 15.0, "C": 15.0, "F": 18.0, column_letter(KEYS_COL - 1): 2.0}
    spec = SheetSpec(SHEET, blocks, {}, {}, widths,
                     buttons=[ButtonSpec("Solve targets", "targets", "A3"),
                              ButtonSpec("Apply proposal", "apply", "A3", 126)],
                     print_areas=[f"A1:{cell(max(o0 + 1 + len(OPTIONS), ref0 + len(reference) - 1), KEYS_COL + 6)}"],
                     row_heights={3: 27.0}, validations=validations)
    return fit(spec)


# --- reading the sheet back -------------------------------------------------------------

def _rows_below(grid: Grid, marker: str, width: int, stop: tuple[str, ...]) -> list[tuple[int, list[Value]]]:
    """(sheet row, first ``width`` cells) of every row below the header under ``marker``
    (column A), up to the next heading of ``stop`` or the end of the sheet."""
    found = [(r, c) for r, c in find_marker(grid, marker) if c == 1]
    if not found:
        raise WorkbookError(f"{SHEET}: heading '{marker}' not found in column A - the table is needed "
                            "(a new tool workbook has it: suskin read TEMPLATE NEW.xlsx)")
    out = []
    for r in range(found[0][0] + 2, len(grid) + 1):
        values = (list(grid[r - 1]) + [None] * width)[:width]
        if values[0] in stop:
            break
        out.append((r, values))
    return out


def _blank(value: Value) -> bool:
    return value is None or isinstance(value, str) and not value.strip()


def _numbers(value: Value, where: str) -> list[float]:
    """One number, or a list "-50, 0, 50" (separated by commas or semicolons)."""
    if isinstance(value, str) and _LIST.search(value):
        parts = [p for p in _LIST.split(value)]
        if any(_blank(p) for p in parts):
            raise WorkbookError(f"{where}: {quoted(value)} has an empty item; give numbers separated by commas")
        return [number(p, where) for p in parts]
    return [number(value, where)]


def read_targets(grid: Grid, design: engine.Design) -> list[dict]:
    """The engine's target list from the Targets sheet (values in ISO signs); a bad cell
    raises WorkbookError naming it."""
    keys = keys_by_kind(design)
    out = []
    for r, (key, of, value, weight, tolerance, travel) in _rows_below(grid, TARGETS_MARKER, 6,
                                                                       (FREE_MARKER, OPTIONS_MARKER)):
        if _blank(key):
            if not all(_blank(v) for v in (of, value, weight, tolerance, travel)):
                raise WorkbookError(f"{SHEET}!A{r}: the row has values but no key")
            continue
        key, where = str(key).strip(), f"{SHEET}!A{r}"
        of = str(of or "").strip().lower()
        if of not in KINDS:
            raise WorkbookError(f"{SHEET}!B{r} (target {key}): 'of' {quoted(of)} is not one of {', '.join(KINDS)}")
        if key not in keys[of]:
            known = ", ".join(keys[of]) or f"none: a {design.axle} {design.suspension} design has no {of} table"
            raise WorkbookError(f"{where}: {quoted(key)} is not a {of} key (known: {known})")
        target = {"key": key, "of": of}
        if not _blank(weight):
            target["weight"] = number(weight, f"{SHEET}!D{r} ({key} weight)")
        if not _blank(tolerance):
            target["tolerance"] = number(tolerance, f"{SHEET}!E{r} ({key} tolerance)")
        if _blank(value):
            raise WorkbookError(f"{SHEET}!C{r} ({key}): no target value")
        values = _numbers(value, f"{SHEET}!C{r} ({key} value)")
        frame_sign = quantity(key).sign_in("iso", design.frame)
        if of == "curve":
            if _blank(travel):
                raise WorkbookError(f"{SHEET}!F{r} ({key} curve): no travels - give them, e.g. -50, 0, 50")
            travels = _numbers(travel, f"{SHEET}!F{r} ({key} travel)")
            if len(values) == 1:
                values = values * len(travels)
            if len(values) != len(travels):
                raise WorkbookError(f"{SHEET}!C{r} ({key} curve): {len(values)} values for {len(travels)} "
                                    f"travels in F{r}; give one value, or one per travel")
            target["travel_mm"], target["value"] = travels, [frame_sign * v for v in values]
        else:
            if not _blank(travel):
                raise WorkbookError(f"{SHEET}!F{r} ({key}): travels are for 'curve' targets only")
            if len(values) != 1:
                raise WorkbookError(f"{SHEET}!C{r} ({key}): one value for a {of} target")
            target["value"] = frame_sign * values[0]
        try:
            engine.targets.parse_targets(design, [target])
        except engine.DesignError as exc:
            raise WorkbookError(f"{where} ({key}, {of}): {str(exc).removeprefix('target 1: ')}") from None
        out.append(target)
    if not out:
        raise WorkbookError(f"{SHEET}: no target - fill in a row under '{TARGETS_MARKER}' (e.g. toe_deg, gain, 0)")
    return out


def read_free(grid: Grid, design: engine.Design) -> dict[str, list[float]]:
    """The free coordinates and their bounds (offsets); a bad cell raises WorkbookError naming it."""
    free: dict[str, list[float]] = {}
    for r, (name, lower, upper) in _rows_below(grid, FREE_MARKER, 3, (OPTIONS_MARKER, TARGETS_MARKER)):
        if _blank(name):
            if not (_blank(lower) and _blank(upper)):
                raise WorkbookError(f"{SHEET}!A{r}: the row has bounds but no coordinate")
            continue
        name = str(name).strip()
        try:
            check_coordinate(design, name, "free coordinate")
        except engine.DesignError as exc:
            raise WorkbookError(f"{SHEET}!A{r}: {exc}") from None
        if name in free:
            raise WorkbookError(f"{SHEET}!A{r}: {name} is listed twice")
        lo = number(lower, f"{SHEET}!B{r} ({name} lower bound)")
        hi = number(upper, f"{SHEET}!C{r} ({name} upper bound)")
        if lo >= hi:
            raise WorkbookError(f"{SHEET}!B{r}:C{r} ({name}): the lower bound {lo:g} must be below the upper "
                                f"bound {hi:g}")
        free[name] = [lo, hi]
    if not free:
        raise WorkbookError(f"{SHEET}: no free coordinate - fill in a row under '{FREE_MARKER}' "
                            "(e.g. hp14.z, -20, 20)")
    return free


def read_options(grid: Grid) -> dict[str, int]:
    """The solver options (blank: default); a bad cell raises WorkbookError naming it."""
    out = {}
    for r, (name, value) in _rows_below(grid, OPTIONS_MARKER, 2, (TARGETS_MARKER, FREE_MARKER)):
        name = str(name or "").strip()
        if name not in OPTIONS or _blank(value):
            continue
        x = number(value, f"{SHEET}!B{r} ({name})")
        try:
            engine.targets.parse_options({name: x})
        except engine.DesignError as exc:
            raise WorkbookError(f"{SHEET}!B{r}: {exc}") from None
        out[name] = int(x)
    return out


def read_problem(grid: Grid, design: engine.Design) -> tuple[list[dict], dict, dict]:
    """(targets, free, options) for ``engine.solve_targets`` from the Targets sheet."""
    return read_targets(grid, design), read_free(grid, design), read_options(grid)

