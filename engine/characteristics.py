"""Suspension characteristics from solved knuckle poses (ISO 8855 signs, DESIGN.md).

Angles in degrees, lengths in mm. Every function is vectorised over steps: poses are
R (n, 3, 3), t (n, 3); a knuckle-fixed design point p moves to R p + t. Motion rates
come from the knuckle's instant screw: tau = d(w, t)/d(travel) per mm of wheel travel,
so a knuckle point X moves at v(X) = w' x (X - t) + t' - a 3-D velocity field, of which
the thesis's planar instant-centre constructions are the special case.

Where this is computed:
  camber, toe ........ wheel_angles()      kpi, caster ...... kingpin()
  scrub, trail ....... kingpin()           track, wc_x ...... _pose()
  kingpin offset at the wheel centre, hub trail, mechanical trail: kingpin_offsets()
  rch, anti-dive/lift, installation ratio: instant_screw_characteristics()
  steer angles, Ackermann, turning circle, track-rod/steering-arm angle:
                                           steering_characteristics() (engine.steering_package)
  the axle in roll (both wheels): axle_roll_centre(), ground_normal(), camber_to_ground()
"""

import numpy as np

from . import steering_package as sp
from .design import lowest_direction
from .mechanisms.base import arm_velocity
from .records import record
from .rotation import atan2, cross, degrees, norm


@record
class Wheels:
    """Per-row constants of the wheels being evaluated (rows may mix designs).

    side: +1 left wheel / -1 right (n,); radius: tyre loaded radius, mm (n,);
    wc0: design wheel centre, ISO (n, 3); spin0: design outboard spin axis (n, 3);
    wheelbase: mm (n,); roles: the suspension type's role -> hardpoint code
    (engine.mechanisms, e.g. "kingpin_upper" -> "hp7"), one type per call;
    contact0: design tyre contact centre hp21, ISO (n, 3); tyre_width: mm, 0 where the
    setting tyre_width_mm is not given (n,); arms: the type's arms, body -> (front pivot,
    rear pivot, ball joint) codes; carriers: role -> body per row (n,) for the roles
    whose body each design chooses (the type's CARRIED_CODES; the others are on the
    knuckle or the chassis); rear: rear axle (n,).
    """
    side: np.ndarray
    radius: np.ndarray
    wc0: np.ndarray
    spin0: np.ndarray
    wheelbase: np.ndarray
    roles: dict
    contact0: np.ndarray
    tyre_width: np.ndarray
    arms: dict
    carriers: dict
    rear: np.ndarray

    @classmethod
    def of(cls, designs, counts):
        """Rows for designs[i] repeated counts[i] times."""
        # two tables, each repeated once: the points (designs, 3, 3): hp9, spin axis, hp21
        # (float, or complex under a complex step), and side, radius, wheelbase, tyre width
        points = np.array([(p["hp9"], p["hp9"] - p["hp20"], p["hp21"]) for p in (d.points_iso for d in designs)]) + 0.0
        points[:, 1] /= norm(points[:, 1], keepdims=True)
        points = np.repeat(points, counts, axis=0)
        scalars = np.repeat(np.array([(d.side, d.settings.tyre_loaded_radius_mm, d.settings.wheelbase_mm,
                                       d.settings.tyre_width_mm or 0.0) for d in designs]) + 0.0, counts, axis=0)
        mech = designs[0].mechanism
        carriers = {role: np.repeat([d.bodies[code] for d in designs], counts)
                    for role, code in mech.ROLES.items() if code in mech.CARRIED_CODES}
        return cls(scalars[:, 0], scalars[:, 1], points[:, 0], points[:, 1], scalars[:, 2], mech.ROLES, points[:, 2],
                   scalars[:, 3], mech.ARMS, carriers, np.repeat([d.axle == "rear" for d in designs], counts))

    def at(self, points, role):
        """The points (n, 3) of the hardpoint playing ``role``."""
        return points[self.roles[role]]

    def velocity(self, points, role, knuckle_velocity):
        """Velocity (n, 3) of the point playing ``role``, a point on the knuckle or, in the
        rows whose carrier is an arm, on that arm (it follows the arm's ball joint:
        mechanisms.base.arm_velocity).

        knuckle_velocity: x (n, 3) -> velocity of the knuckle-fixed point at x.
        """
        v = knuckle_velocity(self.at(points, role))
        carrier = self.carriers.get(role)
        if carrier is not None:
            for arm, (front, rear, ball) in self.arms.items():
                on = carrier == arm
                if on.any():
                    v[on] = arm_velocity(points[front][on], points[rear][on], points[ball][on],
                                         knuckle_velocity(points[ball])[on], self.at(points, role)[on])
        return v


