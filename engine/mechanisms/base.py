"""What every suspension type shares: the rigid knuckle, its driver and its wheel.

A mechanism module (one per suspension type, e.g. ``macpherson``) describes its
hardpoints (codes, names, bodies, which are required), checks a design's geometry,
derives its extra points, and provides a :class:`RigidKnuckle` subclass with the five
constraint equations of its links. This base class holds what does not depend on the
type:

* the unknowns: the knuckle pose (R, t), world point = R @ p_design + t, so R = I,
  t = 0 at design; Newton updates are a small rotation vector dw and a translation dt
  (R <- exp([dw]x) R, t <- t + dt) and the Jacobian rows are with respect to (dw, dt);
* equation 5, the driver ("hold"): wheel-centre z (vertical travel), tyre-contact z at
  ground (steering, "ground") or the lower ball joint's z (steering, "thesis");
* the sweep parameter s: the driver offset in mm (swept="travel") or the rack
  displacement in +Y ISO, mm (swept="rack"); the other one is fixed per lane.

Everything is vectorised over a leading axis of lanes (designs x directions). The
continuation (engine.continuation) only uses ``n``, ``evaluate`` and ``residual_mm``.

Arms (``arm_point``, ``arm_velocity``): a body that turns about a chassis-fixed pivot axis
(front pivot -> rear pivot) and is driven by a knuckle point on it (its ball joint), e.g.
a wishbone. A point on it has no unknowns of its own: the ball joint's position gives the
arm's angle and the ball joint's velocity its angular rate.
"""
import numpy as np

from ..errors import DesignError
from ..rotation import cross, norm

HOLDS = ("wheel_centre", "ground", "ball_joint")
_DRIVE_ROW = np.array([0.0, 0.0, 0.0, 1.0])   # row 5 of J from column 2 on: d/d(w_z), d/dt
EZ = np.array([0.0, 0.0, 1.0])
#: the shortest link, lever or axis a design may have (mm): shorter is degenerate
MIN_LENGTH_MM = 0.1


def link_length(p, a, b, what):
    """|p[b] - p[a]| (mm) of a design's link ``what`` (p: code -> ISO point), or DesignError
    "<a> and <b> coincide ...: zero-length <what>" below MIN_LENGTH_MM."""
    d = float(np.linalg.norm(p[a] - p[b]))
    if d < MIN_LENGTH_MM:
        raise DesignError(f"{a} and {b} coincide ({d:.3g} mm apart): zero-length {what}")
    return d


def check_lever(p, front, rear, ball, name):
    """Refuse an arm ``name`` whose ball joint lies on its pivot axis front -> rear (no
    lever to turn it); the axis itself must have a length (link_length)."""
    _, lever = _pivot_frame(p[front], p[rear], p[ball])
    if norm(lever) < MIN_LENGTH_MM:
        raise DesignError(f"{ball} lies on the {name} pivot axis {front}-{rear}: the {name} has no lever")


