"""The steering package: turning circle, Ackermann and rack gain (formulas; numpy only).

Steer angles delta are from straight ahead (the design heading), as magnitudes; inner =
the wheel on the inside of the turn. Degrees in and out; L = wheelbase, t = track, mm.

* ideal (Ackermann) geometry: cot(delta_o) - cot(delta_i) = t / L
* turning-circle radius R = L (cot delta_i + cot delta_o) / 2: from the turn centre to the
  vehicle centre line at the rear axle (the definition Lotus SHARK prints); NaN at
  straight ahead
* kerb-to-kerb turning-circle diameter of the outer front wheel: 2 sqrt(L^2 + (R + t/2)^2),
  plus the tyre width when it is given
* Ackermann error: delta_o - delta_o,ideal(delta_i); + when the outer wheel steers more
  than ideal (towards parallel steer)
* K (the thesis's percent Ackermann): (delta_i - delta_o)/(delta_i,ideal(delta_o) - delta_o) x 100
* percent Ackermann at the same turning radius:
  (delta_i - delta_o)/(delta_i,ideal(R) - delta_o,ideal(R)) x 100, with
  delta_i,ideal(R) = atan(L/(R - t/2)), delta_o,ideal(R) = atan(L/(R + t/2))
* overall steering ratio: 360 / (c |rack gain|), c = rack travel per steering-wheel turn
  (mm/rev), rack gain in deg of mean steer per mm of rack

Tracks (chosen by the caller, engine.characteristics.steering_characteristics): the
Ackermann quantities use the design wheel-centre track (as K always has), the
kerb-to-kerb diameter the design contact-centre track (where the tyre meets the kerb).
"""
import numpy as np

STRAIGHT_RAD = 1e-6  # a wheel steered less than this (rad) counts as straight ahead
_RAD = np.pi / 180.0


def ideal_outer_deg(inner_deg, track_mm, wheelbase_mm):
    """Outer-wheel angle of ideal Ackermann geometry for the inner angle (0 at 0)."""
    ti = np.radians(inner_deg)
    return np.degrees(np.arctan2(np.sin(ti), np.cos(ti) + track_mm / wheelbase_mm * np.sin(ti)))


def ackermann_pct(inner_deg, outer_deg, track_mm, wheelbase_mm):
    """K = (ti - to)/(ti_ideal - to) * 100, ideal from cot(to) - cot(ti) = track/wheelbase.

    NaN where the outer wheel is not steered (K undefined at straight ahead).
    """
    ti, to = np.radians(inner_deg), np.radians(outer_deg)
    with np.errstate(divide="ignore", invalid="ignore"):
        ideal = np.arctan2(1.0, 1.0 / np.tan(to) - track_mm / wheelbase_mm)
        k = (ti - to) / (ideal - to) * 100.0
    return np.where(to > STRAIGHT_RAD, k, np.nan)


def turning_radius_mm(inner_deg, outer_deg, wheelbase_mm):
    """R = L (cot ti + cot to) / 2, mm; NaN where a wheel is straight ahead."""
    ti, to = np.asarray(inner_deg) * _RAD, np.asarray(outer_deg) * _RAD   # complex-step safe
    steered = (np.real(ti) > STRAIGHT_RAD) & (np.real(to) > STRAIGHT_RAD)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = wheelbase_mm * (1.0 / np.tan(ti) + 1.0 / np.tan(to)) / 2.0
    return np.where(steered, r, np.nan)


def kerb_diameter_mm(radius_mm, wheelbase_mm, track_mm, tyre_width_mm=0.0):
    """Outer front wheel's kerb-to-kerb diameter 2 sqrt(L^2 + (R + t/2)^2) + tyre width."""
    return 2.0 * np.sqrt(wheelbase_mm ** 2 + (radius_mm + track_mm / 2.0) ** 2) + tyre_width_mm


def ackermann_radius_pct(inner_deg, outer_deg, radius_mm, track_mm, wheelbase_mm):
    """(ti - to)/(ti,ideal(R) - to,ideal(R)) * 100 at the turning radius R (NaN where R is)."""
    ideal_i = np.arctan2(wheelbase_mm, radius_mm - track_mm / 2.0)
    ideal_o = np.arctan2(wheelbase_mm, radius_mm + track_mm / 2.0)
    return np.radians(np.asarray(inner_deg) - outer_deg) / (ideal_i - ideal_o) * 100.0


def steering_ratio(rack_gain_deg_per_mm, rack_travel_per_rev_mm):
    """Overall steering ratio 360 / (c |gain|); None without c or without rack gain."""
    if rack_travel_per_rev_mm is None or not np.all(rack_gain_deg_per_mm):
        return None
    return 360.0 / (rack_travel_per_rev_mm * rack_gain_deg_per_mm * np.sign(np.real(rack_gain_deg_per_mm)))


def _at(values, i):
    return None if i is None or not np.isfinite(values[i]) else float(values[i])


LOCK_TURNS = ("left", "right")


def lock_ends(rack_travel_mm, rack_gain_deg_per_mm):
    """{"left": rack (mm), "right": rack}: the full-rack end (+-rack_travel_mm) that turns
    the car each way - the end whose mean steer (rack gain x rack, + to the left) is to
    that side; rack_gain_deg_per_mm must not be 0."""
    left = np.copysign(rack_travel_mm, rack_gain_deg_per_mm)
    return {"left": left, "right": -left}


def summary(rack, chars, rack_travel_mm, rack_gain_deg_per_mm, rack_travel_per_rev_mm):
    """The steering run's summary: rack gain at centre, steering ratio and lock values.

    rack: solved rack positions (n,), chars: the steering characteristics at them. The
    lock of each turn direction is the full-rack end (+-rack_travel_mm) that steers the car
    that way (from the sign of the rack gain); its values are None when the run did not
    reach it (see the run's ``stopped``).
    """
    out = {"rack_gain_deg_per_mm": rack_gain_deg_per_mm,
           "steering_ratio": steering_ratio(rack_gain_deg_per_mm, rack_travel_per_rev_mm)}
    ends = lock_ends(rack_travel_mm, rack_gain_deg_per_mm) if rack_gain_deg_per_mm else {}
    for turn in LOCK_TURNS:
        end = ends.get(turn)
        hit = np.flatnonzero(rack == end) if end is not None else []
        i = int(hit[0]) if len(hit) else None
        out[f"{turn}_lock_rack_mm"] = end
        for key, col in (("inner_deg", "steer_inner_deg"), ("outer_deg", "steer_outer_deg"),
                         ("radius_mm", "turning_radius_mm"), ("kerb_diameter_mm", "kerb_diameter_mm")):
            out[f"{turn}_lock_{key}"] = _at(chars[col], i)
    return out