def _unit_clip(x):
    """x clipped to [-1, 1] (np.clip, with less overhead; keeps a complex step's part)."""
    return np.minimum(np.maximum(x, -1.0), 1.0)


def wheel_angles(side, axis):
    """Camber (+ top outward) and toe (+ toe-in), deg, from outboard spin axes (n, 3)."""
    camber = degrees(np.arcsin(_unit_clip(-axis[:, 2])))
    toe = degrees(atan2(axis[:, 0], side * axis[:, 1]))
    return camber, toe


def heading(side, axis):
    """Yaw angle of the wheel's rolling direction, rad, ISO (+ to the left)."""
    return atan2(-side * axis[:, 0], side * axis[:, 1])


def steer_rad(side, axis, spin0):
    """Steer angle, rad, ISO yaw (+ to the left): heading() of outboard spin axes ``axis``
    (n, 3) less that of their design axes ``spin0``."""
    return heading(side, axis) - heading(side, spin0)


def heading_rate(axis, w):
    """Rate of heading() (rad per unit of the sweep parameter) of outboard spin axes (n, 3)
    turning at angular velocity w (n, 3): d(axis) = w x axis; either side."""
    da = cross(w, axis)
    return (axis[:, 0] * da[:, 1] - axis[:, 1] * da[:, 0]) / (axis[:, 0] ** 2 + axis[:, 1] ** 2)


def contact_point(radius, wc, axis):
    """Tyre contact centre: lowest point of the wheel disc of loaded radius (n, 3)."""
    return wc + np.asarray(radius)[..., None] * lowest_direction(axis)


def kingpin(side, lower, upper, ground):
    """KPI (+ top inward), caster (+ top rearward), scrub (+ ground point inboard of the
    contact centre) and trail (+ ground point ahead of it) of the kingpin axis through
    points lower -> upper (MacPherson hp6 -> hp7); ground = contact centres."""
    u = upper - lower
    kpi = degrees(atan2(-side * u[:, 1], u[:, 2]))
    caster = degrees(atan2(-u[:, 0], u[:, 2]))
    foot = _axis_at_height(lower, u, ground[:, 2])
    scrub = side * (ground[:, 1] - foot[:, 1])
    trail = foot[:, 0] - ground[:, 0]
    return kpi, caster, scrub, trail


def _axis_at_height(lower, u, z):
    """Point of the kingpin axis (through ``lower``, direction u) at height z."""
    return lower + u * ((z - lower[:, 2]) / u[:, 2])[:, None]


def kingpin_offsets(side, lower, upper, wc, ground):
    """Kingpin offsets at the wheel centre and the mechanical trail, mm (dict of (n,)).

    * kingpin_offset_wc_mm: front view, wheel centre to the kingpin axis at wheel-centre
      height, lateral; + axis inboard of the wheel centre (as scrub_mm at the ground).
    * hub_trail_mm: side view, the same point's longitudinal distance to the wheel centre
      (caster trail at wheel-centre height); + axis point ahead of the wheel centre.
    * mechanical_trail_mm: side view (x, z), perpendicular distance from the contact centre
      to the kingpin axis; + axis ahead of the contact centre (= trail_mm x cos(caster)).
    """
    u = upper - lower
    at_wc = _axis_at_height(lower, u, wc[:, 2])
    d = ground - lower
    mechanical = ((u[:, 0] * d[:, 2] - d[:, 0] * u[:, 2]) / np.sqrt(u[:, 0] ** 2 + u[:, 2] ** 2)
                  * np.sign(np.real(u[:, 2])))
    return {"kingpin_offset_wc_mm": side * (wc[:, 1] - at_wc[:, 1]),
            "hub_trail_mm": at_wc[:, 0] - wc[:, 0], "mechanical_trail_mm": mechanical}


def _pose(wheels, points, axis):
    """Pose characteristics plus scrub and trail (one kingpin construction for both)."""
    camber, toe = wheel_angles(wheels.side, axis)
    kpi, caster, scrub, trail = kingpin(wheels.side, wheels.at(points, "kingpin_lower"),
                                        wheels.at(points, "kingpin_upper"), points["hp21"])
    wc = points["hp9"]
    pose = {"camber_deg": camber, "toe_deg": toe, "track_mm": 2 * wheels.side * wc[:, 1],
            "track_ground_mm": 2 * wheels.side * points["hp21"][:, 1],
            "wc_x_mm": wc[:, 0] - wheels.wc0[:, 0], "kpi_deg": kpi, "caster_deg": caster}
    return pose, scrub, trail


