"""Simulation settings (the thesis's settings table, Table 4.1, plus solver limits and the
settings of the roll run, the bump-steer map and the steering package).

Lengths in mm, angles in degrees, time in s. Sign conventions: static toe positive =
toe-in, static camber positive = top of the wheel leaning outward (ISO 8855).
"""
import re
from dataclasses import MISSING, dataclass, fields

import numpy as np

from .errors import DesignError, finite_number, quoted


@dataclass(frozen=True)
class Settings:
    """Validated settings of one design.

    bump_mm / rebound_mm: wheel-centre travel from design, + up (rebound is negative).
    steps: number of intervals from rebound to bump (and from -rack to +rack).
    rack_travel_mm: rack travel from centre to one end.
    tolerance: largest constraint residual (mm) a solved step may keep.
    max_iterations: Newton iterations allowed for one step attempt.
    max_time_s: wall time allowed for one sweep; the sweep stops with what converged.
    cog_height_mm, brake_front_fraction, drive_front_fraction: optional, for % anti-dive
    and % anti-lift (fractions of the braking / driving force on the front axle, 0..1).
    travel_at: where wheel travel is measured (vertical run, roll, map): "wheel_centre"
    (the wheel centre's height, as the thesis) or "contact_patch" (the tyre contact
    centre's height, as Lotus SHARK and ADAMS/Car measure bump travel).
    roll_deg / roll_steps: the roll run goes from -roll_deg to +roll_deg (ISO: + = body's
    left side up) in roll_steps intervals (0 is always a step); 0 < roll_deg <= 15.
    map_rack_mm: rack positions of the bump-steer map (mm, + towards the vehicle's left),
    each within +-rack_travel_mm; None = -T, -T/2, 0, T/2, T with T = rack_travel_mm.
    tyre_width_mm: optional, added to the kerb-to-kerb turning-circle diameter.
    rack_travel_per_rev_mm: optional c-factor (rack travel per steering-wheel turn), for
    the overall steering ratio.
    """
    bump_mm: float
    rebound_mm: float
    steps: int
    rack_travel_mm: float
    tyre_loaded_radius_mm: float
    wheelbase_mm: float
    static_camber_deg: float
    static_toe_deg: float
    tolerance: float = 1e-6
    max_iterations: int = 100
    max_time_s: float = 60.0
    cog_height_mm: float | None = None
    brake_front_fraction: float | None = None
    drive_front_fraction: float | None = None
    travel_at: str = "wheel_centre"
    roll_deg: float = 3.0
    roll_steps: int = 20
    map_rack_mm: tuple | None = None
    tyre_width_mm: float | None = None
    rack_travel_per_rev_mm: float | None = None

    @property
    def map_racks(self):
        """The bump-steer map's rack positions (mm): map_rack_mm, or -T, -T/2, 0, T/2, T."""
        if self.map_rack_mm is not None:
            return self.map_rack_mm
        t = self.rack_travel_mm
        return tuple(sorted({-t, -t / 2, 0.0, t / 2, t}))


#: limits on what a design may ask for (README "Bad input"); beyond them the input is refused
MAX_STEPS = 10_000                 # intervals of one sweep
MAX_TRAVELS = MAX_STEPS + 1        # travels of one engine function's travel_mm argument
MAX_TRAVEL_MM = 1000.0             # |bump_mm|, |rebound_mm|, |travel_mm| values
MAX_RACK_TRAVEL_MM = 500.0
MAX_TYRE_RADIUS_MM = 2000.0
MAX_LENGTH_MM = 20_000.0           # wheelbase, CoG height
MAX_ITERATIONS = 1000
MAX_TIME_S = 3600.0
#: the smallest tolerance: double precision resolves the constraints of a design within
#: +-10 m of its origin to about 1e-11 mm, so a tighter tolerance could never be met
MIN_TOLERANCE_MM = 1e-10

