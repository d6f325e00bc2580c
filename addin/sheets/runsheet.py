"""Run sheets: one sheet per finished run, complete on its own (data and charts).

Name: finish time and kind, ``"13 05 01 v"`` (vertical) / ``"13 05 01 s"`` (steering),
``"13 05 01 v2"``, ``"... v3"`` when that name is taken (two runs in the same second).

Layout (rows grow with the content, the markers of ``addin.sheets.tables`` find it again)::

    A1   title
    A3   run summary: run, kind, finished, comment, frame, side, result, largest residual
    A12  "Settings" (setting, value, unit, key)    F12 "Input hardpoints" (name, code,
         X, Y, Z in the input frame, incl. the derived hp20/hp21/hp46)   L12 "Gains"
    Q1   "Charts": the thesis's graphs of this run (``addin.sheets.charts``), right of the above
    ...  below both, "Per-step results": travel, every characteristic, residual, every
         solved hardpoint (x, y, z per code, input frame, mm); one row per step

Quantities and units are the engine's (``engine.CHARACTERISTICS``, ``engine.GAIN_UNITS``):
ISO 8855 signs for characteristics, points in the frame the design was given in.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime

from addin.sheets.charts import chart_area_rows, chart_area_widths, chart_specs
from addin.sheets.spec import Block, SheetSpec, Value, cell, column_letter
from addin.sheets.tables import CHARTS_MARKER, X_KEYS, DataTable, GainsTable

KIND_LETTER = {"vertical": "v", "steering": "s"}
X_LABELS = {"travel_mm": "Wheel travel [mm]", "rack_mm": "Rack travel [mm]"}
DERIVED_NAMES = {"hp20": "Spindle axis point (derived)", "hp21": "Tyre contact point (derived)",
                 "hp46": "Auxiliary point (derived)"}
FRAME_TEXT = {"cevt": "cevt: CEVT design axes, X rearward, Y right, Z up (mm)",
              "iso": "iso: ISO 8855, X forward, Y left, Z up (mm)"}
TOP_ROW = 12
CHARTS_CELL = (1, 17)   # "Charts" heading at Q1, the chart grid right of the summary
#: Said on a steering run that stopped early (see docs/engine_api.md).
OTHER_WHEEL_NOTE = "other wheel's steer angles blank where its mirrored rack travel was not solved"
#: Gains the engine gives that are not characteristics of their own.
GAIN_LABELS = {"anti_dive_pct": "Anti-dive", "anti_lift_pct": "Anti-lift"}


@dataclass(frozen=True)
class Run:
    """Everything a run sheet shows, as plain values.

    ``settings``: rows (label, value, unit, key); ``hardpoints``: rows (name, code, x, y, z)
    in the input frame; ``result``: the engine result's ``to_dict()``; ``labels``: key ->
    "Label [unit]" for every characteristic; ``gain_units``: gain key -> unit.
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
    labels: dict[str, str]
    gain_units: dict[str, str]


def run_sheet_name(finished: datetime, kind: str, taken) -> str:
    """"13 05 01 v", or with a number appended if ``taken`` already holds that name."""
    base = f"{finished:%H %M %S} {KIND_LETTER[kind]}"
    taken = {t.casefold() for t in taken}
    name, n = base, 1
    while name.casefold() in taken:
        n += 1
        name = f"{base}{n}"
    return name


def _float(value) -> float | None:
    return None if value is None else float(value)


def results_table(run: Run) -> DataTable:
    """The per-step table: x, every characteristic, residual, every solved point."""
    res = run.result
    x_key = X_KEYS[run.kind]
    keys, labels, columns = [x_key], [X_LABELS[x_key]], [res[x_key]]
    for key, values in res["characteristics"].items():
        keys.append(key)
        labels.append(run.labels.get(key, key))
        columns.append(values)
    keys.append("residual_mm")
    labels.append("Constraint residual [mm]")
    columns.append(res["residual_mm"])
    for code, xyz in res["points"].items():
        for i, axis in enumerate("xyz"):
            keys.append(f"{code}_{axis}")
            labels.append(f"{code} {axis.upper()} [mm]")
            columns.append([p[i] for p in xyz])
    n = len(res[x_key])
    rows = [[_float(col[i]) if i < len(col) else None for col in columns] for i in range(n)]
    return DataTable(run.name, run.kind, run.comment, keys, labels, rows)


