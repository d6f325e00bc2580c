"""Results and their JSON form (the object `suskin solve --json` prints); the labels,
units and signs of every key (CHARACTERISTICS, GAIN_UNITS, ROLL_GAINS / ROLL_GAIN_UNITS,
STEERING_SUMMARY). The charts each kind of run draws are the sheets' (addin.sheets.kinds)."""
import gc
import math
from contextlib import contextmanager
from dataclasses import field

import numpy as np

from .records import record


@record
class Characteristic:
    """How a characteristic is labelled: label, unit, and what its sign means."""
    label: str
    unit: str
    description: str


CHARACTERISTICS = {
    "camber_deg": Characteristic("Camber", "deg", "wheel plane vs vertical, front view; + top leans outward"),
    "toe_deg": Characteristic("Toe", "deg", "wheel plane vs X, top view; + toe-in"),
    "track_mm": Characteristic("Track width", "mm", "wheel-centre track, both sides"),
    "wc_x_mm": Characteristic("Wheel centre X displacement", "mm", "from design; + forward (ISO)"),
    "rch_mm": Characteristic("Roll centre height", "mm", "kinematic, above ground, from the contact centre's velocity"),
    "kpi_deg": Characteristic("Kingpin inclination", "deg", "kingpin axis (MacPherson hp6->hp7, double wishbone hp6->hp56) vs vertical, front view; + top inward"),
    "caster_deg": Characteristic("Caster", "deg", "kingpin axis (MacPherson hp6->hp7, double wishbone hp6->hp56) vs vertical, side view; + top rearward"),
    "scrub_mm": Characteristic("Scrub radius", "mm", "kingpin ground point to contact centre, front view; + ground point inboard"),
    "trail_mm": Characteristic("Caster offset at ground", "mm", "kingpin ground point to contact centre, side view; + ground point ahead"),
    "track_ground_mm": Characteristic("Track width at ground", "mm", "contact-centre track, both sides"),
    "kingpin_offset_wc_mm": Characteristic("Kingpin offset at wheel centre", "mm", "wheel centre to kingpin axis at wheel-centre height, front view; + axis inboard"),
    "hub_trail_mm": Characteristic("Hub trail", "mm", "kingpin axis at wheel-centre height to wheel centre, side view; + axis ahead"),
    "mechanical_trail_mm": Characteristic("Mechanical trail", "mm", "contact centre to kingpin axis, perpendicular, side view; + axis ahead"),
    "ir": Characteristic("Installation ratio", "-", "wheel travel / damper compression (MacPherson hp7-hp44, double wishbone hp57-hp94)"),
    "ir_spring": Characteristic("Spring installation ratio", "-",
                                "wheel travel / spring compression (double wishbone hp61-hp60)"),
    "anti_dive_tan": Characteristic("Anti-dive (tan)", "-", "side-view slope contact centre -> instant centre"),
    "anti_lift_tan": Characteristic("Anti-lift (tan)", "-", "side-view slope wheel centre -> instant centre"),
    "anti_squat_tan": Characteristic("Anti-squat (tan)", "-",
                                     "rear axle: side-view slope wheel centre -> instant centre; + ahead and above"),
    "steer_left_deg": Characteristic("Steer angle, left wheel", "deg", "+ to the left (ISO yaw)"),
    "steer_right_deg": Characteristic("Steer angle, right wheel", "deg", "+ to the left (ISO yaw)"),
    "steer_inner_deg": Characteristic("Steer angle, inner wheel", "deg", "magnitude, wheel on the inside of the turn"),
    "steer_outer_deg": Characteristic("Steer angle, outer wheel", "deg", "magnitude, wheel on the outside of the turn"),
    "ackermann_pct": Characteristic("Percent Ackermann", "%", "(ti - to)/(ti,ideal - to) x 100, design track and wheelbase"),
    "steer_outer_ideal_deg": Characteristic("Ideal outer steer angle", "deg", "Ackermann: cot(to) - cot(ti) = track/wheelbase, at the inner angle"),
    "ackermann_error_deg": Characteristic("Ackermann error", "deg", "to - to,ideal(ti); + outer wheel steers more than ideal"),
    "ackermann_radius_pct": Characteristic("Percent Ackermann at the turning radius", "%", "(ti - to)/(ti,ideal(R) - to,ideal(R)) x 100"),
    "turning_radius_mm": Characteristic("Turning-circle radius", "mm", "L (cot ti + cot to)/2, turn centre to the vehicle centre line at the rear axle"),
    "kerb_diameter_mm": Characteristic("Kerb-to-kerb turning-circle diameter", "mm", "outer front wheel: 2 sqrt(L^2 + (R + t/2)^2), + tyre width if given"),
    "arm_angle_deg": Characteristic("Track rod to steering arm angle", "deg", "hp14->hp12 vs kingpin-axis foot -> hp12"),
    "residual_mm": Characteristic("Constraint residual", "mm", "largest constraint error of the step"),
    # roll (both wheels of the axle)
    "roll_deg": Characteristic("Roll angle", "deg", "body to ground; + body's left side up (ISO)"),
    "travel_left_mm": Characteristic("Wheel travel, left", "mm", "relative to the body, at the travel_at point; + bump"),
    "travel_right_mm": Characteristic("Wheel travel, right", "mm", "relative to the body, at the travel_at point; + bump"),
    "rc_y_mm": Characteristic("Roll centre lateral position", "mm", "body y of the roll centre; + left (ISO)"),
    "camber_left_deg": Characteristic("Camber, left wheel", "deg", "to the body; + top leans outward"),
    "camber_right_deg": Characteristic("Camber, right wheel", "deg", "to the body; + top leans outward"),
    "camber_ground_left_deg": Characteristic("Camber to ground, left wheel", "deg", "to the line through both contact centres; + top outward"),
    "camber_ground_right_deg": Characteristic("Camber to ground, right wheel", "deg", "to the line through both contact centres; + top outward"),
    "toe_left_deg": Characteristic("Toe, left wheel", "deg", "+ toe-in"),
    "toe_right_deg": Characteristic("Toe, right wheel", "deg", "+ toe-in"),
    "steer_mean_deg": Characteristic("Mean steer angle", "deg", "(left + right steer)/2 from design; + to the left (ISO yaw)"),
    "wc_x_left_mm": Characteristic("Wheel centre X displacement, left", "mm", "from design; + forward (ISO)"),
    "wc_x_right_mm": Characteristic("Wheel centre X displacement, right", "mm", "from design; + forward (ISO)"),
}
VERTICAL_KEYS = ("camber_deg", "toe_deg", "track_mm", "track_ground_mm", "wc_x_mm", "rch_mm", "kpi_deg",
                 "caster_deg", "scrub_mm", "trail_mm", "kingpin_offset_wc_mm", "hub_trail_mm",
                 "mechanical_trail_mm", "ir", "anti_dive_tan", "anti_lift_tan")
