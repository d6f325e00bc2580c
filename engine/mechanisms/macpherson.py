"""MacPherson strut (DESIGN.md, "Mechanism"; thesis ch. 2.3-2.7): hardpoints and equations.

Bodies: the lower arm (chassis bushes hp3, hp4; ball joint hp6), the knuckle with the
strut's lower part (hp6, hp9, hp12, hp44, derived hp20, hp46), the strut's upper part
turning in the top mount hp7 (chassis), the tie rod hp12-hp14 with hp14 on the rack.

Rigid-knuckle formulation (engine.mechanisms.base): six equations per lane, all in mm so
the residual reads as a length error:
  0, 1  lower ball joint hp6 on the lower-arm circle: |hp6-hp3| and |hp6-hp4| fixed
  2     tie-rod length |hp12 - hp14| fixed, hp14 moved by the rack in y
  3, 4  the knuckle's strut axis passes through the top mount hp7 (two normals)
  5     the driver (base class): wheel-centre z, tyre-contact z at ground, or hp6 z
Roles for the characteristics: kingpin axis hp6 -> hp7, damper hp44 -> hp7.
"""
import numpy as np

from ..errors import DesignError
from ..rotation import cross, norm
from .base import MIN_LENGTH_MM, RigidKnuckle, check_lever, link_length

NAME = "macpherson"
HARDPOINT_NAMES = {
    "hp3": "lower arm front bush",
    "hp4": "lower arm rear bush",
    "hp6": "lower ball joint",
    "hp7": "strut top mount",
    "hp9": "wheel centre",
    "hp12": "tie rod outer",
    "hp14": "tie rod inner",
    "hp36": "strut aligning point",
    "hp44": "damper bottom",
    "hp20": "spindle axis point",
    "hp21": "tyre contact point",
    "hp46": "auxiliary point",
}
#: descriptive role names the design JSON accepts instead of the codes
ALIASES = {"lower_front": "hp3", "lower_rear": "hp4", "lower_ball": "hp6", "top_mount": "hp7",
           "wheel_centre": "hp9", "tierod_outer": "hp12", "tierod_inner": "hp14",
           "damper_lower": "hp44", "strut_aligning": "hp36"}
REQUIRED_CODES = ("hp3", "hp4", "hp6", "hp7", "hp9", "hp12", "hp14", "hp44")
DERIVED_CODES = ("hp20", "hp21", "hp46")
#: bodies a point of this type may be given (design JSON "bodies", Input's Body column)
BODIES = ("knuckle", "chassis", "rack", "strut")
DEFAULT_BODIES = {
    "hp3": "chassis", "hp4": "chassis", "hp7": "chassis",
    "hp6": "knuckle", "hp9": "knuckle", "hp12": "knuckle", "hp44": "knuckle",
    "hp20": "knuckle", "hp46": "knuckle", "hp14": "rack", "hp36": "strut",
}
OPTION_NAMES = ()
#: arms (bodies turning about a chassis axis, see base.arm_point): none modelled here
ARMS = {}
#: what the characteristics need, by role
ROLES = {"kingpin_lower": "hp6", "kingpin_upper": "hp7", "damper_lower": "hp44",
         "damper_upper": "hp7", "tierod_outer": "hp12", "tierod_inner": "hp14",
         "wheel_centre": "hp9"}
#: points the solver moves with the knuckle / keeps on the chassis; the rack point
KNUCKLE_CODES = ("hp6", "hp9", "hp12", "hp20", "hp44", "hp46")
CHASSIS_CODES = ("hp3", "hp4", "hp7")
RACK_CODE = "hp14"
#: the type's points whose body each design chooses: none
CARRIED_CODES = ()
_STRUT_LINE_TOLERANCE_MM = 0.5


def options(raw):
    """The type's options from the design JSON: none."""
    return {}


def default_bodies(opts):
    """code -> body fixed by the mechanism (the same for every MacPherson design)."""
    return dict(DEFAULT_BODIES)


