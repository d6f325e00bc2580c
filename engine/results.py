"""Result of a sweep and its JSON form (the object `suskin solve --json` prints)."""
from dataclasses import dataclass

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
    "steer_inner_ideal_deg": Characteristic("Ideal inner steer angle (Ackermann)", "deg",
                                            "inner angle of exact Ackermann for the outer angle: cot to - cot ti = track / wheelbase"),
    "ackermann_pct": Characteristic("Percent Ackermann", "%", "(ti - to)/(ti,ideal - to) x 100, design track and wheelbase"),
    "arm_angle_deg": Characteristic("Track rod to steering arm angle", "deg", "hp14->hp12 vs kingpin-axis foot -> hp12"),
    "residual_mm": Characteristic("Constraint residual", "mm", "largest constraint error of the step"),
}
VERTICAL_KEYS = ("camber_deg", "toe_deg", "track_mm", "wc_x_mm", "rch_mm", "kpi_deg", "caster_deg",
                 "scrub_mm", "trail_mm", "ir", "anti_dive_tan", "anti_lift_tan")
STEERING_KEYS = ("steer_left_deg", "steer_right_deg", "steer_inner_deg", "steer_outer_deg",
                 "steer_inner_ideal_deg", "ackermann_pct", "arm_angle_deg", "camber_deg", "toe_deg", "track_mm", "wc_x_mm",
                 "kpi_deg", "caster_deg")
GAIN_KEYS = ("camber_deg", "toe_deg", "track_mm", "wc_x_mm", "rch_mm", "kpi_deg", "caster_deg",
             "scrub_mm", "trail_mm", "ir")
GAIN_UNITS = {**{k: f"{CHARACTERISTICS[k].unit}/m" for k in GAIN_KEYS},
              "anti_dive_tan": "-", "anti_lift_tan": "-", "anti_dive_pct": "%", "anti_lift_pct": "%"}
GAIN_TRAVEL_MM = 10.0


def _json(x):
    """Floats for JSON: NaN/inf become None."""
    if isinstance(x, np.ndarray):
        return [_json(v) for v in x.tolist()]
    if isinstance(x, list):
        return [_json(v) for v in x]
    if isinstance(x, float) and not np.isfinite(x):
        return None
    return x


@dataclass
class SweepResult:
    """A solved sweep.

    analysis: "vertical" | "steering". travel: wheel travel (mm, + bump) or rack travel
    (mm, + towards the vehicle's left) per step. characteristics: key -> (n,) array.
    gains: vertical value table (GAIN_UNITS), {} for steering. points: code -> (n, 3)
    in the design's input frame. residual_mm: (n,). stopped: None or {"reason", "travel_mm"
    (or "rack_mm")}. mode: steering mode ("ground" | "thesis") or None.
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

    @property
    def travel_key(self):
        return "travel_mm" if self.analysis == "vertical" else "rack_mm"

    def to_dict(self):
        """The JSON object of `suskin solve --json`."""
        out = {"analysis": self.analysis, "frame": self.frame}
        if self.mode:
            out["steer_mode"] = self.mode
        out[self.travel_key] = _json(self.travel)
        out["characteristics"] = {k: _json(v) for k, v in self.characteristics.items()}
        out["gains"] = {k: _json(float(v)) if v is not None else None for k, v in self.gains.items()}
        out["points"] = {k: _json(v) for k, v in self.points.items()}
        out["residual_mm"] = _json(self.residual_mm)
        out["stopped"] = self.stopped
        return out
