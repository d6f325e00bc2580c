"""Double wishbone, front (steered: tie rod on the rack) or rear (toe link fixed to the body).

Bodies: the lower wishbone (chassis pivots hp3 front, hp4 rear; ball joint hp6), the
upper wishbone (chassis pivots hp53 front, hp54 rear; ball joint hp56), the knuckle
(hp6, hp56, wheel centre hp9, derived spindle point hp20, tie-rod / toe-link outer hp12),
the tie rod hp12-hp14 with hp14 on the rack (``"steered": false``: a toe link, hp14 on
the body). Spring hp60 -> hp61 and damper hp94 -> hp57: the upper points on the chassis,
the lower points on the lower wishbone, the upper wishbone or the knuckle (design JSON
``"damper_on"`` and ``"spring_on"``: "lower" | "upper" | "knuckle"; default "lower", the
spring where the damper is).

Codes: the MacPherson's (CEVT template) where the role is the same - hp3/hp4 lower
pivots, hp6 lower ball joint, hp9 wheel centre, hp12/hp14 tie rod outer/inner. The CEVT
code list has no upper wishbone and the template's spring/damper rows are strut points,
so the double wishbone's own points are numbered 50 + the code of the MacPherson row with
the matching role: hp53/hp54/hp56 upper pivots and ball joint (lower: hp3/hp4/hp6),
hp57 damper upper (strut top mount hp7), hp60/hp61 spring lower/upper (spring seats
hp10/hp11), hp94 damper lower (damper bottom hp44). None of them is a row of the CEVT
template or a MacPherson code.

Rigid-knuckle formulation (engine.mechanisms.base), six equations per lane in mm:
  0, 1  lower ball joint hp6 on the lower-wishbone circle: |hp6-hp3|, |hp6-hp4| fixed
  2, 3  upper ball joint hp56 on the upper-wishbone circle: |hp56-hp53|, |hp56-hp54| fixed
  4     tie-rod / toe-link length |hp12 - hp14| fixed, hp14 moved by the rack in y
  5     the driver (base class)
Roles for the characteristics: kingpin axis hp6 -> hp56, damper hp94 -> hp57, spring
hp60 -> hp61 (installation ratios of both; a point on a wishbone moves with it, see
base.arm_velocity).
"""
import numpy as np

from ..errors import DesignError, quoted
from ..rotation import cross, norm
from .base import MIN_LENGTH_MM, RigidKnuckle, arm_point, check_lever, link_length

NAME = "double_wishbone"
HARDPOINT_NAMES = {
    "hp3": "lower wishbone front pivot",
    "hp4": "lower wishbone rear pivot",
    "hp6": "lower ball joint",
    "hp53": "upper wishbone front pivot",
    "hp54": "upper wishbone rear pivot",
    "hp56": "upper ball joint",
    "hp9": "wheel centre",
    "hp12": "tie rod outer (toe link outer)",
    "hp14": "tie rod inner (toe link inner)",
    "hp60": "spring lower",
    "hp61": "spring upper",
    "hp94": "damper lower",
    "hp57": "damper upper",
    "hp20": "spindle axis point",
    "hp21": "tyre contact point",
}
#: descriptive role names the design JSON accepts instead of the codes
ALIASES = {
    "lower_front": "hp3", "lower_rear": "hp4", "lower_ball": "hp6",
    "upper_front": "hp53", "upper_rear": "hp54", "upper_ball": "hp56",
    "tierod_inner": "hp14", "tierod_outer": "hp12", "wheel_centre": "hp9",
    "damper_lower": "hp94", "damper_upper": "hp57", "spring_lower": "hp60", "spring_upper": "hp61",
}
REQUIRED_CODES = ("hp3", "hp4", "hp6", "hp53", "hp54", "hp56", "hp9", "hp12", "hp14",
                  "hp60", "hp61", "hp94", "hp57")
DERIVED_CODES = ("hp20", "hp21")
#: wishbone body per "damper_on" / "spring_on" value
ON = {"lower": "lower_wishbone", "upper": "upper_wishbone", "knuckle": "knuckle"}
OPTION_NAMES = ("damper_on", "spring_on")
BODIES = ("knuckle", "chassis", "rack", "lower_wishbone", "upper_wishbone")
#: arms: body -> (front pivot, rear pivot, ball joint); they turn about their pivot axis
ARMS = {"lower_wishbone": ("hp3", "hp4", "hp6"), "upper_wishbone": ("hp53", "hp54", "hp56")}
ROLES = {"kingpin_lower": "hp6", "kingpin_upper": "hp56", "damper_lower": "hp94",
         "damper_upper": "hp57", "spring_lower": "hp60", "spring_upper": "hp61",
         "tierod_outer": "hp12", "tierod_inner": "hp14", "wheel_centre": "hp9"}
KNUCKLE_CODES = ("hp6", "hp56", "hp9", "hp12", "hp20")
CHASSIS_CODES = ("hp3", "hp4", "hp53", "hp54", "hp57", "hp61")
RACK_CODE = "hp14"
#: the type's points whose body each design chooses (damper_on / spring_on)
CARRIED_CODES = ("hp60", "hp94")


def options(raw):
    """The type's options from the design JSON: damper_on (default "lower") and spring_on
    (default: damper_on), each "lower" | "upper" | "knuckle"."""
    out = {}
    for name, default in (("damper_on", "lower"), ("spring_on", None)):
        value = raw.get(name, default if default else out["damper_on"])
        if not isinstance(value, str) or value not in ON:
            raise DesignError(f"{name}: {quoted(value)} is not one of {', '.join(ON)}")
        out[name] = value
    return out


