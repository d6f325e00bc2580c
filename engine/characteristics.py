"""Suspension characteristics from solved knuckle poses (ISO 8855 signs, DESIGN.md).

Angles in degrees, lengths in mm. Every function is vectorised over steps: poses are
R (n, 3, 3), t (n, 3); a knuckle-fixed design point p moves to R p + t. Motion rates
come from the knuckle's instant screw: tau = d(w, t)/d(travel) per mm of wheel travel,
so a knuckle point X moves at v(X) = w' x (X - t) + t' - a 3-D velocity field, of which
the thesis's planar instant-centre constructions are the special case.

Where this is computed:
  camber, toe ........ wheel_angles()      kpi, caster ...... kingpin()
  scrub, trail ....... kingpin()           track, wc_x ...... vertical_characteristics()
  rch, anti-dive/lift, installation ratio: instant_screw_characteristics()
  steer angles, Ackermann, track-rod/steering-arm angle: steering_characteristics()
"""
from dataclasses import dataclass

import numpy as np

from .design import lowest_direction
from .rotation import cross


@dataclass
class Wheels:
    """Per-row constants of the wheels being evaluated (rows may mix designs).

    side: +1 left wheel / -1 right (n,); radius: tyre loaded radius, mm (n,);
    wc0: design wheel centre, ISO (n, 3); spin0: design outboard spin axis (n, 3);
    wheelbase: mm (n,); roles: the suspension type's role -> hardpoint code
    (engine.mechanisms, e.g. "kingpin_upper" -> "hp7"), one type per call.
    """
    side: np.ndarray
    radius: np.ndarray
    wc0: np.ndarray
    spin0: np.ndarray
    wheelbase: np.ndarray
    roles: dict

    @classmethod
    def of(cls, designs, counts):
        """Rows for designs[i] repeated counts[i] times."""
        def rows(values):
            return np.repeat(np.asarray(values, float), counts, axis=0)
        p = [d.points_iso for d in designs]
        spin = np.array([q["hp9"] - q["hp20"] for q in p])
        return cls(rows([d.side for d in designs]), rows([d.settings.tyre_loaded_radius_mm for d in designs]),
                   rows([q["hp9"] for q in p]), rows(spin / np.linalg.norm(spin, axis=1, keepdims=True)),
                   rows([d.settings.wheelbase_mm for d in designs]), designs[0].mechanism.ROLES)

    def at(self, points, role):
        """The points (n, 3) of the hardpoint playing ``role``."""
        return points[self.roles[role]]


def wheel_angles(side, axis):
    """Camber (+ top outward) and toe (+ toe-in), deg, from outboard spin axes (n, 3)."""
    camber = np.degrees(np.arcsin(np.clip(-axis[:, 2], -1, 1)))
    toe = np.degrees(np.arctan2(axis[:, 0], side * axis[:, 1]))
    return camber, toe


def heading(side, axis):
    """Yaw angle of the wheel's rolling direction, rad, ISO (+ to the left)."""
    return np.arctan2(-side * axis[:, 0], side * axis[:, 1])


def contact_point(radius, wc, axis):
    """Tyre contact centre: lowest point of the wheel disc of loaded radius (n, 3)."""
    return wc + np.asarray(radius)[..., None] * lowest_direction(axis)


def kingpin(side, lower, upper, ground):
    """KPI (+ top inward), caster (+ top rearward), scrub (+ ground point inboard of the
    contact centre) and trail (+ ground point ahead of it) of the kingpin axis through
    points lower -> upper (MacPherson hp6 -> hp7); ground = contact centres."""
    u = upper - lower
    kpi = np.degrees(np.arctan2(-side * u[:, 1], u[:, 2]))
    caster = np.degrees(np.arctan2(-u[:, 0], u[:, 2]))
    foot = lower + u * ((ground[:, 2] - lower[:, 2]) / u[:, 2])[:, None]
    scrub = side * (ground[:, 1] - foot[:, 1])
    trail = foot[:, 0] - ground[:, 0]
    return kpi, caster, scrub, trail


def _pose(wheels, points, axis):
    """Pose characteristics plus scrub and trail (one kingpin construction for both)."""
    camber, toe = wheel_angles(wheels.side, axis)
    kpi, caster, scrub, trail = kingpin(wheels.side, wheels.at(points, "kingpin_lower"),
                                        wheels.at(points, "kingpin_upper"), points["hp21"])
    wc = points["hp9"]
    pose = {"camber_deg": camber, "toe_deg": toe, "track_mm": 2 * wheels.side * wc[:, 1],
            "wc_x_mm": wc[:, 0] - wheels.wc0[:, 0], "kpi_deg": kpi, "caster_deg": caster}
    return pose, scrub, trail


def pose_characteristics(wheels, points, axis):
    """Camber, toe, track, wheel-centre x displacement, KPI and caster (dict of (n,))."""
    return _pose(wheels, points, axis)[0]