STEERING_KEYS = ("steer_left_deg", "steer_right_deg", "steer_inner_deg", "steer_outer_deg",
                 "steer_outer_ideal_deg", "ackermann_error_deg", "ackermann_pct", "ackermann_radius_pct",
                 "turning_radius_mm", "kerb_diameter_mm", "arm_angle_deg", "camber_deg", "toe_deg",
                 "track_mm", "track_ground_mm", "wc_x_mm", "kpi_deg", "caster_deg")
ROLL_KEYS = ("rch_mm", "rc_y_mm", "camber_left_deg", "camber_right_deg", "camber_ground_left_deg",
             "camber_ground_right_deg", "toe_left_deg", "toe_right_deg", "steer_mean_deg", "track_mm",
             "track_ground_mm", "wc_x_left_mm", "wc_x_right_mm")
MAP_KEYS = ("toe_deg", "camber_deg", "caster_deg", "kpi_deg", "track_mm", "track_ground_mm", "wc_x_mm")
#: vertical keys of some designs only: a spring off the damper's axis (double wishbone),
#: a front axle (anti-dive / anti-lift: braking and driving on a front axle), a rear axle
SPRING_KEYS = ("ir_spring",)
FRONT_AXLE_KEYS = ("anti_dive_tan", "anti_lift_tan")
REAR_AXLE_KEYS = ("anti_squat_tan",)