def check_geometry(p):
    """Refuse a design whose links are degenerate (p: code -> ISO point, mm)."""
    link_length(p, "hp3", "hp4", "lower arm pivot axis (coincident lower-arm bushes)")
    link_length(p, "hp6", "hp3", "lower arm front link")
    link_length(p, "hp6", "hp4", "lower arm rear link")
    link_length(p, "hp12", "hp14", "tie rod")
    link_length(p, "hp7", "hp44", "strut (damper)")
    check_lever(p, "hp3", "hp4", "hp6", "lower arm")
    if "hp36" in p:
        u = p["hp7"] - p["hp36"]
        if np.linalg.norm(u) < MIN_LENGTH_MM:
            raise DesignError("hp36 and hp7 coincide: the strut axis is undefined")
        u = u / np.linalg.norm(u)
        r = p["hp44"] - p["hp7"]
        miss = float(np.linalg.norm(r - (r @ u) * u))
        if miss > _STRUT_LINE_TOLERANCE_MM:
            raise DesignError(
                f"hp44 is {miss:.2f} mm off the strut axis hp36-hp7: the knuckle's strut axis "
                "cannot pass through the top mount hp7")


def derive(p):
    """The type's own derived points: hp46, 10 % of the way from hp44 towards hp7."""
    p["hp46"] = p["hp44"] + 0.1 * (p["hp7"] - p["hp44"])


def move_body_point(design, body, p, R, t):
    """Positions (m, 3) over poses R (m, 3, 3), t (m, 3) of a point p (ISO) on a body
    of this type that is not the knuckle, chassis or rack: "strut" points (hp36) stay on
    the strut axis at their design distance from the top mount hp7."""
    p0 = design.points_iso
    u0 = (p0["hp7"] - p0["hp44"]) / np.linalg.norm(p0["hp7"] - p0["hp44"])
    return p0["hp7"] + ((p - p0["hp7"]) @ u0) * (R @ u0)


# knuckle body points carried in the formulation, in this order: the three distance
# constraints' moving points (hp6 twice: to hp3 and to hp4; hp12 to hp14), then hp44, hp9
BODY_CODES = ("hp6", "hp6", "hp12", "hp44", "hp9")
_HP6, _HP12, _HP44, _HP9 = 0, 2, 3, 4
# per-lane constants, one column per lane (39, n): the knuckle-fixed vectors turned by
# R - body points (5 x 3), the strut normals (2 x 3) and the outboard spin axis (3) -,
# anchors hp3, hp4, hp14 (3 x 3; hp14 moved by the lane's rack when the rack is fixed),
# link lengths (3), hp7 (3)
_TURNED, _ANCHOR, _LENGTH, _TOP = slice(0, 24), slice(24, 33), slice(33, 36), slice(36, 39)
_NORMALS, _AXIS = slice(5, 7), 7
_NEXT, _AFTER = [1, 2, 0], [2, 0, 1]   # a x b = a[next] b[after] - a[after] b[next]