def instant_screw_characteristics(wheels, t, tau, points):
    """Roll-centre height, anti-dive/anti-lift tangents and installation ratio.

    tau: (n, 6) rates of (w, t) per mm of wheel travel. points: dict with the contact
    centre "hp21", the wheel centre "hp9" and the damper's points (roles damper_lower
    on the knuckle, damper_upper on the chassis), (n, 3) each.
    * rch_mm: the front-view instant-centre line is perpendicular to the contact
      centre's velocity; its height at the centre plane y = 0 above the ground.
    * anti_dive_tan / anti_lift_tan: side-view slope of the line from the contact
      centre / wheel centre to the side-view instant centre, = v_x / v_z of that point
      (+ when the instant centre is behind and above: anti-dive for a front axle).
    * ir: wheel travel / damper compression, instantaneous (MacPherson: hp7-hp44).
    """
    w, tdot = tau[:, :3], tau[:, 3:]

    def velocity(x):
        return cross(w, x - t) + tdot

    c = points["hp21"]
    vc = velocity(c)
    vw = velocity(points["hp9"])
    rch = c[:, 1] * vc[:, 1] / vc[:, 2]
    lower = wheels.at(points, "damper_lower")
    strut = lower - wheels.at(points, "damper_upper")
    dlen = (strut * velocity(lower)).sum(1) / np.linalg.norm(strut, axis=1)
    return {"rch_mm": rch, "ir": -1.0 / dlen,
            "anti_dive_tan": vc[:, 0] / vc[:, 2], "anti_lift_tan": vw[:, 0] / vw[:, 2]}


def vertical_characteristics(wheels, points, axis, t, tau):
    """All vertical-sweep characteristics (dict key -> (n,)), keys as in DESIGN.md."""
    out, scrub, trail = _pose(wheels, points, axis)
    out.update(scrub_mm=scrub, trail_mm=trail)
    out.update(instant_screw_characteristics(wheels, t, tau, points))
    return out


def arm_angle(lower, upper, outer, inner):
    """Track rod (inner -> outer tie-rod point, hp14 -> hp12) to steering arm (foot of
    the outer point on the kingpin axis lower -> upper -> outer point), deg."""
    u = (upper - lower) / np.linalg.norm(upper - lower, axis=1, keepdims=True)
    foot = lower + ((outer - lower) * u).sum(1)[:, None] * u
    v1, v2 = outer - inner, outer - foot
    cos = (v1 * v2).sum(1) / (np.linalg.norm(v1, axis=1) * np.linalg.norm(v2, axis=1))
    return np.degrees(np.arccos(np.clip(cos, -1, 1)))


def ideal_inner_deg(outer_deg, track_mm, wheelbase_mm):
    """Ideal (Ackermann) inner-wheel angle, deg, for the outer angle (deg, magnitude):
    cot(to) - cot(ti) = track/wheelbase; 0 at straight ahead."""
    to = np.radians(outer_deg)
    with np.errstate(divide="ignore", invalid="ignore"):
        ideal = np.arctan2(1.0, 1.0 / np.tan(to) - track_mm / wheelbase_mm)
    return np.degrees(np.where(to > 1e-12, ideal, 0.0))


def ackermann_pct(inner_deg, outer_deg, track_mm, wheelbase_mm):
    """K = (ti - to)/(ti_ideal - to) * 100, ideal from cot(to) - cot(ti) = track/wheelbase.

    NaN where the outer wheel is not steered (K undefined at straight ahead).
    """
    ti, to = np.radians(inner_deg), np.radians(outer_deg)
    ideal = np.radians(ideal_inner_deg(outer_deg, track_mm, wheelbase_mm))
    with np.errstate(divide="ignore", invalid="ignore"):
        k = (ti - to) / (ideal - to) * 100.0
    return np.where(to > 1e-6, k, np.nan)


def steering_characteristics(wheels, points, axis):
    """Steering-sweep characteristics over a rack grid symmetric about 0 (rack[i] = -rack[-1-i]).

    The other wheel is the mirror image at the mirrored rack travel, so the modelled
    wheel's sweep gives both: steer_left/right (+ to the left, ISO yaw), inner/outer
    (magnitudes, inner = the wheel on the inside of the turn), the ideal (Ackermann)
    inner angle for the outer angle, Ackermann on the design
    wheel-centre track and the wheelbase. One design per call (wheels rows alike).
    """
    side = wheels.side
    delta = np.degrees(np.unwrap(heading(side, axis) - heading(side, wheels.spin0)))
    other = -delta[::-1]
    left, right = (delta, other) if side[0] > 0 else (other, delta)
    turn_left = (left + right) >= 0
    inner = np.abs(np.where(turn_left, left, right))
    outer = np.abs(np.where(turn_left, right, left))
    track0 = 2 * side * wheels.wc0[:, 1]
    out = {"steer_left_deg": left, "steer_right_deg": right,
           "steer_inner_deg": inner, "steer_outer_deg": outer,
           "steer_inner_ideal_deg": ideal_inner_deg(outer, track0, wheels.wheelbase),
           "ackermann_pct": ackermann_pct(inner, outer, track0, wheels.wheelbase),
           "arm_angle_deg": arm_angle(*(wheels.at(points, role) for role in
                                        ("kingpin_lower", "kingpin_upper", "tierod_outer", "tierod_inner")))}
    out.update(pose_characteristics(wheels, points, axis))
    return out