def vertical_keys(design):
    """The vertical characteristic keys of ``design`` (engine.Design): VERTICAL_KEYS
    (FRONT_AXLE_KEYS only for a front axle), plus SPRING_KEYS where its type has spring
    points of its own, plus REAR_AXLE_KEYS for a rear axle."""
    rear = design.axle == "rear"
    return (tuple(k for k in VERTICAL_KEYS if not (rear and k in FRONT_AXLE_KEYS))
            + (SPRING_KEYS if "spring_lower" in design.mechanism.ROLES else ()) + (REAR_AXLE_KEYS if rear else ()))


GAIN_KEYS = ("camber_deg", "toe_deg", "track_mm", "wc_x_mm", "rch_mm", "kpi_deg", "caster_deg",
             "scrub_mm", "trail_mm", "ir", "ir_spring")
#: anti characteristics whose value at design is a gain (tan), with a % where set up
ANTI_KEYS = ("anti_dive_tan", "anti_lift_tan", "anti_squat_tan")
GAIN_UNITS = {**{k: f"{CHARACTERISTICS[k].unit}/m" for k in GAIN_KEYS},
              "anti_dive_tan": "-", "anti_lift_tan": "-", "anti_dive_pct": "%", "anti_lift_pct": "%",
              "anti_squat_tan": "-", "anti_squat_pct": "%"}
GAIN_TRAVEL_MM = 10.0
ROLL_GAIN_DEG = 1.0
#: quantities of a mirror-symmetric axle that are even in the roll angle: their roll
#: coefficient is the change from 0 to +1 deg (a secant over -1..+1 deg would be 0)
ROLL_EVEN_KEYS = ("rch_mm", "track_mm", "track_ground_mm")
_ROLL_GAIN_NAMES = {"rch_mm": "Roll centre height change", "rc_y_mm": "Roll centre lateral migration",
                    "camber_ground_left_deg": "Roll camber, left wheel",
                    "camber_ground_right_deg": "Roll camber, right wheel",
                    "toe_left_deg": "Roll steer (toe), left wheel", "toe_right_deg": "Roll steer (toe), right wheel",
                    "steer_mean_deg": "Roll steer (mean steer)"}
#: roll coefficients at design, per degree of roll (engine.roll): every ROLL_KEYS key, and
#: roll steer as ADAMS/Car prints it, mean steer change / roll angle x 100
ROLL_GAINS = {
    **{k: Characteristic(_ROLL_GAIN_NAMES.get(k, f"{CHARACTERISTICS[k].label} per degree of roll"),
                         f"{CHARACTERISTICS[k].unit}/deg",
                         "change from 0 to +1 deg of roll" if k in ROLL_EVEN_KEYS
                         else "secant between -1 and +1 deg of roll")
       for k in ROLL_KEYS},
    "roll_steer_pct": Characteristic("Roll steer", "%", "mean steer change / roll angle x 100 (ADAMS/Car); "
                                     "< 0: steers out of the turn (front axle: roll understeer)"),
}
ROLL_GAIN_UNITS = {k: c.unit for k, c in ROLL_GAINS.items()}
#: the steering run's summary (SweepResult.summary): label, unit, meaning
STEERING_SUMMARY = {
    "rack_gain_deg_per_mm": Characteristic("Rack gain at centre", "deg/mm", "mean steer per mm of rack at straight ahead; + steers left for + rack"),
    "steering_ratio": Characteristic("Overall steering ratio", "-", "360 / (c x |rack gain|), c = rack_travel_per_rev_mm; None without c"),
    **{f"{turn}_lock_{key}": Characteristic(f"{turn.capitalize()} lock: {label}", unit, f"at the full-rack end that turns the car {turn}")
       for turn in ("left", "right")
       for key, label, unit in (("rack_mm", "rack position", "mm"), ("inner_deg", "inner steer angle", "deg"),
                                ("outer_deg", "outer steer angle", "deg"), ("radius_mm", "turning-circle radius", "mm"),
                                ("kerb_diameter_mm", "kerb-to-kerb diameter", "mm"))},
}