def _perpendiculars(u):
    """Two unit vectors (n, 2, 3) perpendicular to unit vectors u (n, 3) and to each other."""
    helper = np.where(np.abs(u[:, :1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
    e1 = cross(u, helper)
    e1 = e1 / norm(e1, keepdims=True)
    return np.array([e1, cross(u, e1)]).transpose(1, 0, 2)


class Mechanism(RigidKnuckle):
    """n lanes of the MacPherson mechanism (see the module doc for the equations)."""

    ball_joint = "hp6"
    setup_codes = ("hp6", "hp12", "hp44", "hp3", "hp4", "hp14", "hp7")

    def _setup(self, g):
        body = np.array([g(c) for c in BODY_CODES]).transpose(1, 0, 2)  # (n, 5, 3)
        anchor = np.array([g("hp3"), g("hp4"), g("hp14")]).transpose(1, 0, 2)  # (n, 3, 3), hp14 before rack
        length = norm(body[:, :3] - anchor)
        hp7 = g("hp7")
        strut = hp7 - body[:, _HP44]
        self.strut_dir = strut / norm(strut, keepdims=True)
        normals = _perpendiculars(self.strut_dir)  # (n, 2, 3), knuckle-fixed
        if self.swept == "travel":   # the rack is fixed per lane: move hp14 once, here
            anchor[:, 2, 1] += self.rack_mm
        self._rows = np.concatenate([body.reshape(-1, 15), normals.reshape(-1, 6), self.spin_axis,
                                     anchor.reshape(-1, 9), length, hp7], axis=1)   # (n, 39)
        self.const = self._rows.T   # (39, n)
        self._held = _HP6 if self.hold == "ball_joint" else _HP9
        # every lane the same constants (one design's sweep): that one column, and its
        # turned vectors as one matrix for one 2-D product instead of per-row products
        self._one = self.const[:, :1] if (self.const == self.const[:, :1]).all() else None
        if self._one is not None:
            self._vectors = self._one[_TURNED, 0].reshape(8, 3)

    def _frame(self, R, t, s, lanes):
        """The equations' ingredients, components first (m rows last, one long inner loop
        per numpy call): knuckle-fixed vectors turned by R (8, 3, m: body points' lever
        arms, strut normals, spin axis), the three links' vectors D (3, 3, m: knuckle end
        - anchor, hp14 moved by the rack), lengths (3, m or 1), hp7 (3, m or 1), t (3, m)."""
        m = R.shape[0]
        if self._one is not None:
            c = self._one
            # (R p_k)_i = sum_j p_kj R_ij: vectors (8, 3) @ (3, 3m), R's rows stacked by component
            turned = (self._vectors @ R.transpose(1, 0, 2).reshape(3 * m, 3).T).reshape(8, 3, m)
        else:   # per-row constants (lanes of many designs): a stack of small products
            rows = self._rows[lanes]
            turned = (rows[:, _TURNED].reshape(m, 8, 3) @ R.transpose(0, 2, 1)).transpose(1, 2, 0)
            c = rows.T
        tT = t.T
        D = turned[:3] + (tT - c[_ANCHOR].reshape(3, 3, -1))
        if self.swept == "rack":
            D[2, 1] -= s
        return turned, D, c[_LENGTH], c[_TOP], tT

    def evaluate(self, R, t, s, lanes=slice(None)):
        """Residuals F (m, 6), Jacobian J (m, 6, 6) wrt (dw, dt), and dF/ds (m, 6).

        s: sweep parameter per lane (mm): driver offset for swept="travel", rack for "rack".
        Row k of J is [a_k x b_k, b_k]: b_k is the constraint's gradient with respect to
        the moving point and a_k that point's lever arm from the pose origin t.
        (Computed components first, F and J returned as transposed views.)
        """
        m = R.shape[0]
        turned, D, L, hp7, tT = self._frame(R, t, s, lanes)
        real = np.result_type(turned, t)  # complex under a complex step
        FT = np.empty((6, m), real)
        JT = np.empty((6, 6, m), real)
        B = JT[:5, 3:]                         # the gradients b_k (5, 3, m)
        grad = np.divide(D, L[:, None], out=B[:3])
        E = turned[_NORMALS]
        np.negative(E, out=B[3:])
        FT[:3] = 0.5 * ((D * grad).sum(1) - L)
        lever = hp7 - tT
        FT[3:5] = (E * (lever - turned[_HP44])).sum(1)
        A = np.empty((5, 3, m), real)          # the lever arms a_k
        A[:3] = turned[:3]
        A[3:] = lever
        np.subtract(A.take(_NEXT, 1) * B.take(_AFTER, 1), A.take(_AFTER, 1) * B.take(_NEXT, 1),
                    out=JT[:5, :3])   # a x b
        F, J = FT.T, JT.transpose(2, 0, 1)
        held = turned[self._held]
        self.drive_lever(held.T, held[2] + tT[2], self.hold_offset(s, lanes), lanes, F, J, turned[_AXIS].T)
        dFds = np.zeros((m, 6), real)
        if self.swept == "rack":
            dFds[:, 2] = -grad[2, 1]
        else:
            dFds[:, 5] = -1.0
        return F, J, dFds

    def residual_mm(self, R, t, s, lanes=slice(None)):
        """Largest constraint error per lane, mm, from exact distances (not the Newton form)."""
        turned, D, L, hp7, tT = self._frame(R, t, s, lanes)
        errs = np.sqrt((D * D).sum(1)) - L
        # distance of hp7 from the strut axis: its components along the two unit normals
        off = (turned[_NORMALS] * (hp7 - tT - turned[_HP44])).sum(1)
        off_strut = np.sqrt((off * off).sum(0))
        held = self.driver_value(turned[self._held, 2] + tT[2], turned[_AXIS, 2], self.hold_offset(s, lanes), lanes)
        return np.maximum(np.abs(errs).max(0), np.maximum(off_strut, np.abs(held)))
