"""Worksheet functions SK_CHAR, SK_GAIN, SK_SWEEP and SK_SENS (xlwings UDFs) over the engine.

Excel passes ranges as 2-D lists with blanks as None; the functions read them as the
Input sheet lays them out:

* ``hardpoints``: either a table with a header row naming ``X``, ``Y``, ``Z`` (like the
  Input sheet's hardpoint table with its header, e.g. ``Input!F6:L27``; a ``Body``
  column is read too) or bare rows of four cells ``code, x, y, z``. Codes are ``hp<n>``;
  rows without a code are skipped.
* ``settings``: rows holding a setting key (``bump_mm``, ``frame``, ...) and its value
  in the second column of the range: ``Input!A6:D34`` (label, value, unit, key) or
  two-column ``key, value`` rows. The hardpoint frame is the ``frame`` setting
  (default ``cevt``, as in the CEVT template); ``map_rack_mm`` is read in that frame
  and the settings added after the first release (``travel_at``, ``roll_deg``, ...)
  may be left out of the range (their defaults apply). The suspension type and its
  options are settings of the range too - ``suspension`` (default ``macpherson``),
  ``axle``, ``steered``, ``damper_on``, ``spring_on``, as on Input - so a double wishbone
  needs a range that holds at least its ``suspension`` row (Input's whole settings table,
  ``Input!A6:D34``, holds them all); a double wishbone's hardpoints with a MacPherson's
  settings are refused with that advice.
* ``analysis``: ``vertical`` (blank), ``steering``, ``roll`` or ``map``; the x of
  SK_CHAR is the wheel travel (vertical, map: mm, + bump), the rack travel (steering,
  mm) or the roll angle (roll, deg, + the body's left side up); the map also takes the
  rack position. SK_GAIN gives a run's single values: the vertical gains (per m), the
  roll coefficients (per deg, and ``roll_steer_pct``) or the steering package
  (``rack_gain_deg_per_mm``, ``left_lock_radius_mm``, ...).

Every number in and out is in the frame of the settings, as on the sheets: a component
along X or Y (``wc_x_mm``, ``rc_y_mm``, rack travel and rack positions, the rack gain)
has the sign of that frame's axis (``addin.sheets.kinds``).

Bad input gives an Excel-style error text naming the problem, e.g.
``"#VALUE! hp7: y is not a number"``; a value the engine leaves undefined or a travel
outside the solved range gives ``"#N/A ..."``. Solved runs (and sensitivity tables) are
cached by their inputs (the raw cell values), so recalculating a sheet of these
functions solves each distinct design once; a repeated call only looks the result up; a
point between a run's steps is solved exactly, once.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import field
from functools import cached_property

import numpy as np
import xlwings as xw

import engine
from engine.errors import finite_number, quoted
from engine.mechanisms import types_with
from engine.records import record
from engine.sensitivity import TABLE_OF
from addin.errors import WorkbookError
from addin.sheets.kinds import SOLVERS, X_KEYS, quantity
from addin.sheets.toolbook import (ADDED_LATER, SETTINGS, SETTINGS_ROW, design_keys,
                                   rack_positions_iso)
from addin.templateio.template import DESIGN_KEYS, axis_columns, is_code

CACHE_SIZE = 64
ANALYSES = ("vertical", "steering", "roll", "map")

_SETTINGS = {s.key: s for s in SETTINGS}
_SETTING_KEYS = set(_SETTINGS)
_NOT_ENGINE = {s.key for s in SETTINGS if not s.engine}
#: settings a range must hold (those added later may be left out: their defaults apply)
_REQUIRED_SETTINGS = [s.key for s in SETTINGS if s.required and s.engine and s.key not in ADDED_LATER]
#: Input's whole settings table, as the advice for a range without the type's rows names it
_INPUT_SETTINGS = f"Input!A{SETTINGS_ROW}:D{SETTINGS_ROW + len(SETTINGS)}"


class UdfInputError(ValueError):
    """A range or argument a worksheet function cannot use (shown as ``#VALUE!``)."""


class NotAvailable(LookupError):
    """A value that does not exist for these inputs (shown as ``#N/A``)."""


# --- reading ranges -------------------------------------------------------------------

def _rows(values) -> list[list]:
    """A range's values as a list of rows (a single cell or a 1-D list becomes one row)."""
    if values is None:
        return []
    if not isinstance(values, (list, tuple)):
        return [[values]]
    if values and not isinstance(values[0], (list, tuple)):
        return [list(values)]
    return [list(row) for row in values]


def _number(value, what: str) -> float:
    """A cell value as a finite float by the engine's number rule (``finite_number``)."""
    if value is None or isinstance(value, str) and not value.strip():
        raise UdfInputError(f"{what} is empty")
    return finite_number(value, what)


def parse_hardpoints(values) -> tuple[dict[str, list[float]], dict[str, str]]:
    """(code -> [x, y, z], code -> body) from a hardpoint range: codes and the X / Y / Z
    header found as the template reader finds them (``addin.templateio.template``)."""
    rows = _rows(values)
    header = next((i for i, row in enumerate(rows) if len(axis_columns(row, start=0)) == 3), None)
    if header is None:
        xyz_cols, body_col, data = (1, 2, 3), None, rows
    else:
        labels = [v.strip().lower() if isinstance(v, str) else "" for v in rows[header]]
        found = axis_columns(rows[header], start=0)
        xyz_cols = tuple(found[axis] for axis in "XYZ")
        body_col = labels.index("body") if "body" in labels else None
        data = rows[header + 1:]
    points: dict[str, list[float]] = {}
    bodies: dict[str, str] = {}
    for row in data:
        code = next((v.strip().lower() for v in row if is_code(v)), None)
        if code is None:
            continue
        if header is None and len(row) < 4:
            raise UdfInputError("hardpoints: rows need code, x, y, z (or a header row with X, Y, Z)")
        if code in points:
            raise UdfInputError(f"{code}: appears twice in the hardpoints")
        points[code] = [_number(row[col] if col < len(row) else None, f"{code}: {axis}")
                        for col, axis in zip(xyz_cols, "xyz")]
        if body_col is not None and body_col < len(row) and row[body_col] not in (None, ""):
            bodies[code] = str(row[body_col]).strip().lower()
    if not points:
        raise UdfInputError("hardpoints: no hardpoint codes (hp3, hp7, ...) in the range")
    return points, bodies


def parse_settings(values) -> tuple[str, dict[str, float | int], str, dict]:
    """(frame, settings for the engine, steering mode, the design's type keys: suspension,
    axle, steered and the type's options) from a settings range. Each value is read as
    Input reads it (``toolbook.Setting.parse``, ``design_keys``); a blank optional one or
    one of the settings added later is left to its default."""
    raw: dict[str, object] = {}
    for row in _rows(values):
        key = next((v.strip() for v in row if isinstance(v, str) and v.strip() in _SETTING_KEYS), None)
        if key is not None:
            raw[key] = row[1] if len(row) > 1 else None
    missing = [key for key in _REQUIRED_SETTINGS if key not in raw]
    try:
        words = {key: None if _blank(v := raw.pop(key, None)) else _SETTINGS[key].parse(v, key)
                 for key in ("frame", "steer_mode")}
        design = design_keys({key: (raw[key], f"setting {key}") for key in DESIGN_KEYS if key in raw})
        if missing:
            raise UdfInputError(f"settings: {', '.join(missing)} not in the range")
        settings: dict[str, float | int | str | tuple] = {}
        for key, value in raw.items():
            if key in _NOT_ENGINE or _blank(value) and key not in _REQUIRED_SETTINGS:
                continue
            if _blank(value):
                raise UdfInputError(f"setting {key} is empty")
            settings[key] = _SETTINGS[key].parse(value, f"setting {key}", number=_number)
    except WorkbookError as error:
        raise UdfInputError(str(error)) from None
    frame = words["frame"] or "cevt"
    for key in [k for k in settings if _SETTINGS[k].racks]:   # typed in the frame of the hardpoints, as on Input
        settings[key] = rack_positions_iso(settings[key], frame, settings.get("rack_travel_mm"), f"setting {key}")
    return frame, settings, words["steer_mode"] or "ground", design


def _blank(value) -> bool:
    return value is None or isinstance(value, str) and not value.strip()


def _check_type(points: dict, design: dict) -> None:
    """Refuse hardpoints of another suspension type than the settings give, with advice."""
    fits = types_with(points)
    if fits and design["suspension"] not in fits:
        raise UdfInputError(f"the hardpoints are a {fits[0]}'s but the settings give suspension "
                            f"{design['suspension']}: include Input's suspension rows in the settings "
                            f"range ({_INPUT_SETTINGS})")


# --- solving, with the cache ----------------------------------------------------------

#: The result attribute holding each analysis's x values.
_X_OF = {"vertical": "travel", "steering": "travel", "roll": "roll_deg", "map": "travel_mm"}


@record
class Solved:
    """One solved run: the engine's ``result`` of ``analysis`` for ``design`` (ISO signs,
    as the engine gives them), what the functions read from it, and the points between
    its steps solved so far (``between``: (x, rack) -> characteristics). ``mode``: the
    steering mode (steering points between steps are solved in it)."""

    analysis: str
    design: engine.Design
    result: object
    mode: str = "ground"
    between: dict[tuple, dict[str, float]] = field(default_factory=dict)

    @cached_property
    def travel(self) -> np.ndarray:
        """The x values: wheel travel (vertical, map), rack travel (steering) or roll angle."""
        return np.asarray(getattr(self.result, _X_OF[self.analysis]), dtype=float)

    @cached_property
    def characteristics(self) -> dict[str, np.ndarray]:
        """key -> values per x (the map: [rack][travel], at ``racks``; roll: the wheel travels too)."""
        return _characteristics(self.analysis, self.result)

    @property
    def gains(self) -> dict[str, float | None]:
        """The run's single values: the vertical gains, the roll coefficients, the steering
        package; the map has none here (its gains are per rack position)."""
        if self.analysis == "map":
            return {}
        return self.result.summary if self.analysis == "steering" else self.result.gains

    @property
    def stopped(self) -> dict | None:
        return self.result.stopped

    @cached_property
    def racks(self) -> np.ndarray | None:
        """The map's rack positions (ISO), None for the other runs."""
        return np.asarray(self.result.rack_mm, dtype=float) if self.analysis == "map" else None

    def between_steps(self, x: float, rack: float | None = None) -> dict[str, float]:
        """Every characteristic at ``x`` (ISO) between the run's steps, solved exactly once:
        the vertical run from its nearest solved step (engine.vertical_near: no second
        sweep), a steering or roll run over -|x|..+|x| in one step, the map at that one
        grid point."""
        key = (x, rack)
        if key not in self.between:
            self.between[key] = _solve_at(self, x, rack)
        return self.between[key]


def _solve_at(sweep: Solved, x: float, rack: float | None) -> dict[str, float]:
    if sweep.analysis == "vertical":
        res = engine.vertical_near(sweep.design, sweep.result, [x])
        return {k: v[0] for k, v in res.characteristics.items()} if len(res.travel) else {}
    if sweep.analysis == "map":
        res = engine.bump_steer_map(sweep.design, travel_mm=[x], rack_mm=[rack])
        return {k: v[0, 0] for k, v in res.characteristics.items()}
    if sweep.analysis == "roll":
        res = engine.roll(sweep.design, roll_deg=abs(x), steps=1)
        xs = np.asarray(res.roll_deg)
    else:   # steering: over the rack travel |x|, one step each way
        res = engine.steering(sweep.design, mode=sweep.mode, rack_travel_mm=abs(x), steps=1)
        xs = np.asarray(res.travel)
    row = np.flatnonzero(np.isclose(xs, x, rtol=0, atol=1e-9))
    chars = _characteristics(sweep.analysis, res)
    return {k: v[row[0]] for k, v in chars.items()} if row.size else {}


def _characteristics(analysis: str, res) -> dict[str, np.ndarray]:
    """Key -> values of a solved run (roll: the wheel travels too)."""
    chars = {k: np.asarray(v, dtype=float) for k, v in res.characteristics.items()}
    if analysis == "roll":
        chars = {"travel_left_mm": np.asarray(res.travel_mm["left"], dtype=float),
                 "travel_right_mm": np.asarray(res.travel_mm["right"], dtype=float), **chars}
    return chars


class _Recent(OrderedDict):
    """The results of the last CACHE_SIZE distinct inputs, by key (the least recently used
    one is forgotten first)."""

    def get_or_make(self, key, make):
        """The entry of ``key``, made by ``make()`` (and kept) when there is none."""
        if key in self:
            self.move_to_end(key)
            return self[key]
        entry = self[key] = make()
        if len(self) > CACHE_SIZE:
            self.popitem(last=False)
        return entry


_cache = _Recent()
_sensitivity_cache = _Recent()


def _frozen(values) -> tuple:
    return tuple(tuple(row) for row in _rows(values))


def design_of(hardpoints, settings) -> tuple[engine.Design, str]:
    """(the engine's design, the steering mode) of a hardpoint range and a settings range."""
    points, bodies = parse_hardpoints(hardpoints)
    frame, values, mode, kind = parse_settings(settings)
    _check_type(points, kind)
    design = {"frame": frame, **kind, "hardpoints": points, "settings": values}
    if bodies:
        design["bodies"] = bodies
    return engine.load_design(design), mode


def analysis_of(analysis) -> str:
    """The analysis named by a cell (blank: vertical)."""
    name = str(analysis or "vertical").strip().lower()
    if name not in ANALYSES:
        raise UdfInputError(f"analysis: {quoted(analysis)} is not one of {', '.join(ANALYSES)}")
    return name


def solved(hardpoints, settings, analysis: str = "vertical") -> Solved:
    """The run for these ranges, solved once and then served from the cache."""
    analysis = analysis_of(analysis)

    def solve() -> Solved:
        design, mode = design_of(hardpoints, settings)
        return Solved(analysis, design, SOLVERS[analysis](design, mode), mode)
    return _cache.get_or_make((analysis, _frozen(hardpoints), _frozen(settings)), solve)


def sensitivity_of(hardpoints, settings) -> engine.SensitivityResult:
    """The sensitivity table of these ranges' design, computed once and then served from
    the cache."""
    return _sensitivity_cache.get_or_make((_frozen(hardpoints), _frozen(settings)),
                                          lambda: engine.sensitivity(*design_of(hardpoints, settings)))


def clear_cache() -> None:
    """Forget every solved run and sensitivity table."""
    _cache.clear()
    _sensitivity_cache.clear()


# --- the values -------------------------------------------------------------------------

def _known(key, keys, what: str) -> str:
    key = str(key or "").strip()
    if key not in keys:
        raise UdfInputError(f"{what} {quoted(key)} is not one of {', '.join(keys)}")
    return key


def _iso(sweep: Solved, key: str, value: float) -> float:
    """A value of ``key`` given in the frame of the settings, in the engine's ISO signs."""
    return quantity(key).in_frame(value, "iso", sweep.design.frame)


def _shown(sweep: Solved, key: str, value: float) -> float:
    """An engine (ISO) value of ``key`` in the frame of the settings, as the sheets show it."""
    return quantity(key).in_frame(float(value), sweep.design.frame)


def characteristic_at(sweep: Solved, key, at, rack_mm=None) -> float:
    """A characteristic at ``at`` (wheel travel mm, rack travel mm or roll angle deg, by
    the analysis; the map also at ``rack_mm``), in the frame of the settings: the
    engine's value at a solved step, an exact solve there between steps."""
    key = _known(key, list(sweep.characteristics), "key")
    x_key = X_KEYS[sweep.analysis]
    x_q = quantity(x_key)
    shown_x = _number(at, x_key)
    x = _iso(sweep, x_key, shown_x)
    values, rack, row = sweep.characteristics[key], None, None
    if sweep.analysis == "map":
        rack = _iso(sweep, "rack_mm", _number(rack_mm, "rack_mm"))
        limit = sweep.design.settings.rack_travel_mm
        if abs(rack) > limit * (1 + 1e-12):
            raise NotAvailable(f"rack {float(rack_mm):g} mm is beyond the rack travel {limit:g} mm")
        row = np.flatnonzero(np.isclose(sweep.racks, rack, rtol=0, atol=1e-9))
        values = values[row[0]] if row.size else np.full(len(sweep.travel), np.nan)
    ends = sorted(x_q.in_frame(float(v), sweep.design.frame) for v in (sweep.travel[0], sweep.travel[-1]))
    if not ends[0] - 1e-9 <= shown_x <= ends[1] + 1e-9:
        reason = f" ({sweep.stopped['reason']})" if sweep.stopped else ""
        raise NotAvailable(f"{x_q.label.lower()} {shown_x:g} {x_q.unit} is outside the solved range "
                           f"{ends[0]:g}..{ends[1]:g} {x_q.unit}{reason}")
    exact = np.flatnonzero(np.isclose(sweep.travel, x, rtol=0, atol=1e-9))
    if exact.size and (sweep.analysis != "map" or row.size):
        value = values[exact[0]]
    else:
        point = sweep.between_steps(x, rack)
        if not point:
            raise NotAvailable(f"no solution at {shown_x:g} {x_q.unit}")
        value = point[key]
    if not np.isfinite(value):
        raise NotAvailable(f"{key} is not defined at {shown_x:g} {x_q.unit}")
    return _shown(sweep, key, value)


def gain(sweep: Solved, key) -> float:
    """A single value of the run, in the frame of the settings: a gain of the vertical
    sweep (units: engine.GAIN_UNITS), a roll coefficient (engine.ROLL_GAIN_UNITS) or a
    value of the steering package (engine.STEERING_SUMMARY)."""
    if not sweep.gains:
        raise UdfInputError(f"the {sweep.analysis} run has no single values: SK_GAIN takes vertical, "
                            "steering or roll")
    key = _known(key, list(sweep.gains), "gain")
    value = sweep.gains[key]
    if value is None:
        raise NotAvailable(f"gain {key} is not available for these inputs")
    return _shown(sweep, key, value)


def sweep_table(sweep: Solved, keys) -> list[list]:
    """Header row (x key, then ``keys``) and one row per step, in the frame of the
    settings; undefined values blank. The map: one row per grid point, headed
    rack_mm, travel_mm, keys."""
    wanted = [str(v).strip() for row in _rows(keys) for v in row if v not in (None, "")]
    if len(wanted) == 1 and "," in wanted[0]:
        wanted = [k.strip() for k in wanted[0].split(",") if k.strip()]
    wanted = [_known(k, list(sweep.characteristics), "key") for k in wanted] or list(sweep.characteristics)
    frame = sweep.design.frame
    x_key = X_KEYS[sweep.analysis]
    if sweep.analysis == "map":
        racks = np.repeat(sweep.racks, len(sweep.travel))
        columns = [("rack_mm", racks), (x_key, np.tile(sweep.travel, len(sweep.racks)))]
        columns += [(k, sweep.characteristics[k].ravel()) for k in wanted]
    else:
        columns = [(x_key, sweep.travel)] + [(k, sweep.characteristics[k]) for k in wanted]
    q = {k: quantity(k) for k, _ in columns}
    sign = np.array([q[k].sign_in(frame) for k, _ in columns])
    table = np.column_stack([v for _, v in columns]) * sign + 0.0
    order = np.lexsort(tuple(table[:, i] for i in range(2 if sweep.analysis == "map" else 1))[::-1])
    table = table[order]
    body = table.astype(object)
    body[~np.isfinite(table)] = None
    return [[k for k, _ in columns], *body.tolist()]


def sensitivity_entry(res: engine.SensitivityResult, key, coordinate, of="design") -> float:
    """d(key)/d(coordinate) as the Sensitivity sheet shows it: per mm of the coordinate in
    the design's frame (per deg for static_camber_deg / static_toe_deg), a value along X
    or Y in that frame's sign. ``of``: design (value at design), gain, roll or steering."""
    table = TABLE_OF.get(str(of or "design").strip().lower())
    if table is None:
        raise UdfInputError(f"of {quoted(of)} is not one of design, gain, roll, steering")
    if not res.tables[table] and not res.success:
        raise NotAvailable(f"no {table} table: {res.message}")
    key, coordinate = str(key or "").strip(), str(coordinate or "").strip()
    value = res.derivative(key, coordinate, table)
    if not np.isfinite(value):
        raise NotAvailable(f"d {key} / d {coordinate} is not defined for this design")
    return 0.0 + quantity(key).sign_in(res.frame) * value


def _excel(compute):
    """Run ``compute`` and turn a user's mistake into an Excel-style error text."""
    try:
        return compute()
    except (UdfInputError, engine.DesignError) as error:
        return f"#VALUE! {error}"
    except NotAvailable as error:
        return f"#N/A {error}"


# --- the worksheet functions ------------------------------------------------------------

@xw.func
@xw.arg("hardpoints", ndim=2)
@xw.arg("settings", ndim=2)
@xw.arg("at", doc="wheel travel mm (vertical, map), rack travel mm (steering) or roll angle deg (roll)")
@xw.arg("analysis", doc="vertical (blank), steering, roll or map")
@xw.arg("rack_mm", doc="map only: the rack position, mm")
def SK_CHAR(hardpoints, settings, key, at, analysis=None, rack_mm=None):
    """A characteristic (e.g. "camber_deg") of a run at a wheel travel (mm, + bump), rack travel or roll angle."""
    return _excel(lambda: characteristic_at(solved(hardpoints, settings, analysis), key, at, rack_mm))


@xw.func
@xw.arg("hardpoints", ndim=2)
@xw.arg("settings", ndim=2)
@xw.arg("analysis", doc="vertical (blank): gains per m; roll: coefficients per deg; steering: the steering package")
def SK_GAIN(hardpoints, settings, key, analysis=None):
    """A single value of a run: a vertical gain (e.g. "camber_deg", per m), a roll coefficient or a steering-package value."""
    return _excel(lambda: gain(solved(hardpoints, settings, analysis), key))


@xw.func
@xw.arg("hardpoints", ndim=2)
@xw.arg("settings", ndim=2)
@xw.arg("keys", ndim=2)
def SK_SWEEP(hardpoints, settings, keys=None, analysis="vertical"):
    """The per-step table (spills): travel (rack, roll angle) and the characteristics named in keys (all if blank)."""
    return _excel(lambda: sweep_table(solved(hardpoints, settings, analysis), keys))


@xw.func
@xw.arg("hardpoints", ndim=2)
@xw.arg("settings", ndim=2)
def SK_SENS(hardpoints, settings, key, coordinate, of="design"):
    """d(key)/d(coordinate), e.g. ("toe_deg", "hp14.z", "gain"): per mm of the coordinate in the hardpoints' frame."""
    return _excel(lambda: sensitivity_entry(sensitivity_of(hardpoints, settings), key, coordinate, of))
