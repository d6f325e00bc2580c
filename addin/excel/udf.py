"""Worksheet functions SK_CHAR, SK_GAIN and SK_SWEEP (xlwings UDFs) over the engine.

Excel passes ranges as 2-D lists with blanks as None; the functions read them as the
Input sheet lays them out:

* ``hardpoints``: either a table with a header row naming ``X``, ``Y``, ``Z`` (like the
  Input sheet's hardpoint table with its header, e.g. ``Input!F6:L27``; a ``Body``
  column is read too) or bare rows of four cells ``code, x, y, z``. Codes are ``hp<n>``;
  rows without a code are skipped.
* ``settings``: rows holding a setting key (``bump_mm``, ``frame``, ...) and its value
  in the second column of the range: ``Input!A7:D21`` (label, value, unit, key) or
  two-column ``key, value`` rows. The hardpoint frame is the ``frame`` setting
  (default ``cevt``, as in the CEVT template).

Bad input gives an Excel-style error text naming the problem, e.g.
``"#VALUE! hp7: y is not a number"``; a value the engine leaves undefined or a travel
outside the solved range gives ``"#N/A ..."``. Solved sweeps are cached by their inputs
(the raw cell values), so recalculating a sheet of these functions solves each distinct
design once; a repeated call only looks the result up.
"""

from __future__ import annotations

import re
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np
import xlwings as xw

import engine
from engine.errors import finite_number, quoted
from addin.sheets.kinds import X_KEYS
from addin.sheets.toolbook import FRAMES, SETTINGS, STEER_MODES

CACHE_SIZE = 64
ANALYSES = ("vertical", "steering")

_CODE = re.compile(r"^\s*(hp\d+)\s*$", re.IGNORECASE)
_AXIS = re.compile(r"^\s*([xyz])(\s*\[.*\])?\s*$", re.IGNORECASE)
_SETTING_KEYS = {s.key for s in SETTINGS}
_REQUIRED_SETTINGS = [s.key for s in SETTINGS if s.required and s.engine]
_INTEGER_SETTINGS = ("steps", "max_iterations")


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
    """(code -> [x, y, z], code -> body) from a hardpoint range."""
    rows = _rows(values)
    header = next((i for i, row in enumerate(rows)
                   if {m.group(1).upper() for v in row if isinstance(v, str) for m in [_AXIS.match(v)] if m}
                   == {"X", "Y", "Z"}), None)
    if header is None:
        xyz_cols, body_col, data = (1, 2, 3), None, rows
    else:
        labels = [v.strip().lower() if isinstance(v, str) else "" for v in rows[header]]
        xyz_cols = tuple(next(i for i, v in enumerate(rows[header]) if isinstance(v, str)
                              and (m := _AXIS.match(v)) and m.group(1).lower() == axis) for axis in "xyz")
        body_col = labels.index("body") if "body" in labels else None
        data = rows[header + 1:]
    points: dict[str, list[float]] = {}
    bodies: dict[str, str] = {}
    for row in data:
        code = next((m.group(1).lower() for v in row if isinstance(v, str) for m in [_CODE.match(v)] if m), None)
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


def parse_settings(values) -> tuple[str, dict[str, float | int], str]:
    """(frame, settings for the engine, steering mode) from a settings range."""
    raw: dict[str, object] = {}
    for row in _rows(values):
        key = next((v.strip() for v in row if isinstance(v, str) and v.strip() in _SETTING_KEYS), None)
        if key is not None:
            raw[key] = row[1] if len(row) > 1 else None
    frame = str(raw.pop("frame", None) or "cevt").strip().lower()
    if frame not in FRAMES:
        raise UdfInputError(f"frame: {quoted(frame)} is not one of {', '.join(FRAMES)}")
    mode = str(raw.pop("steer_mode", None) or "ground").strip().lower()
    if mode not in STEER_MODES:
        raise UdfInputError(f"steer_mode: {quoted(mode)} is not one of {', '.join(STEER_MODES)}")
    missing = [key for key in _REQUIRED_SETTINGS if key not in raw]
    if missing:
        raise UdfInputError(f"settings: {', '.join(missing)} not in the range")
    settings: dict[str, float | int] = {}
    for key, value in raw.items():
        if value is None or isinstance(value, str) and not value.strip():
            if key in _REQUIRED_SETTINGS:
                raise UdfInputError(f"setting {key} is empty")
            continue
        number = _number(value, f"setting {key}")
        settings[key] = int(number) if key in _INTEGER_SETTINGS and number == int(number) else number
    return frame, settings, mode


# --- solving, with the cache ----------------------------------------------------------

@dataclass
class Solved:
    """One solved sweep, its design, and what the functions need from it."""

    analysis: str
    design: engine.Design
    travel: np.ndarray
    characteristics: dict[str, np.ndarray]
    gains: dict[str, float | None]
    stopped: dict | None
    sweep: engine.SweepResult | None = None
    between: dict[float, engine.SweepResult] = field(default_factory=dict)

    def at(self, travel: float) -> engine.SweepResult:
        """The vertical solution at a wheel travel between the sweep's steps, solved once
        from the nearest solved step's pose (engine.vertical_near: no second sweep)."""
        if travel not in self.between:
            self.between[travel] = engine.vertical_near(self.design, self.sweep, [travel])
        return self.between[travel]