def gains_table(run: Run) -> GainsTable:
    """The run's gains with labels and units (empty for steering)."""
    rows, values = [], {}
    for key, value in run.result.get("gains", {}).items():
        unit = run.gain_units.get(key, "-")
        label = GAIN_LABELS.get(key) or run.labels.get(key, key).rpartition(" [")[0] or key
        if unit.endswith("/m"):
            label += " gain"
        rows.append((key, label, unit))
        values[key] = _float(value)
    return GainsTable([run.name], rows, {run.name: values})


def _summary(run: Run) -> list[list[Value]]:
    res = run.result
    stopped = res.get("stopped")
    if stopped:
        where = next((f"{k} = {v:g}" for k, v in stopped.items() if k != "reason"), "")
        outcome = f"stopped at {where}: {stopped['reason']}"
        if run.kind == "steering":
            outcome += f"; {OTHER_WHEEL_NOTE}"
    else:
        outcome = "complete"
    residuals = [r for r in res["residual_mm"] if r is not None]
    return [["Run", run.name], ["Kind", run.kind],
            ["Finished", f"{run.finished:%Y-%m-%d %H:%M:%S}"], ["Comment", run.comment],
            ["Frame", FRAME_TEXT.get(run.frame, run.frame)], ["Side", run.side],
            ["Result", outcome],
            ["Largest residual [mm]", max(residuals) if residuals else None]]


def run_sheet_spec(run: Run) -> SheetSpec:
    """The complete run sheet of ``run``."""
    table = results_table(run)
    blocks = [Block("A1", [[f"{run.kind.capitalize()} run {run.name}"]], "title"),
              Block("A3", _summary(run)),
              Block(cell(TOP_ROW, 1), [["Settings"]], "heading"),
              Block(cell(TOP_ROW + 1, 1), [["Setting", "Value", "Unit", "Key"]], "header"),
              Block(cell(TOP_ROW + 2, 1), [list(s) for s in run.settings]),
              Block(cell(TOP_ROW, 6), [["Input hardpoints"]], "heading"),
              Block(cell(TOP_ROW + 1, 6), [["Name", "Code", "X", "Y", "Z"]], "header"),
              Block(cell(TOP_ROW + 2, 6), [list(h) for h in run.hardpoints])]
    gains = gains_table(run)
    if gains.rows:
        blocks += gains.blocks(TOP_ROW, 12)
    top_end = TOP_ROW + 2 + max(len(run.settings), len(run.hardpoints), len(gains.rows))
    table_row = max(top_end, CHARTS_CELL[0] + chart_area_rows(run.kind)) + 3
    blocks.append(Block(cell(*CHARTS_CELL), [[CHARTS_MARKER]], "heading"))
    blocks += table.blocks(table_row, 1)
    first, last = table_row + 3, table_row + 2 + max(len(table.rows), 1)
    residual_col = column_letter(1 + table.column_offset("residual_mm"))
    last_col = column_letter(len(table.keys))
    formats = {f"A{first}:{last_col}{last}": "0.000", f"A{first}:A{last}": "0.00",
               f"{residual_col}{first}:{residual_col}{last}": "0.00E+00",
               f"H{TOP_ROW + 2}:J{TOP_ROW + 1 + len(run.hardpoints)}": "0.0"}
    if gains.rows:
        formats[f"O{TOP_ROW + 2}:O{TOP_ROW + 1 + len(gains.rows)}"] = "0.0000"
    widths = {column_letter(c): 12.0 for c in range(1, len(table.keys) + 1)}
    widths.update({"A": 24, "B": 16, "D": 22, "E": 3, "F": 28, "K": 3, "L": 40, "N": 16,
                   "P": 3, **chart_area_widths(CHARTS_CELL[1])})
    return SheetSpec(run.name, blocks, formats, {}, widths,
                     chart_specs(run.name, run.kind, [(table, table_row, 1)], CHARTS_CELL))
