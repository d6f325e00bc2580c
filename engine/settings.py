"""Simulation settings (the thesis's settings table, Table 4.1, plus solver limits and the
settings of the roll run, the bump-steer map and the steering package).

Lengths in mm, angles in degrees, time in s. Sign conventions: static toe positive =
toe-in, static camber positive = top of the wheel leaning outward (ISO 8855).
"""
import re
from dataclasses import MISSING, fields

import numpy as np

from .errors import DesignError, finite_number, quoted
from .records import record


@record(frozen=True)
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
MAX_STATIC_ANGLE_DEG = 45.0        # |static camber|, |static toe| (excluded)
#: the smallest tolerance: double precision resolves the constraints of a design within
#: +-10 m of its origin to about 1e-11 mm, so a tighter tolerance could never be met
MIN_TOLERANCE_MM = 1e-10

REQUIRED = tuple(f.name for f in fields(Settings) if f.default is MISSING)
TRAVEL_AT = ("wheel_centre", "contact_patch")
MAX_ROLL_DEG = 15.0
MAX_ROLL_STEPS = 1000
MAX_MAP_RACKS = 25
_OPTIONAL_NONE = ("cog_height_mm", "brake_front_fraction", "drive_front_fraction", "map_rack_mm",
                  "tyre_width_mm", "rack_travel_per_rev_mm")


@record(frozen=True)
class Range:
    """The values a number setting may take: from ``lo`` to ``hi`` (None: no bound that
    side), an end excluded where ``lo_open`` / ``hi_open``; ``whole``: a whole number;
    ``unit`` and ``note`` for the message that refuses a value outside it, which names
    the bound crossed ("must be at least 1", "is more than the limit of 500 mm") or, with
    ``say_range``, the whole range ("must be greater than 0 and at most 15 deg")."""
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    whole: bool = False
    unit: str = ""
    note: str = ""
    say_range: bool = False

    def __contains__(self, x):
        return ((self.lo is None or (x > self.lo if self.lo_open else x >= self.lo))
                and (self.hi is None or (x < self.hi if self.hi_open else x <= self.hi))
                and (not self.whole or x == int(x)))

    @property
    def words(self):
        """The range in words: "from 1 to 10000", "greater than 0 and at most 15 deg"."""
        if self.lo is not None and self.hi is not None and not (self.lo_open or self.hi_open):
            text = f"from {self.lo:g} to {self.hi:g}"
        else:
            ends = ((self.lo, "greater than" if self.lo_open else "at least"),
                    (self.hi, "less than" if self.hi_open else "at most"))
            text = " and ".join(f"{words} {end:g}" for end, words in ends if end is not None)
        return text + (f" {self.unit}" if self.unit else "")

    def refusal(self, x):
        """Why ``x`` (outside the range) is refused: "must be at least 1", ..."""
        unit = f" {self.unit}" if self.unit else ""
        if self.say_range:
            why = f"must be {'a whole number ' if self.whole else ''}{self.words}"
        elif self.lo is not None and (x <= self.lo if self.lo_open else x < self.lo):
            why = (f"must be greater than {self.lo:g}" if self.lo_open else
                   "must not be negative" if self.lo == 0 else f"must be at least {self.lo:g}")
        elif self.hi is not None and (x >= self.hi if self.hi_open else x > self.hi):
            why = f"must be less than {self.hi:g}{unit}" if self.hi_open else f"is more than the limit of {self.hi:g}{unit}"
        else:
            why = "is not a whole number"
        return why + (f" ({self.note})" if self.note else "")


