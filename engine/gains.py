"""The gains: one definition for engine.vertical, engine.bump_steer_map,
engine.sensitivity and engine.solve_targets (units: engine.results.GAIN_UNITS).

* Secant gains, per m of wheel travel: (value at +GAIN_TRAVEL_MM - value at
  -GAIN_TRAVEL_MM) / (2 GAIN_TRAVEL_MM), GAIN_TRAVEL_MM = 10 mm; the vertical run's for
  its GAIN_KEYS, the bump-steer map's per rack position for MAP_KEYS.
* Anti characteristics at design: the side-view slopes (tan, ANTI_KEYS) and, where the
  settings give the CoG height and the axle's share of the force, as % of the full
  anti: % = tan x share x wheelbase / CoG height x 100. Front axle: % anti-dive on the
  front braking share (brake_front_fraction), % anti-lift on the front driving share
  (drive_front_fraction); rear axle: % anti-squat on the rear driving share
  1 - drive_front_fraction.

Every function takes values or derivatives alike (numbers or arrays), so the
sensitivity differentiates the very same definition.
"""
from .results import ANTI_KEYS, GAIN_KEYS, GAIN_TRAVEL_MM, vertical_keys

#: the wheel travels a gain needs (mm)
GAIN_TRAVELS_MM = (-GAIN_TRAVEL_MM, 0.0, GAIN_TRAVEL_MM)
#: % anti gains: key -> (its tan, the fraction setting of the axle's share, True: the share
#: is 1 - that fraction, the rear axle's)
ANTI_PCT = {"anti_dive_pct": ("anti_dive_tan", "brake_front_fraction", False),
            "anti_lift_pct": ("anti_lift_tan", "drive_front_fraction", False),
            "anti_squat_pct": ("anti_squat_tan", "drive_front_fraction", True)}


def secant_per_m(at_minus, at_plus):
    """The gain per m of wheel travel from the values at -GAIN_TRAVEL_MM and +GAIN_TRAVEL_MM."""
    return (at_plus - at_minus) * (1000.0 / (2 * GAIN_TRAVEL_MM))


def anti_pct_keys(design):
    """The % anti gains of the design's axle: front anti-dive and anti-lift, rear anti-squat."""
    return ("anti_squat_pct",) if design.axle == "rear" else ("anti_dive_pct", "anti_lift_pct")


def anti_pct_factor(settings, key):
    """% anti per unit tan of the % gain ``key`` (ANTI_PCT): the axle's share x wheelbase /
    CoG height x 100, or None when cog_height_mm or the fraction is not set."""
    _, fraction_name, rear = ANTI_PCT[key]
    fraction = getattr(settings, fraction_name)
    if fraction is None or settings.cog_height_mm is None:
        return None
    return ((1.0 - fraction) if rear else fraction) * settings.wheelbase_mm / settings.cog_height_mm * 100.0


def vertical_gains(design, rows_at, secants=True):
    """The vertical gains of ``design`` from rows_at(key, travel) -> the key's value (or its
    derivatives) at a travel of GAIN_TRAVELS_MM: the secants of its GAIN_KEYS (None when
    not ``secants``: -10 or +10 mm was not reached), its anti slopes at design and the %
    anti of its axle (None without their settings)."""
    keys = vertical_keys(design)
    out = {k: secant_per_m(rows_at(k, -GAIN_TRAVEL_MM), rows_at(k, GAIN_TRAVEL_MM)) if secants else None
           for k in GAIN_KEYS if k in keys}
    out.update({k: rows_at(k, 0.0) for k in ANTI_KEYS if k in keys})
    for key in anti_pct_keys(design):
        factor = anti_pct_factor(design.settings, key)
        out[key] = None if factor is None else out[ANTI_PCT[key][0]] * factor
    return out