_cache: OrderedDict[tuple, Solved] = OrderedDict()


def _frozen(values) -> tuple:
    return tuple(tuple(row) for row in _rows(values))


def solved(hardpoints, settings, analysis: str = "vertical") -> Solved:
    """The sweep for these ranges, solved once and then served from the cache."""
    if analysis not in ANALYSES:
        raise UdfInputError(f"analysis: {quoted(analysis)} is not one of {', '.join(ANALYSES)}")
    key = (analysis, _frozen(hardpoints), _frozen(settings))
    hit = _cache.get(key)
    if hit is not None:
        _cache.move_to_end(key)
        return hit
    points, bodies = parse_hardpoints(hardpoints)
    frame, values, mode = parse_settings(settings)
    design = {"frame": frame, "hardpoints": points, "settings": values}
    if bodies:
        design["bodies"] = bodies
    design = engine.load_design(design)
    result = (engine.vertical(design) if analysis == "vertical"
              else engine.steering(design, mode=mode))
    entry = Solved(analysis, design, np.asarray(result.travel, dtype=float),
                   {k: np.asarray(v, dtype=float) for k, v in result.characteristics.items()},
                   dict(result.gains), result.stopped, result)
    _cache[key] = entry
    if len(_cache) > CACHE_SIZE:
        _cache.popitem(last=False)
    return entry


def clear_cache() -> None:
    """Forget every solved sweep."""
    _cache.clear()


# --- the values -------------------------------------------------------------------------

def _known(key, keys, what: str) -> str:
    key = str(key or "").strip()
    if key not in keys:
        raise UdfInputError(f"{what} {quoted(key)} is not one of {', '.join(keys)}")
    return key


def characteristic_at(sweep: Solved, key, travel_mm) -> float:
    """A characteristic at a wheel travel within the solved sweep: the engine's value at
    a solved step, and an exact solve at that travel between steps."""
    key = _known(key, list(sweep.characteristics), "key")
    travel = _number(travel_mm, "travel_mm")
    low, high = sweep.travel[0], sweep.travel[-1]
    if not low - 1e-9 <= travel <= high + 1e-9:
        reason = f" ({sweep.stopped['reason']})" if sweep.stopped else ""
        raise NotAvailable(f"travel {travel:g} mm is outside the solved range {low:g}..{high:g} mm{reason}")
    exact = np.flatnonzero(np.isclose(sweep.travel, travel, rtol=0, atol=1e-9))
    if exact.size:
        value = sweep.characteristics[key][exact[0]]
    else:
        point = sweep.at(travel)
        if not len(point.travel):
            raise NotAvailable(f"no solution at {travel:g} mm")
        value = point.characteristics[key][0]
    if not np.isfinite(value):
        raise NotAvailable(f"{key} is not defined at {travel:g} mm")
    return float(value)


def gain(sweep: Solved, key) -> float:
    """A gain of the vertical sweep (units: engine.GAIN_UNITS)."""
    key = _known(key, list(sweep.gains), "gain")
    value = sweep.gains[key]
    if value is None:
        raise NotAvailable(f"gain {key} is not available for these inputs")
    return float(value)


def sweep_table(sweep: Solved, keys) -> list[list]:
    """Header row (x key, then ``keys``) and one row per step; undefined values blank."""
    wanted = [str(v).strip() for row in _rows(keys) for v in row if v not in (None, "")]
    if len(wanted) == 1 and "," in wanted[0]:
        wanted = [k.strip() for k in wanted[0].split(",") if k.strip()]
    wanted = [_known(k, list(sweep.characteristics), "key") for k in wanted] or list(sweep.characteristics)
    table = np.column_stack([sweep.travel] + [sweep.characteristics[k] for k in wanted])
    body = table.astype(object)
    body[~np.isfinite(table)] = None
    return [[X_KEYS[sweep.analysis], *wanted], *body.tolist()]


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
def SK_CHAR(hardpoints, settings, key, travel_mm):
    """A characteristic (e.g. "camber_deg") at a wheel travel in mm (+ bump) from the vertical sweep."""
    return _excel(lambda: characteristic_at(solved(hardpoints, settings), key, travel_mm))


@xw.func
@xw.arg("hardpoints", ndim=2)
@xw.arg("settings", ndim=2)
def SK_GAIN(hardpoints, settings, key):
    """A gain of the vertical sweep (secant between -10 and +10 mm, per metre), e.g. "camber_deg"."""
    return _excel(lambda: gain(solved(hardpoints, settings), key))


@xw.func
@xw.arg("hardpoints", ndim=2)
@xw.arg("settings", ndim=2)
@xw.arg("keys", ndim=2)
def SK_SWEEP(hardpoints, settings, keys=None, analysis="vertical"):
    """The per-step table (spills): travel (or rack) and the characteristics named in keys (all if blank)."""
    return _excel(lambda: sweep_table(solved(hardpoints, settings, str(analysis or "vertical").strip().lower()),
                                      keys))
