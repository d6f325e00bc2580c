"""Result of a sweep and its JSON form (the object `suskin solve --json` prints)."""
import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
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
    "kpi_deg": Characteristic("Kingpin inclination", "deg", "hp6->hp7 vs vertical, front view; + top inward"),
    "caster_deg": Characteristic("Caster", "deg", "hp6->hp7 vs vertical, side view; + top rearward"),
    "scrub_mm": Characteristic("Scrub radius", "mm", "kingpin ground point to contact centre, front view; + ground point inboard"),
    "trail_mm": Characteristic("Caster trail", "mm", "kingpin ground point to contact centre, side view; + ground point ahead"),
    "ir": Characteristic("Installation ratio", "-", "wheel travel / damper compression (hp7-hp44)"),
    "anti_dive_tan": Characteristic("Anti-dive (tan)", "-", "side-view slope contact centre -> instant centre"),
    "anti_lift_tan": Characteristic("Anti-lift (tan)", "-", "side-view slope wheel centre -> instant centre"),
    "steer_left_deg": Characteristic("Steer angle, left wheel", "deg", "+ to the left (ISO yaw)"),
    "steer_right_deg": Characteristic("Steer angle, right wheel", "deg", "+ to the left (ISO yaw)"),
    "steer_inner_deg": Characteristic("Steer angle, inner wheel", "deg", "magnitude, wheel on the inside of the turn"),
    "steer_outer_deg": Characteristic("Steer angle, outer wheel", "deg", "magnitude, wheel on the outside of the turn"),
    "ackermann_pct": Characteristic("Percent Ackermann", "%", "(ti - to)/(ti,ideal - to) x 100, design track and wheelbase"),
    "arm_angle_deg": Characteristic("Track rod to steering arm angle", "deg", "hp14->hp12 vs kingpin-axis foot -> hp12"),
    "residual_mm": Characteristic("Constraint residual", "mm", "largest constraint error of the step"),
}
VERTICAL_KEYS = ("camber_deg", "toe_deg", "track_mm", "wc_x_mm", "rch_mm", "kpi_deg", "caster_deg",
                 "scrub_mm", "trail_mm", "ir", "anti_dive_tan", "anti_lift_tan")
STEERING_KEYS = ("steer_left_deg", "steer_right_deg", "steer_inner_deg", "steer_outer_deg",
                 "ackermann_pct", "arm_angle_deg", "camber_deg", "toe_deg", "track_mm", "wc_x_mm",
                 "kpi_deg", "caster_deg")
GAIN_KEYS = ("camber_deg", "toe_deg", "track_mm", "wc_x_mm", "rch_mm", "kpi_deg", "caster_deg",
             "scrub_mm", "trail_mm", "ir")
GAIN_UNITS = {**{k: f"{CHARACTERISTICS[k].unit}/m" for k in GAIN_KEYS},
              "anti_dive_tan": "-", "anti_lift_tan": "-", "anti_dive_pct": "%", "anti_lift_pct": "%"}
GAIN_TRAVEL_MM = 10.0


def _json(x):
    """An array (any shape) as JSON values: nested lists of floats, NaN/inf as None.
    Whole arrays at once (tolist), not value by value."""
    a = np.asarray(x, dtype=float)
    finite = np.isfinite(a)
    if finite.all():
        return a.tolist()
    out = a.astype(object)
    out[~finite] = None
    return out.tolist()


def _json_all(arrays):
    """_json of each array, with one finiteness check for all of them in the common case."""
    arrays = [np.asarray(a, dtype=float) for a in arrays]
    if arrays and np.isfinite(np.concatenate([a.ravel() for a in arrays])).all():
        return [a.tolist() for a in arrays]
    return [_json(a) for a in arrays]


def _number(v):
    """A gain for JSON: float, or None when undefined or not finite."""
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


@dataclass
class SweepResult:
    """A solved sweep.

    analysis: "vertical" | "steering". travel: wheel travel (mm, + bump) or rack travel
    (mm, + towards the vehicle's left) per step. characteristics: key -> (n,) array.
    gains: vertical value table (GAIN_UNITS), {} for steering. points: code -> (n, 3)
    in the design's input frame. residual_mm: (n,). stopped: None or {"reason", "travel_mm"
    (or "rack_mm")}. mode: steering mode ("ground" | "thesis") or None.
    success / message (as SciPy's results): True when every step was solved; the stop
    reason or "all N steps solved". poses: vertical sweeps' knuckle poses at the solved
    steps, {"R": (n, 3, 3), "t": (n, 3) (ISO, world = R p + t), "tau": (n, 6) d(w, t)/d
    travel, "rack_mm"}, for solving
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
    poses: dict | None = field(default=None, repr=False)

    @property
    def success(self):
        """True when the sweep solved every step it was asked for (it did not stop)."""
        return self.stopped is None

    @property
    def message(self):
        """How the sweep ended, in words: "all N steps solved" or why it stopped."""
        if self.stopped is None:
            return f"all {len(self.travel)} steps solved"
        return self.stopped["reason"]

    @property
    def travel_key(self):
        return "travel_mm" if self.analysis == "vertical" else "rack_mm"

    def to_dict(self):
        """The JSON object of `suskin solve --json`."""
        out = {"analysis": self.analysis, "frame": self.frame}
        if self.mode:
            out["steer_mode"] = self.mode
        chars, points = list(self.characteristics), list(self.points)
        values = _json_all([self.travel, self.residual_mm, *self.characteristics.values(),
                            *self.points.values()])
        out[self.travel_key] = values[0]
        out["characteristics"] = dict(zip(chars, values[2:2 + len(chars)]))
        out["gains"] = {k: _number(v) for k, v in self.gains.items()}
        out["points"] = dict(zip(points, values[2 + len(chars):]))
        out["residual_mm"] = values[1]
        out["stopped"] = self.stopped
        out["success"] = self.success
        out["message"] = self.message
        return out