def default_bodies(opts):
    """code -> body fixed by the mechanism for a design with options ``opts``."""
    bodies = {c: "chassis" for c in CHASSIS_CODES}
    bodies.update({c: "knuckle" for c in KNUCKLE_CODES})
    bodies.update(hp14="rack", hp94=ON[opts["damper_on"]], hp60=ON[opts["spring_on"]])
    return bodies


def _check_arm(p, front, rear, ball, name):
    link_length(p, front, rear, f"{name} pivot axis (coincident {name} pivots)")
    check_lever(p, front, rear, ball, name)


def check_geometry(p):
    """Refuse a design whose links are degenerate (p: code -> ISO point, mm)."""
    _check_arm(p, "hp3", "hp4", "hp6", "lower wishbone")
    _check_arm(p, "hp53", "hp54", "hp56", "upper wishbone")
    link_length(p, "hp6", "hp56", "kingpin axis (coincident ball joints)")
    link_length(p, "hp12", "hp14", "tie rod / toe link")
    link_length(p, "hp94", "hp57", "damper")
    link_length(p, "hp60", "hp61", "spring")
    if abs(p["hp56"][2] - p["hp6"][2]) < MIN_LENGTH_MM:
        raise DesignError("hp6 and hp56 are at the same height: the kingpin axis is horizontal")


def derive(p):
    """The type's own derived points: none (hp20, hp21 are derived for every type)."""


def move_body_point(design, body, p, R, t):
    """Positions (m, 3) over poses R (m, 3, 3), t (m, 3) of a point p (ISO) on a wishbone:
    it turns with the wishbone about its pivot axis, set by the wishbone's ball joint."""
    p0 = design.points_iso
    front, rear, ball = (p0[c] for c in ARMS[body])
    m = len(t)
    rows = lambda x: np.repeat(x[None], m, 0)  # noqa: E731
    return arm_point(rows(front), rows(rear), rows(ball), R @ ball + t, rows(p))


# knuckle body points carried in the formulation, in this order, and the link ends
BODY_CODES = ("hp6", "hp56", "hp12", "hp9")
_HP6, _HP56, _HP12, _HP9 = range(4)
_LINK_END = [_HP6, _HP6, _HP56, _HP56, _HP12]   # knuckle end of links 0..4
_ANCHORS = ("hp3", "hp4", "hp53", "hp54", "hp14")  # their chassis / rack end


class Mechanism(RigidKnuckle):
    """n lanes of the double-wishbone mechanism (see the module doc for the equations)."""

    ball_joint = "hp6"
    setup_codes = BODY_CODES + _ANCHORS

    def _setup(self, g):
        self.body = np.array([g(c) for c in BODY_CODES]).transpose(1, 0, 2)  # (n, 4, 3)
        self.anchor = np.array([g(c) for c in _ANCHORS]).transpose(1, 0, 2)  # (n, 5, 3)
        gap = self.body[:, _LINK_END] - self.anchor
        self.length = norm(gap)  # complex-step safe (np.linalg.norm is not)
        self._held = _HP6 if self.hold == "ball_joint" else _HP9

    def world(self, R, t, lanes=slice(None)):
        """World coordinates (m, 4, 3) of the body points hp6, hp56, hp12, hp9."""
        return self.body[lanes] @ R.transpose(0, 2, 1) + t[:, None, :]

    def _gaps(self, R, t, s, lanes):
        """World body points and the five link vectors (knuckle end - chassis/rack end)."""
        P = self.world(R, t, lanes)
        Q = self.anchor[lanes].copy()
        Q[:, 4, 1] += self.rack(s, lanes)
        return P, P[:, _LINK_END] - Q

    def evaluate(self, R, t, s, lanes=slice(None)):
        """Residuals F (m, 6), Jacobian J (m, 6, 6) wrt (dw, dt), and dF/ds (m, 6).

        Rows 0-4: (|D|^2 - L^2) / (2 L) for link vector D of design length L, gradient
        b = D / L with respect to the link's knuckle end; row k of J is [a_k x b_k, b_k]
        with a_k that end's lever arm from the pose origin t. Complex-step safe: with
        complex design points (or poses) every array keeps their dtype.
        """
        m = R.shape[0]
        hold_off = self.hold_offset(s, lanes)
        P, D = self._gaps(R, t, s, lanes)
        L = self.length[lanes]
        grad = D / L[:, :, None]
        real = np.result_type(R, t, self.body)  # complex under a complex step
        F = np.empty((m, 6), real)
        F[:, :5] = 0.5 * ((D * grad).sum(2) - L)
        J = np.empty((m, 6, 6), real)
        J[:, :5, :3] = cross(P[:, _LINK_END] - t[:, None, :], grad)
        J[:, :5, 3:] = grad
        self.drive(R, t, P[:, self._held], hold_off, lanes, F, J)
        dFds = np.zeros((m, 6), real)
        if self.swept == "rack":
            dFds[:, 4] = -grad[:, 4, 1]
        else:
            dFds[:, 5] = -1.0
        return F, J, dFds

    def residual_mm(self, R, t, s, lanes=slice(None)):
        """Largest constraint error per lane, mm, from exact distances (not the Newton form)."""
        _, D = self._gaps(R, t, s, lanes)
        errs = np.linalg.norm(D, axis=2) - self.length[lanes]
        held = self.driver_error(R, t, s, lanes)
        return np.max(np.abs(np.column_stack([errs, held])), axis=1)