#: The range of every number setting (README "Limits"); the one rule the engine checks
#: and the Input sheet's data validation is built from (addin.sheets.toolbook).
RANGES = {
    "bump_mm": Range(-MAX_TRAVEL_MM, MAX_TRAVEL_MM, unit="mm"),
    "rebound_mm": Range(-MAX_TRAVEL_MM, MAX_TRAVEL_MM, unit="mm"),
    "steps": Range(1, MAX_STEPS, whole=True),
    "rack_travel_mm": Range(0.0, MAX_RACK_TRAVEL_MM, unit="mm"),
    "tyre_loaded_radius_mm": Range(0.0, MAX_TYRE_RADIUS_MM, lo_open=True, unit="mm"),
    "wheelbase_mm": Range(0.0, MAX_LENGTH_MM, lo_open=True, unit="mm"),
    "static_camber_deg": Range(-MAX_STATIC_ANGLE_DEG, MAX_STATIC_ANGLE_DEG, True, True, unit="deg"),
    "static_toe_deg": Range(-MAX_STATIC_ANGLE_DEG, MAX_STATIC_ANGLE_DEG, True, True, unit="deg"),
    "tolerance": Range(MIN_TOLERANCE_MM, 1.0, hi_open=True, unit="mm",
                       note=f"{MIN_TOLERANCE_MM:g} mm is the smallest residual double precision reaches "
                            "reliably: no step could converge to less"),
    "max_iterations": Range(1, MAX_ITERATIONS, whole=True),
    "max_time_s": Range(0.0, MAX_TIME_S, lo_open=True, unit="s"),
    "cog_height_mm": Range(0.0, MAX_LENGTH_MM, lo_open=True, unit="mm"),
    "brake_front_fraction": Range(0.0, 1.0),
    "drive_front_fraction": Range(0.0, 1.0),
    "roll_deg": Range(0.0, MAX_ROLL_DEG, lo_open=True, unit="deg", say_range=True),
    "roll_steps": Range(1, MAX_ROLL_STEPS, whole=True, say_range=True),
    "tyre_width_mm": Range(0.0, lo_open=True, unit="mm"),
    "rack_travel_per_rev_mm": Range(0.0, lo_open=True, unit="mm"),
}


def check_setting(name, value, prefix="setting "):
    """The number ``value`` of the setting ``name`` as float, or int for a whole one, or
    DesignError "<prefix><name>: <value> <why>" outside its range (RANGES); the Numbers
    rule of engine.errors.finite_number first."""
    r = RANGES[name]
    x = finite_number(value, f"{prefix}{name}:")
    if x not in r:
        raise DesignError(f"{prefix}{name}: {x:g} {r.refusal(x)}")
    return int(x) if r.whole else x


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
        elif name in _PARSERS:
            values[name] = _PARSERS[name](value)
        else:
            values[name] = check_setting(name, value)
    s = Settings(**values)
    if s.bump_mm <= s.rebound_mm:
        raise DesignError(f"setting bump_mm ({s.bump_mm:g}) must be greater than rebound_mm ({s.rebound_mm:g})")
    if s.map_rack_mm is not None:
        check_racks(s.map_rack_mm, s.rack_travel_mm, "setting map_rack_mm")
    return s


def check_steering(rack_travel_mm, steps, prefix=""):
    """(rack_travel_mm, steps) as float and int - the steering run's range -T..+T and its
    intervals - or DesignError naming ``prefix`` + the name (RANGES)."""
    return check_setting("rack_travel_mm", rack_travel_mm, prefix), check_setting("steps", steps, prefix)


def check_roll(roll_deg, roll_steps, prefix=""):
    """(roll_deg, roll_steps) as float and int, or DesignError naming ``prefix`` + the name
    (RANGES: 0 < roll_deg <= MAX_ROLL_DEG, roll_steps a whole number 1..MAX_ROLL_STEPS)."""
    return check_setting("roll_deg", roll_deg, prefix), check_setting("roll_steps", roll_steps, prefix)


def check_racks(racks, rack_travel_mm, where):
    """Refuse rack positions beyond the rack travel (DesignError naming ``where``)."""
    beyond = [r for r in racks if abs(r) > rack_travel_mm * (1 + 1e-12)]
    if beyond:
        raise DesignError(f"{where}: {beyond[0]:g} mm is beyond the rack travel "
                          f"(rack_travel_mm = {rack_travel_mm:g})")