class RigidKnuckle:
    """Constant data of n lanes of a rigid-knuckle mechanism (one design may fill several).

    designs: list of engine.Design (one per lane, all of this suspension type). hold:
    driver kind (HOLDS). swept: "travel" or "rack". hold_mm / rack_mm: the fixed value
    of the other one, per lane. Subclasses set ``ball_joint`` (the code whose z the
    "ball_joint" hold keeps) and ``setup_codes`` (the codes their ``_setup`` reads, fetched
    in one pass), and fill their own constants in ``_setup``.
    """

    ball_joint = "hp6"
    setup_codes = ()

    def __init__(self, designs, hold, swept, hold_mm=0.0, rack_mm=0.0):
        if hold not in HOLDS:
            raise ValueError(f"hold must be one of {HOLDS}")
        self.hold, self.swept = hold, swept
        held = self.ball_joint if hold == "ball_joint" else "hp9"
        codes = list(dict.fromkeys(("hp9", "hp20", "hp21", held) + tuple(self.setup_codes)))
        block = np.array([[d.points_iso[c] for c in codes] for d in designs])   # (n, codes, 3)
        column = {c: j for j, c in enumerate(codes)}

        def g(code):
            """The design points of ``code`` of every lane, (n, 3)."""
            if code in column:
                return block[:, column[code]]
            return np.array([d.points_iso[code] for d in designs])

        self.n = len(designs)
        spin = g("hp9") - g("hp20")
        self.spin_axis = spin / norm(spin, keepdims=True)  # outboard
        self.radius = np.array([d.settings.tyre_loaded_radius_mm for d in designs])
        self.ground_z = g("hp21")[:, 2]
        self.held_point = g(held)  # knuckle point whose height the driver sets
        self.hold_ref = self.ground_z if hold == "ground" else self.held_point[:, 2]
        self.hold_mm = np.full(self.n, hold_mm, float)
        self.rack_mm = np.full(self.n, rack_mm, float)
        self._setup(g)

    def _setup(self, g):
        """Type-specific constants from g(code) -> (n, 3) design points (ISO)."""
        raise NotImplementedError

    def spin(self, R, lanes=slice(None)):
        """Outboard unit spin axis (m, 3) at poses R."""
        return np.einsum("nij,nj->ni", R, self.spin_axis[lanes])

    def hold_offset(self, s, lanes):
        """The driver offset per lane for sweep parameter values s."""
        return s if self.swept == "travel" else self.hold_mm[lanes]

    def rack(self, s, lanes):
        """The rack travel per lane for sweep parameter values s."""
        return self.rack_mm[lanes] if self.swept == "travel" else s

    def drive(self, R, t, held, hold_off, lanes, F, J):
        """Fill row 5 (the driver) of F (m, 6) and J (m, 6, 6) in place.

        held: world position (m, 3) of the held knuckle point (wheel centre or ball joint).
        Row 5 is z(held) - (reference + offset); for the "ground" hold the contact centre
        (lowest point of the wheel disc) is held instead of the wheel centre.
        """
        axis = self.spin(R, lanes) if self.hold == "ground" else None
        self.drive_lever(held - t, held[:, 2], hold_off, lanes, F, J, axis)

    def drive_lever(self, lever, z, hold_off, lanes, F, J, axis=None):
        """drive() from the held point's lever arm from the pose origin (m, 3) and its
        height z (m,); axis: the outboard spin axes (m, 3) at the poses (for the "ground"
        hold; may be None otherwise)."""
        row = J[:, 5]
        row[:, 0] = lever[:, 1]           # (lever x ez) = (y, -x, 0)
        row[:, 1] = -lever[:, 0]
        row[:, 2:] = _DRIVE_ROW
        F[:, 5] = self.driver_value(z, None if axis is None else axis[:, 2], hold_off, lanes)
        if self.hold == "ground":
            # d(-radius * sqrt(1 - a_z^2)) = radius * a_z / sqrt(1 - a_z^2) * (a x ez) . dw
            k = self.radius[lanes] * axis[:, 2] / np.sqrt(1.0 - axis[:, 2] ** 2)
            row[:, 0] += k * axis[:, 1]
            row[:, 1] -= k * axis[:, 0]

    def driver_value(self, z, axis_z, hold_off, lanes):
        """The driver equation's value per lane, mm: the held point's height z (m,) less
        its reference and offset; for the "ground" hold the contact centre's (the lowest
        point of the wheel disc), z - radius sqrt(1 - a_z^2), axis_z (m,) the outboard
        spin axis's z at the poses (None for the other holds)."""
        value = z - (self.hold_ref[lanes] + hold_off)
        if self.hold == "ground":
            value = value - self.radius[lanes] * np.sqrt(1.0 - axis_z ** 2)
        return value

    def driver_error(self, R, t, s, lanes=slice(None)):
        """Error of the driver equation per lane, mm, at poses R, t."""
        z = (self.held_point[lanes, None] @ R.transpose(0, 2, 1))[:, 0, 2] + t[:, 2]
        axis_z = self.spin(R, lanes)[:, 2] if self.hold == "ground" else None
        return self.driver_value(z, axis_z, self.hold_offset(s, lanes), lanes)


def _pivot_frame(front, rear, ball):
    """Unit pivot axes a (m, 3) and the ball joints' lever r (m, 3) perpendicular to a
    (complex-step safe: rotation.norm, not np.linalg.norm)."""
    a = rear - front
    a = a / norm(a, keepdims=True)
    d = ball - front
    return a, d - (d * a).sum(-1, keepdims=True) * a


def arm_point(front, rear, ball0, ball, x0):
    """Positions (m, 3) of points x0 (design, (m, 3)) on arms turning about the chassis
    axes front -> rear whose ball joints moved from ball0 to ball (all (m, 3), mm).

    The arm's rotation angle theta about a = unit(rear - front) takes the ball joint's
    lever r0 (design, perpendicular to a) to r: cos = r0.r / |r0|^2, sin = a.(r0 x r) /
    |r0|^2; x0 turns by the same angle (Rodrigues' formula about the axis through front).
    """
    a, r0 = _pivot_frame(front, rear, ball0)
    _, r = _pivot_frame(front, rear, ball)
    rr = (r0 * r0).sum(-1, keepdims=True)
    cos = (r0 * r).sum(-1, keepdims=True) / rr
    sin = (a * cross(r0, r)).sum(-1, keepdims=True) / rr
    d = x0 - front
    return front + d * cos + cross(a, d) * sin + a * (a * d).sum(-1, keepdims=True) * (1.0 - cos)


def arm_velocity(front, rear, ball, v_ball, x):
    """Velocities (m, 3) of points x on arms turning about the axes front -> rear, driven by
    their ball joints at ``ball`` moving at v_ball (all (m, 3)): the arm's angular rate
    about a is omega = (a x r) . v_ball / |r|^2 (r: the ball joint's lever) and a point x
    moves at omega a x (x - front). Rates are per unit of whatever v_ball is per."""
    a, r = _pivot_frame(front, rear, ball)
    omega = (cross(a, r) * v_ball).sum(-1, keepdims=True) / (r * r).sum(-1, keepdims=True)
    return omega * cross(a, x - front)
