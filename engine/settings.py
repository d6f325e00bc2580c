"""Simulation settings (the thesis's settings table, Table 4.1, plus solver limits).

Lengths in mm, angles in degrees, time in s. Sign conventions: static toe positive =
toe-in, static camber positive = top of the wheel leaning outward (ISO 8855).
"""
from dataclasses import MISSING, dataclass, fields

from .errors import DesignError, finite_number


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


#: limits on what a design may ask for (README "Bad input"); beyond them the input is refused
MAX_STEPS = 10_000                 # intervals of one sweep
MAX_TARGETS = MAX_STEPS + 1        # travels of one engine.vertical(travel_mm=...) call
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
_INTEGERS = ("steps", "max_iterations")
_OPTIONAL_NONE = ("cog_height_mm", "brake_front_fraction", "drive_front_fraction")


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
        x = finite_number(value, f"setting {name}:")
        if name in _INTEGERS:
            if x != int(x):
                raise DesignError(f"setting {name}: {value!r} is not a whole number")
            x = int(x)
        values[name] = x
    s = Settings(**values)
    _check(s)
    return s


def _at_most(name, value, limit, unit):
    if value > limit:
        raise DesignError(f"setting {name}: {value:g} is more than the limit of {limit:g}{unit}")


def _check(s):
    if s.steps < 1:
        raise DesignError(f"setting steps: {s.steps} must be at least 1")
    _at_most("steps", s.steps, MAX_STEPS, "")
    if s.bump_mm <= s.rebound_mm:
        raise DesignError(f"setting bump_mm ({s.bump_mm:g}) must be greater than rebound_mm ({s.rebound_mm:g})")
    _at_most("bump_mm", abs(s.bump_mm), MAX_TRAVEL_MM, " mm (either way)")
    _at_most("rebound_mm", abs(s.rebound_mm), MAX_TRAVEL_MM, " mm (either way)")
    if s.rack_travel_mm < 0:
        raise DesignError(f"setting rack_travel_mm: {s.rack_travel_mm:g} must not be negative")
    _at_most("rack_travel_mm", s.rack_travel_mm, MAX_RACK_TRAVEL_MM, " mm")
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