REQUIRED = tuple(f.name for f in fields(Settings) if f.default is MISSING)
TRAVEL_AT = ("wheel_centre", "contact_patch")
MAX_ROLL_DEG = 15.0
MAX_ROLL_STEPS = 1000
MAX_MAP_RACKS = 25
_INTEGERS = ("steps", "max_iterations", "roll_steps")
_OPTIONAL_NONE = ("cog_height_mm", "brake_front_fraction", "drive_front_fraction", "map_rack_mm",
                  "tyre_width_mm", "rack_travel_per_rev_mm")


def _travel_at(value):
    text = str(value).strip().lower() if isinstance(value, str) else value
    if text not in TRAVEL_AT:
        raise DesignError(f"setting travel_at: {quoted(value)} is not one of {', '.join(TRAVEL_AT)}")
    return text


def rack_positions(value, where):
    """Rack positions (tuple, mm) from a list or array, a number or a text "-40, 0, 40"."""
    if isinstance(value, str):
        items = [v for v in re.split(r"[,;\s]+", value.strip()) if v]
    else:
        items = list(np.atleast_1d(np.asarray(value, dtype=object)).ravel())
    if not items:
        raise DesignError(f"{where} is empty: give at least one rack position")
    if len(items) > MAX_MAP_RACKS:
        raise DesignError(f"{where}: {len(items)} rack positions, at most {MAX_MAP_RACKS}")
    racks = tuple(finite_number(v, f"{where}:") for v in items)
    if len(set(racks)) < len(racks):
        raise DesignError(f"{where}: a rack position appears twice")
    return racks


_PARSERS = {"travel_at": _travel_at, "map_rack_mm": lambda v: rack_positions(v, "setting map_rack_mm")}


def settings_from_dict(raw):
    """Build Settings from a plain dict (design JSON "settings"), checking every value."""
    if not isinstance(raw, dict):
        raise DesignError("settings must be a table of name: value")
    known = {f.name for f in fields(Settings)}
    unknown = sorted(set(raw) - known)
    if unknown:
        raise DesignError(f"unknown setting {unknown[0]!r} (known: {', '.join(sorted(known))})")
    missing = [n for n in REQUIRED if n not in raw]
    if missing:
        raise DesignError(f"setting {missing[0]} is missing")
    values = {}
    for name, value in raw.items():
        if name in _OPTIONAL_NONE and value is None:
            values[name] = None
            continue
        if name in _PARSERS:
            values[name] = _PARSERS[name](value)
            continue
        x = finite_number(value, f"setting {name}:")
        if name in _INTEGERS:
            if x != int(x):
                raise DesignError(f"setting {name}: {value!r} is not a whole number")
            x = int(x)
        values[name] = x
    s = Settings(**values)
    _check(s)
    return s


def _at_most(name, value, limit, unit, prefix="setting "):
    if value > limit:
        raise DesignError(f"{prefix}{name}: {value:g} is more than the limit of {limit:g}{unit}")