def _json(x):
    """An array (any shape) or a number as JSON values: nested lists of floats (or a
    float), NaN/inf as None. Whole arrays at once (tolist), not value by value."""
    a = np.asarray(x, dtype=float)
    finite = np.isfinite(a)
    if finite.all():
        return a.tolist()
    out = a.astype(object)
    out[~finite] = None
    return out.tolist()


@contextmanager
def collector_paused():
    """Python's cyclic garbage collector off for the ``with`` block; the previous state
    returns after it. Used where thousands of objects without cycles are made at once
    (tolist: the collector would keep rescanning them, 4x slower for a batch's to_dict())
    and around a whole command (addin.cli)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _json_all(arrays):
    """_json of each array: the arrays of one shape stacked into one block, each block
    checked for finiteness and turned into lists at once (a few numpy calls per result,
    not a few per array)."""
    arrays = [a if isinstance(a, np.ndarray) else np.asarray(a, dtype=float) for a in arrays]
    groups = {}
    for i, a in enumerate(arrays):
        groups.setdefault(a.shape, []).append(i)
    out = [None] * len(arrays)
    with collector_paused():
        for rows in groups.values():
            block = np.array([arrays[i] for i in rows], dtype=float)
            values = block.tolist() if np.isfinite(block).all() else [_json(b) for b in block]
            for i, v in zip(rows, values):
                out[i] = v
    return out


def json_scalars(values):
    """A dict of floats / None for JSON (numpy scalars to float, NaN to None)."""
    out = {}
    for k, v in values.items():
        v = None if v is None else float(v)
        out[k] = v if v is not None and math.isfinite(v) else None
    return out


class Outcome:
    """``success`` / ``message`` from ``stopped``, as SciPy's results say them."""

    @property
    def success(self):
        """True when every requested step was solved."""
        return self.stopped is None

    @property
    def message(self):
        """"complete", or why and where the run stopped."""
        return "complete" if self.stopped is None else self.stopped["reason"]

    def _outcome(self):
        return {"stopped": self.stopped, "success": self.success, "message": self.message}


@record
class SweepResult(Outcome):
    """A solved sweep.

    analysis: "vertical" | "steering". travel: wheel travel (mm, + bump) or rack travel
    (mm, + towards the vehicle's left) per step. characteristics: key -> (n,) array.
    gains: vertical value table (GAIN_UNITS), {} for steering. points: code -> (n, 3)
    in the design's input frame. residual_mm: (n,). stopped: None or {"reason", "travel_mm"
    (or "rack_mm")}. mode: steering mode ("ground" | "thesis") or None. summary: the
    steering run's summary (STEERING_SUMMARY), {} for vertical. travel_at: where the
    vertical run's travel is measured (setting travel_at), None for steering. poses:
    vertical sweeps' knuckle poses at the solved steps, {"R": (n, 3, 3), "t": (n, 3)
    (ISO, world = R p + t), "tau": (n, 6) d(w, t)/d travel, "rack_mm"}, for solving
    nearby travels from them (engine.vertical_near); not part of to_dict().
    """
    analysis: str
    travel: np.ndarray
    characteristics: dict
    gains: dict
    points: dict
    residual_mm: np.ndarray
    stopped: dict | None
    frame: str
    mode: str | None = None
    summary: dict = field(default_factory=dict)
    travel_at: str | None = None
    poses: dict | None = field(default=None, repr=False)

    @property
    def travel_key(self):
        return "travel_mm" if self.analysis == "vertical" else "rack_mm"

    def to_dict(self):
        """The JSON object of `suskin solve --json`."""
        out = {"analysis": self.analysis, "frame": self.frame}
        if self.mode:
            out["steer_mode"] = self.mode
        if self.travel_at:
            out["travel_at"] = self.travel_at
        chars, points = list(self.characteristics), list(self.points)
        values = _json_all([self.travel, self.residual_mm, *self.characteristics.values(),
                            *self.points.values()])
        out[self.travel_key] = values[0]
        out["characteristics"] = dict(zip(chars, values[2:2 + len(chars)]))
        out["gains"] = json_scalars(self.gains)
        if self.summary:
            out["summary"] = json_scalars(self.summary)
        out["points"] = dict(zip(points, values[2 + len(chars):]))
        out["residual_mm"] = values[1]
        out.update(self._outcome())
        return out
