"""Each analysis' result as one table of steps: what a run sheet's per-step table, its
design-value table and its charts read.

The vertical run is one already (``engine.SweepResult.to_dict()``: the x values, one list
per characteristic, ``points`` code -> one (x, y, z) per step, ``residual_mm``, ``gains``,
``summary``). The others are turned into that form here, with ISO signs as the engine
gives them (the sheets turn them into their frame):

* steering: plus the turning curvature 1/R (``turning_curvature_per_m``), which, unlike
  the turning radius, is finite through straight ahead;
* roll (``engine.roll``): x = roll angle; the wheel travels join the characteristics;
  the points of both wheels are kept apart as ``hp9@left`` / ``hp9@right``; the roll
  steer in % (one value of the run) goes to ``summary``;
* the bump-steer map (``engine.bump_steer_map``, arrays [rack][travel]): x = wheel
  travel, one column per characteristic and rack position (``toe_deg@-41.3``: toe at
  rack -41.3 mm, :func:`at_rack`), the change of each charted characteristic from its
  value at design height at the same rack position (:data:`CHANGES`), points per rack
  position (``hp9@-41.3``), the residual of a travel row the largest over the rack
  positions, and ``gains`` per rack position when the result carries them
  (``addin.actions`` adds the secants).
"""

from __future__ import annotations

import math
import re

#: The bump-steer map's charted quantities: the change of a pose characteristic with
#: wheel travel at one rack position from its value at design height at that rack
#: position (key -> (characteristic, label)), so the curves of every rack position
#: start at 0 at travel 0 and bump steer reads off directly.
CHANGES = {"toe_change_deg": ("toe_deg", "Toe change"), "camber_change_deg": ("camber_deg", "Camber change"),
           "caster_change_deg": ("caster_deg", "Caster change"), "kpi_change_deg": ("kpi_deg", "KPI change"),
           "track_change_mm": ("track_mm", "Track width change"),
           "wc_x_change_mm": ("wc_x_mm", "Wheel centre X change")}
SIDES = ("left", "right")

_AT_RACK = re.compile(r"^(.*)@([-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)$")


def at_rack(key: str, rack_mm: float) -> str:
    """The key of ``key``'s values at one rack position (mm): ``toe_deg@-41.3`` (short, as
    machine keys on a sheet must fit their columns; the label says "rack -41.3 mm")."""
    return f"{key}@{0.0 + round(rack_mm, 9):g}"


def rack_of(key: str) -> tuple[str, float] | None:
    """(key, rack position in mm) of a key made by :func:`at_rack`, else None."""
    match = _AT_RACK.match(key)
    return (match.group(1), float(match.group(2))) if match else None


def _finite(value) -> bool:
    return isinstance(value, (int, float)) and math.isfinite(value)


def steering_steps(result: dict) -> dict:
    """The steering run with its turning curvature: 1000 / R (1/m), signed by the mean
    steer angle (+ turning left, ISO yaw), 0 straight ahead."""
    chars = result["characteristics"]
    curvature = []
    for radius, left, right in zip(chars["turning_radius_mm"], chars["steer_left_deg"],
                                   chars["steer_right_deg"]):
        if not (_finite(left) and _finite(right)):
            curvature.append(None)
        elif not _finite(radius):
            curvature.append(0.0)                  # straight ahead: R is infinite
        else:
            curvature.append(math.copysign(1000.0 / radius, left + right))
    return {**result, "characteristics": {**chars, "turning_curvature_per_m": curvature}}


def roll_steps(result: dict) -> dict:
    """The roll run as one table: x roll_deg, the wheel travels among the characteristics,
    the points of both wheels (``hp9@left``), the roll steer % in the summary."""
    chars = {"travel_left_mm": result["travel_left_mm"], "travel_right_mm": result["travel_right_mm"],
             **result["characteristics"]}
    gains = dict(result.get("gains", {}))
    summary = {"roll_steer_pct": gains.pop("roll_steer_pct", None)}
    points = {f"{code}@{side}": xyz for side in SIDES for code, xyz in result["points"].get(side, {}).items()}
    return {**result, "characteristics": chars, "gains": gains, "summary": summary, "points": points}


def map_steps(result: dict) -> dict:
    """The bump-steer map as one table over wheel travel (see the module doc)."""
    racks, travel = result["rack_mm"], result["travel_mm"]
    zero = next((j for j, t in enumerate(travel) if t == 0.0), None)
    chars = {}
    for base, grid in result["characteristics"].items():
        for rack, values in zip(racks, grid):
            chars[at_rack(base, rack)] = values
    for change, (base, _) in CHANGES.items():
        for rack, values in zip(racks, result["characteristics"].get(base, [])):
            ref = values[zero] if zero is not None else None
            chars[at_rack(change, rack)] = [v - ref if _finite(v) and _finite(ref) else None for v in values]
    gains = {at_rack(base, rack): value for base, per_rack in result.get("gains", {}).items()
             for rack, value in zip(racks, per_rack)}
    points = {at_rack(code, rack): xyz for code, grid in result["points"].items()
              for rack, xyz in zip(racks, grid)}
    residual = []
    for j in range(len(travel)):
        found = [row[j] for row in result["residual_mm"] if _finite(row[j])]
        residual.append(max(found) if found else None)
    return {**result, "characteristics": chars, "gains": gains, "summary": {}, "points": points,
            "residual_mm": residual}