def pose_characteristics(wheels, points, axis):
    """Camber, toe, track (wheel centres and contact centres), wheel-centre x
    displacement, KPI and caster (dict of (n,))."""
    return _pose(wheels, points, axis)[0]


def point_velocity(t, tau, x):
    """Velocity (n, 3) of the knuckle points at x (n, 3) under the instant screw tau (n, 6):
    w' x (x - t) + t', per unit of the sweep parameter."""
    return cross(tau[:, :3], x - t) + tau[:, 3:]


def instant_screw_characteristics(wheels, t, tau, points):
    """Roll-centre height, anti-dive/anti-lift tangents and installation ratios.

    tau: (n, 6) rates of (w, t) per mm of wheel travel. points: dict with the contact
    centre "hp21", the wheel centre "hp9" and the damper's (and spring's) points:
    roles damper_lower (the knuckle or an arm, see Wheels.velocity), damper_upper (the
    chassis), (n, 3) each.
    * rch_mm: the front-view instant-centre line is perpendicular to the contact
      centre's velocity; its height at the centre plane y = 0 above the ground.
    * anti_dive_tan / anti_lift_tan: side-view slope of the line from the contact
      centre / wheel centre to the side-view instant centre, = v_x / v_z of that point
      (+ when the instant centre is behind and above: anti-dive for a front axle).
    * anti_squat_tan (when a row is a rear axle): slope of the line from the wheel
      centre to the side-view instant centre, + when the instant centre is ahead and
      above (= -anti_lift_tan: the wheel centre moves rearward in bump).
    * ir: wheel travel / damper compression, instantaneous (MacPherson: hp7-hp44, double
      wishbone: hp57-hp94);
      ir_spring the same for the spring, where the type has spring roles.
    """
    def velocity(x):
        return point_velocity(t, tau, x)

    c = points["hp21"]
    vc = velocity(c)
    vw = velocity(points["hp9"])
    rch = c[:, 1] * vc[:, 1] / vc[:, 2]
    out = {"rch_mm": rch}
    for key, role in (("ir", "damper"), ("ir_spring", "spring")):
        if f"{role}_lower" in wheels.roles:
            strut = wheels.at(points, f"{role}_lower") - wheels.at(points, f"{role}_upper")
            v = wheels.velocity(points, f"{role}_lower", velocity)
            out[key] = -1.0 / ((strut * v).sum(1) / norm(strut))
    out.update(anti_dive_tan=vc[:, 0] / vc[:, 2], anti_lift_tan=vw[:, 0] / vw[:, 2])
    if wheels.rear.any():
        out["anti_squat_tan"] = -out["anti_lift_tan"]
    return out


def vertical_characteristics(wheels, points, axis, t, tau):
    """All vertical-sweep characteristics (dict key -> (n,)), keys as in DESIGN.md."""
    out, scrub, trail = _pose(wheels, points, axis)
    out.update(scrub_mm=scrub, trail_mm=trail)
    out.update(kingpin_offsets(wheels.side, wheels.at(points, "kingpin_lower"),
                               wheels.at(points, "kingpin_upper"), points["hp9"], points["hp21"]))
    out.update(instant_screw_characteristics(wheels, t, tau, points))
    return out


def arm_angle(lower, upper, outer, inner):
    """Track rod (inner -> outer tie-rod point, hp14 -> hp12) to steering arm (foot of
    the outer point on the kingpin axis lower -> upper -> outer point), deg."""
    u = upper - lower
    u = u / norm(u, keepdims=True)
    foot = lower + np.einsum("nj,nj->n", outer - lower, u)[:, None] * u
    v = np.array([outer - inner, outer - foot])      # (2, n, 3)
    dots = np.einsum("knj,lnj->kln", v, v)           # the Gram matrix of v1, v2 per row
    cos = dots[0, 1] / np.sqrt(dots[0, 0] * dots[1, 1])
    return degrees(np.arccos(_unit_clip(cos)))


def inner_outer(left, right):
    """Steer angle magnitudes (deg) of the inner and outer wheel of the turn from the left
    and right wheels' angles (+ to the left): the turn is to the left where their sum is
    >= 0. Complex-step safe (the magnitude keeps the sign rule of the real part)."""
    turn_left = np.real(left + right) >= 0
    inner = np.where(turn_left, left, right)
    outer = np.where(turn_left, right, left)
    return inner * np.sign(np.real(inner)), outer * np.sign(np.real(outer))