def _check(s):
    check_steering(s.rack_travel_mm, s.steps, "setting ")
    if s.bump_mm <= s.rebound_mm:
        raise DesignError(f"setting bump_mm ({s.bump_mm:g}) must be greater than rebound_mm ({s.rebound_mm:g})")
    _at_most("bump_mm", abs(s.bump_mm), MAX_TRAVEL_MM, " mm (either way)")
    _at_most("rebound_mm", abs(s.rebound_mm), MAX_TRAVEL_MM, " mm (either way)")
    if s.tyre_loaded_radius_mm <= 0:
        raise DesignError(f"setting tyre_loaded_radius_mm: {s.tyre_loaded_radius_mm:g} must be greater than 0")
    _at_most("tyre_loaded_radius_mm", s.tyre_loaded_radius_mm, MAX_TYRE_RADIUS_MM, " mm")
    if s.wheelbase_mm <= 0:
        raise DesignError(f"setting wheelbase_mm: {s.wheelbase_mm:g} must be greater than 0")
    _at_most("wheelbase_mm", s.wheelbase_mm, MAX_LENGTH_MM, " mm")
    if not 0 < s.tolerance < 1:
        raise DesignError(f"setting tolerance: {s.tolerance:g} must be between 0 and 1 mm")
    if s.tolerance < MIN_TOLERANCE_MM:
        raise DesignError(f"setting tolerance: {s.tolerance:g} mm is below {MIN_TOLERANCE_MM:g} mm, the "
                          "smallest residual double precision reaches reliably: no step could converge")
    if s.max_iterations < 1:
        raise DesignError(f"setting max_iterations: {s.max_iterations} must be at least 1")
    _at_most("max_iterations", s.max_iterations, MAX_ITERATIONS, "")
    if s.max_time_s <= 0:
        raise DesignError(f"setting max_time_s: {s.max_time_s:g} must be greater than 0")
    _at_most("max_time_s", s.max_time_s, MAX_TIME_S, " s")
    if abs(s.static_camber_deg) >= 45 or abs(s.static_toe_deg) >= 45:
        raise DesignError("settings static_camber_deg and static_toe_deg must be within +-45 deg")
    if s.cog_height_mm is not None and s.cog_height_mm <= 0:
        raise DesignError(f"setting cog_height_mm: {s.cog_height_mm:g} must be greater than 0")
    if s.cog_height_mm is not None:
        _at_most("cog_height_mm", s.cog_height_mm, MAX_LENGTH_MM, " mm")
    for name in ("brake_front_fraction", "drive_front_fraction"):
        v = getattr(s, name)
        if v is not None and not 0 <= v <= 1:
            raise DesignError(f"setting {name}: {v:g} must be between 0 and 1")
    check_roll(s.roll_deg, s.roll_steps, "setting ")
    for name in ("tyre_width_mm", "rack_travel_per_rev_mm"):
        v = getattr(s, name)
        if v is not None and v <= 0:
            raise DesignError(f"setting {name}: {v:g} must be greater than 0")
    if s.map_rack_mm is not None:
        check_racks(s.map_rack_mm, s.rack_travel_mm, "setting map_rack_mm")


def check_steering(rack_travel_mm, steps, prefix=""):
    """(rack_travel_mm, steps) as float and int, or DesignError naming ``prefix`` + the
    name (1 <= steps <= MAX_STEPS, a whole number; 0 <= rack_travel_mm <=
    MAX_RACK_TRAVEL_MM): the sweep range of the steering run (and the vertical run's steps)."""
    n = finite_number(steps, f"{prefix}steps:")
    if n != int(n):
        raise DesignError(f"{prefix}steps: {quoted(steps)} is not a whole number")
    if n < 1:
        raise DesignError(f"{prefix}steps: {n:g} must be at least 1")
    _at_most("steps", n, MAX_STEPS, "", prefix)
    travel = finite_number(rack_travel_mm, f"{prefix}rack_travel_mm:")
    if travel < 0:
        raise DesignError(f"{prefix}rack_travel_mm: {travel:g} must not be negative")
    _at_most("rack_travel_mm", travel, MAX_RACK_TRAVEL_MM, " mm", prefix)
    return travel, int(n)


def check_roll(roll_deg, roll_steps, prefix=""):
    """(roll_deg, roll_steps) as float and int, or DesignError naming ``prefix`` + the name
    (0 < roll_deg <= MAX_ROLL_DEG, 1 <= roll_steps <= MAX_ROLL_STEPS, a whole number)."""
    phi = finite_number(roll_deg, f"{prefix}roll_deg:")
    if not 0 < phi <= MAX_ROLL_DEG:
        raise DesignError(f"{prefix}roll_deg: {phi:g} must be greater than 0 and at most {MAX_ROLL_DEG:g} deg")
    n = finite_number(roll_steps, f"{prefix}roll_steps:")
    if n != int(n) or not 1 <= n <= MAX_ROLL_STEPS:
        raise DesignError(f"{prefix}roll_steps: {quoted(roll_steps)} must be a whole number from 1 to "
                          f"{MAX_ROLL_STEPS}")
    return phi, int(n)


def check_racks(racks, rack_travel_mm, where):
    """Refuse rack positions beyond the rack travel (DesignError naming ``where``)."""
    beyond = [r for r in racks if abs(r) > rack_travel_mm * (1 + 1e-12)]
    if beyond:
        raise DesignError(f"{where}: {beyond[0]:g} mm is beyond the rack travel "
                          f"(rack_travel_mm = {rack_travel_mm:g})")