def steering_characteristics(wheels, points, axis):
    """Steering-sweep characteristics over a rack grid symmetric about 0 (rack[i] = -rack[-1-i]).

    The other wheel is the mirror image at the mirrored rack travel, so the modelled
    wheel's sweep gives both: steer_left/right (+ to the left, ISO yaw), inner/outer
    (magnitudes, inner = the wheel on the inside of the turn), the steering package
    (engine.steering_package: ideal outer angle, Ackermann error, K and percent Ackermann
    at the turning radius on the design wheel-centre track, turning-circle radius,
    kerb-to-kerb diameter on the design contact-centre track). One design per call.
    """
    side = wheels.side
    raw = steer_rad(side, axis, wheels.spin0)
    solved = np.isfinite(raw)   # unwrap the solved steps only: a NaN would spread to all
    delta = np.full_like(raw, np.nan)
    steps = np.abs(np.diff(raw[solved]))
    # np.unwrap changes nothing where no step jumps by more than pi (always, short of lock)
    delta[solved] = degrees(raw[solved] if np.all(steps <= np.pi) else np.unwrap(raw[solved]))
    other = -delta[::-1]
    left, right = (delta, other) if side[0] > 0 else (other, delta)
    inner, outer = inner_outer(left, right)
    track0 = 2 * side * wheels.wc0[:, 1]
    ground_track0 = 2 * side * wheels.contact0[:, 1]
    base = wheels.wheelbase
    ideal_outer = sp.ideal_outer_deg(inner, track0, base)
    radius = sp.turning_radius_mm(inner, outer, base)
    out = {"steer_left_deg": left, "steer_right_deg": right,
           "steer_inner_deg": inner, "steer_outer_deg": outer,
           "steer_outer_ideal_deg": ideal_outer, "ackermann_error_deg": outer - ideal_outer,
           "ackermann_pct": sp.ackermann_pct(inner, outer, track0, base),
           "ackermann_radius_pct": sp.ackermann_radius_pct(inner, outer, radius, track0, base),
           "turning_radius_mm": radius,
           "kerb_diameter_mm": sp.kerb_diameter_mm(radius, base, ground_track0, wheels.tyre_width),
           "arm_angle_deg": arm_angle(*(wheels.at(points, role) for role in
                                        ("kingpin_lower", "kingpin_upper", "tierod_outer", "tierod_inner")))}
    out.update(pose_characteristics(wheels, points, axis))
    return out


def camber_to_ground(axis, ground_normal):
    """Camber relative to the ground, deg, + top outward: outboard spin axes (n, 3) against
    the ground's upward unit normals (n, 3) (the body-frame camber when the normal is +Z)."""
    return degrees(np.arcsin(_unit_clip(-(axis * ground_normal).sum(1))))


def ground_normal(contact_left, contact_right):
    """Upward unit normal (n, 3) of the roll-only ground plane through both contact centres:
    the plane holds the line between them and the body's X axis."""
    d = contact_left - contact_right
    n = np.stack([np.zeros(len(d)), -d[:, 2], d[:, 1]], axis=1)
    return n / norm(n, keepdims=True)


def axle_roll_centre(contact_left, v_left, contact_right, v_right):
    """Kinematic roll centre of an axle, front view (y, z): rc_y_mm, rch_mm (dict of (n,)).

    Each side's line passes through its contact centre perpendicular to the (y, z)
    velocity of the knuckle point there; the lines meet in the roll centre. rc_y_mm is its
    body y (ISO, + left), rch_mm its body-vertical height above the line through both
    contact centres. NaN where the lines are parallel (roll centre at infinity).
    """
    a = np.stack([v_left[:, 1:], v_right[:, 1:]], axis=1)               # (n, 2, 2) rows (vy, vz)
    b = np.stack([(contact_left[:, 1:] * v_left[:, 1:]).sum(1),
                  (contact_right[:, 1:] * v_right[:, 1:]).sum(1)], axis=1)
    det = a[:, 0, 0] * a[:, 1, 1] - a[:, 0, 1] * a[:, 1, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        y = (b[:, 0] * a[:, 1, 1] - a[:, 0, 1] * b[:, 1]) / det
        z = (a[:, 0, 0] * b[:, 1] - b[:, 0] * a[:, 1, 0]) / det
        slope = (contact_left[:, 2] - contact_right[:, 2]) / (contact_left[:, 1] - contact_right[:, 1])
    ground_z = contact_right[:, 2] + (y - contact_right[:, 1]) * slope
    return {"rch_mm": z - ground_z, "rc_y_mm": y}
