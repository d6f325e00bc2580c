"""Sensitivity: how each hardpoint coordinate moves every characteristic and gain.

Tables (SensitivityResult.tables): "design" - the vertical characteristics at design
(travel 0); "gains" - the vertical gains (+-10 mm secants, anti-dive/lift); "roll" -
engine.roll's coefficients per degree; "steering" - engine.steering's summary (rack gain
at centre, steering ratio, the lock values).

Parameters ("coordinates"): every hardpoint coordinate the design gives, named "hp3.x",
"hp3.y", "hp3.z", ..., in the design's own frame (CEVT or ISO), per mm; and the static
settings ``static_camber_deg`` and ``static_toe_deg``, per deg. Moving a parameter means
the design with that one value changed and everything derived from it re-derived as
load_design does (engine.design.derive_points): hp20 and hp21 follow hp9 and the static
camber/toe, so moving hp9 z moves the ground (the contact centre's height at design) and
the zero of wheel travel with it; the links keep the lengths of the moved design. In the
roll table a coordinate moves on both wheels of the axle (the design and its mirror).

Exact derivatives by implicit differentiation through the constraint Jacobian. At each
needed pose q = (R, t) (wheel travel -10, 0, +10 mm, +-1 deg of roll, the rack ends, or
the travels asked for) the constraints F(q, p, s) = 0 give dq/dp = -J_q^-1 (J_p + dF/ds
ds/dp) (ds/dp: a roll travel (T/2) tan(phi) moves with the contact track T). The instant
screw tau = -J_q^-1 dF/ds (roll centre, anti-dive/lift, installation ratio, rack gain) is
differentiated along the exact first-order motion (q + dq, p + dp); so are the
characteristics.

J_p and the derivatives along that motion come from the complex-step method (Squire &
Trapp 1998; Martins, Sturdza & Alonso 2003): the derived points, the mechanism's
equations and the characteristics are evaluated at p + i h e_j with h = 1e-30, and
Im f / h = df/dp_j to round-off - there is no subtraction, so no step-size error (the
error is O(h^2) = 1e-60 relative) and no cancellation. A finite difference of evaluate
could not be exact; an analytic J_p would be one more hand derivation per suspension
type. The engine's geometry is complex-step safe for this (engine.rotation.norm, atan2
and degrees, complex-preserving dtypes in the mechanisms' evaluate); tests check every
bundled example design against central differences of full runs.

Cost: one continuation of the design to the travels (gains and roll) and one to the rack
ends; then one vectorised evaluation of the equations per motion (every (pose x
parameter) row, and six rows per pose of the design stepped along each pose unknown for
the screw's derivative), one factorisation of J_q per pose, and the characteristics of
the design wheel's rows - in roll the other wheel is the design wheel's mirror image at
the opposite roll angle, and the design wheel at roll 0 its pose at travel 0. No
perturbed runs.
"""
from dataclasses import fields, replace

import numpy as np

from . import characteristics as ch
from .design import derive_points, load_design
from .errors import DesignError, finite_number
from .frames import to_iso
from .gains import GAIN_TRAVELS_MM, anti_pct_keys, vertical_gains
from .records import record
from .results import (ANTI_KEYS, CHARACTERISTICS, GAIN_KEYS, GAIN_UNITS, REAR_AXLE_KEYS,
                      ROLL_GAIN_DEG, ROLL_GAINS, SPRING_KEYS, STEERING_SUMMARY, VERTICAL_KEYS, _json_all,
                      json_scalars, vertical_keys)
from .roll import axle_characteristics, roll_coefficients, roll_travel
from .rotation import cross, degrees
from .steering_package import kerb_diameter_mm, lock_ends, steering_ratio, turning_radius_mm
from .sweeps import STEER_MODES, check_steer_mode, check_steered, mechanism_points, solve_poses, travel_hold

#: the static settings that are parameters too (deg)
SETTING_PARAMETERS = ("static_camber_deg", "static_toe_deg")
AXES = "xyz"
DEFAULT_TOLERANCE_MM = 1.0
DEFAULT_TOLERANCE_DEG = 0.0   # static camber/toe are alignment settings, not jig tolerances
TOP_COUNT = 5
ROLL_ANGLES_DEG = (-ROLL_GAIN_DEG, 0.0, ROLL_GAIN_DEG)
#: the tables of a SensitivityResult: what each holds the derivatives of
TABLES = ("design", "gains", "roll", "steering")
#: the table of each kind of value ("of": a worksheet function's, a target's), by name
TABLE_OF = {"design": "design", "gain": "gains", "gains": "gains", "roll": "roll", "steering": "steering"}
#: the steering package's values that move with the design (the lock rack positions are
#: the setting rack_travel_mm)
STEERING_TABLE_KEYS = tuple(k for k in STEERING_SUMMARY if not k.endswith("_lock_rack_mm"))
STEP = 1e-30                  # complex step
_NO_LEVER = 1e-12             # |derivative| at or below this: round-off, not a lever


def coordinates(design):
    """The parameter names of a design: "hp3.x" ... for every given (not derived) hardpoint,
    the suspension type's codes first in its order, then extra points; then the static
    camber and toe settings."""
    mech = design.mechanism
    given = [c for c in design.points_iso if c not in mech.DERIVED_CODES]
    codes = [c for c in mech.HARDPOINT_NAMES if c in given] + [c for c in given if c not in mech.HARDPOINT_NAMES]
    return [f"{c}.{a}" for c in codes for a in AXES] + list(SETTING_PARAMETERS)


def coordinate_unit(name):
    """"deg" for the static camber/toe settings, "mm" for a hardpoint coordinate."""
    return "deg" if name in SETTING_PARAMETERS else "mm"


def default_tolerance(name):
    """The +- tolerance a coordinate gets unless one is given: DEFAULT_TOLERANCE_MM for a
    hardpoint coordinate, DEFAULT_TOLERANCE_DEG for the static camber / toe."""
    return DEFAULT_TOLERANCE_DEG if coordinate_unit(name) == "deg" else DEFAULT_TOLERANCE_MM


def check_coordinate(design, name, what="coordinate"):
    """DesignError unless ``name`` is one of the design's parameters (coordinates(design))."""
    if not isinstance(name, str) or name not in coordinates(design):
        mech = design.mechanism
        code = name.split(".")[0] if isinstance(name, str) else name
        if code in mech.DERIVED_CODES:
            why = (f"{code} is derived (from hp9, the static camber/toe and the loaded radius): "
                   "move those instead")
        elif code in design.points_iso:
            why = "the axis must be x, y or z"
        else:
            why = "the design has no such hardpoint (give it as 'hp14.z', or static_camber_deg / static_toe_deg)"
        raise DesignError(f"{what} {name!r}: {why}")


def moved_design(design, changes):
    """The design with the given parameters moved (name -> offset, mm in the design's
    frame or deg), everything derived re-derived and validated by load_design."""
    raw = design.to_dict()
    for name, offset in changes.items():
        check_coordinate(design, name)
        if name in SETTING_PARAMETERS:
            raw["settings"][name] += float(offset)
        else:
            code, axis = name.split(".")
            raw["hardpoints"][code][AXES.index(axis)] += float(offset)
    return load_design(raw)


def complex_step_designs(design, names):
    """Per parameter in ``names``, the design with that parameter moved by i * STEP
    (complex points), derived points re-derived: evaluating anything of design j gives
    f + i * STEP * df/d(names[j]). All built in one pass: the given points stacked
    (P, codes, 3), each row moved by i * STEP along its own coordinate, and the derived
    points re-derived for all rows at once by engine.design.derive_points (hp20, hp21
    from hp9 and the static camber/toe, then the type's own)."""
    mech, s = design.mechanism, design.settings
    codes = [c for c in design.points_iso if c not in mech.DERIVED_CODES]
    n = len(names)
    block = np.repeat(np.array([design.points_iso[c] for c in codes], complex)[None], n, 0)
    angles = np.repeat(np.array([[s.static_camber_deg, s.static_toe_deg]], complex), n, 0)
    moved = [(j, name.split(".")) for j, name in enumerate(names) if name not in SETTING_PARAMETERS]
    if moved:
        rows, at = zip(*moved)
        cols = [codes.index(code) for code, _ in at]
        axes = [AXES.index(axis) for _, axis in at]
        block[rows, cols] += 1j * STEP * to_iso(np.eye(3), design.frame)[axes]   # the design frame's axes
    settings = [(j, SETTING_PARAMETERS.index(name)) for j, name in enumerate(names) if name in SETTING_PARAMETERS]
    for j, k in settings:
        angles[j, k] += 1j * STEP
    p = {c: block[:, i] for i, c in enumerate(codes)}
    derive_points(p, replace(s, static_camber_deg=angles[:, 0], static_toe_deg=angles[:, 1]), design.side, mech)
    keys, full = list(p), np.stack(list(p.values()), axis=1)          # (P, codes, 3)
    out = [replace(design, points_iso=dict(zip(keys, row))) for row in full]
    for j, k in settings:
        out[j].settings = replace(s, **{SETTING_PARAMETERS[k]: angles[j, k]})
    return out


def _poses(designs, hold, swept, values, what):
    """Solved poses R (m, 3, 3), t (m, 3) of designs at their values of the swept parameter
    (engine.sweeps.solve_poses, stacked design after design); DesignError if one is out of reach."""
    sol = solve_poses(designs, hold, swept, values, exact_tangents=False)   # complex_motion makes the tangents
    if not sol.ok.all():
        stops = [st for pair in sol.stops for st in pair if st]
        reason = stops[0]["reason"] if stops else "no convergence"
        raise DesignError(f"the design cannot reach {what} {sol.s[np.flatnonzero(~sol.ok)[0]]:g} mm ({reason})")
    return sol.R, sol.t


def complex_motion(design, moved, hold, swept, s, R, t, screws=True):
    """The exact first-order motion of the design's solved poses R (K, 3, 3), t (K, 3)
    when the parameters move: moved (P) are its complex-step designs
    (complex_step_designs), s (K, P) the driver value of each (pose, parameter) (complex
    where it depends on a parameter, e.g. a roll travel on the track).

    dq = -J_q^-1 (J_p + dF/ds ds/dp) from Im F / h at the real poses; returns the complex
    poses Rc = (I + i h [dq_w]x) R, tc = t + i h dq_t (K, P, 3, 3), (K, P, 3) and the
    instant screw there (K, P, 6), tau = -J^-1 dF/ds (complex: tau + i h dtau/dp, its
    derivative along that motion), by its first-order expansion dtau = -J_q^-1 (J' tau +
    (dF/ds)'), ' the derivative along (dq, dp). J_q is the design's at each pose, whatever
    the parameter (the step moves it by O(h^2)): one factorisation per pose. The
    derivatives along (dq, dp) are linear in the direction, so they come from the same
    one evaluation of the equations as J_p: the rows of the complex-step designs at the
    real poses give their dp (and ds) part, six rows per pose of the real design stepped
    along each pose unknown give the dq part. screws=False: the screw at pose 0 alone
    (1, P, 6), which must be the design position (travel or rack 0, R = I, t = 0 whatever
    the parameters: no motion there).
    """
    k, n = s.shape
    m = k * n
    lane, s = np.arange(m) % n, s.ravel()
    Rr, tr = np.repeat(R, n, 0), np.repeat(t, n, 0)
    designs = moved
    if screws:   # + rows of the design at each pose stepped along w_x, w_y, w_z, t_x, t_y, t_z
        steps = 1j * STEP * np.eye(6)[np.arange(6 * k) % 6]
        R6 = np.repeat(R, 6, 0)
        Rr = np.concatenate((Rr, R6 + cross(steps[:, None, :3], R6.transpose(0, 2, 1)).transpose(0, 2, 1)))
        tr = np.concatenate((tr, np.repeat(t, 6, 0) + steps[:, 3:]))
        s = np.concatenate((s, np.repeat(s.real[::n], 6)))
        lane, designs = np.concatenate((lane, np.full(6 * k, n))), moved + [design]
    mech = design.mechanism.Mechanism(designs, hold, swept)
    F, J, dFds = mech.evaluate(Rr, tr, s, lane)
    Jq = J.real[:m:n]                                                  # (K, 6, 6)
    columns = lambda x: x.reshape(-1, n, 6).transpose(0, 2, 1)        # noqa: E731  (K, 6, P)
    x = np.linalg.solve(Jq, np.concatenate((columns(F.imag[:m] / STEP), -dFds.real[:m:n, :, None]), axis=2))
    dq = -x[..., :n].transpose(0, 2, 1)                                # (K, P, 6)
    tau0 = x[..., n]                                                   # (K, 6)
    g = (np.einsum("kjab,kb->kja", J.imag[:m].reshape(k, n, 6, 6), tau0) + dFds.imag[:m].reshape(k, n, 6)) / STEP
    if screws:   # along dq: the step rows' derivatives of J tau0 + dF/ds, per unknown (K, 6, 6)
        along = (np.einsum("kdab,kb->kda", J.imag[m:].reshape(k, 6, 6, 6), tau0) + dFds.imag[m:].reshape(k, 6, 6)) / STEP
        g = g + np.einsum("kjd,kda->kja", dq, along)
    else:
        g, tau0, Jq = g[:1], tau0[:1], Jq[:1]
    dtau = np.linalg.solve(Jq, -g.transpose(0, 2, 1)).transpose(0, 2, 1)
    dq, Rr, tr = dq.reshape(-1, 6), Rr[:m], tr[:m]
    Rc = Rr + 1j * STEP * cross(dq[:, None, :3], Rr.transpose(0, 2, 1)).transpose(0, 2, 1)
    tc = tr + 1j * STEP * dq[:, 3:]
    return Rc.reshape(k, n, 3, 3), tc.reshape(k, n, 3), tau0[:, None] + 1j * STEP * dtau


def _split(chars, k, n, poses=None):
    """(values (k,), slopes (k, n)) of complex rows ordered lane = i * n + j (pose i,
    parameter j); poses: the k poses wanted of rows ordered j * K + i instead."""
    rows = np.array(list(chars.values()), complex)
    rows = rows.reshape(len(chars), k, n) if poses is None else rows.reshape(len(chars), n, -1)[:, :, poses].transpose(0, 2, 1)
    values, slopes = rows[:, :, 0].real, rows.imag / STEP
    return dict(zip(chars, values)), dict(zip(chars, slopes))


_MIRROR = np.array([1.0, -1.0, 1.0])
_SCREW_MIRROR = np.array([-1.0, 1.0, -1.0, 1.0, -1.0, 1.0])   # (w, t) of a screw, mirrored in y = 0


def _wheel_rows(wheels, rows, mirror=slice(0)):
    """characteristics.Wheels of the given rows of ``wheels``; the rows ``mirror`` (a slice
    of them) are the mirror image in y = 0 (the wheel of the mirrored design)."""
    out = {f.name: getattr(wheels, f.name) for f in fields(wheels)}
    out = {k: v[rows] if isinstance(v, np.ndarray) else v for k, v in out.items()}
    out["carriers"] = {k: v[rows] for k, v in wheels.carriers.items()}
    out["side"][mirror] *= -1
    for k in ("wc0", "spin0", "contact0"):
        out[k][mirror] *= _MIRROR
    return ch.Wheels(**out)


class TravelMotion:
    """The complex-step motion of a design's wheel at wheel travels, and of its axle in
    roll: one continuation of the design, one complex evaluation of every lane.

    names: the parameters (P); travels (k,) mm, measured where the setting travel_at says
    (as engine.vertical); roll: also the axle at -1, 0, +1 deg of roll (as engine.roll:
    the design and its mirror, the travel (T/2) tan(phi) following the design's
    contact-centre track T). Only the design wheel is solved and differentiated: the
    other wheel of the axle at roll phi is the mirror image of the design wheel at -phi
    (its travel, the design's contact track and every parameter's motion mirrored), and
    the design wheel at roll 0 is its pose at travel 0. moved: the complex-step designs of
    names, if already built. DesignError if a travel is out of reach.
    """

    def __init__(self, design, names, travels, roll=False, moved=None):
        self.travels = np.asarray(travels, float)
        self.n = n = len(names)
        self.side = design.side
        moved = moved or complex_step_designs(design, names)
        hold = travel_hold([design])
        angles = np.array(ROLL_ANGLES_DEG if roll else ())
        z = roll_travel(design, angles)                                   # the right wheel's
        wanted = np.union1d(self.travels, np.r_[z, -z])
        R, t = _poses([design], hold, "travel", [wanted], "wheel travel")
        # the design wheel's poses (K): the travels, then its roll travels that are not one
        # (it is the left wheel, travelling -(T/2) tan(phi), when it is a left wheel)
        own = -design.side
        x, s = list(self.travels), [np.full(n, v, complex) for v in self.travels]
        contact_y = np.array([d.points_iso["hp21"][1] for d in moved])
        moved_z = roll_travel(design, angles[:, None], contact_y)          # (angles, P), complex: T/2 moves
        self.roll_poses = []
        for phi, zi, zj in zip(angles, z, moved_z):
            if phi == 0 and 0.0 in x:
                self.roll_poses.append(x.index(0.0))
                continue
            self.roll_poses.append(len(x))
            x.append(own * zi)
            s.append(own * zj)
        self.K = K = len(x)
        pose = np.searchsorted(wanted, x)
        motion = complex_motion(design, moved, hold, "travel", np.array(s), R[pose], t[pose])
        # row j * K + i: parameter j at pose i (mechanism_points takes the rows design by design)
        self.Rc, self.tc, self.tau = (m.swapaxes(0, 1).reshape(n * K, *m.shape[2:]) for m in motion)
        self.points, self.axis, self.wheels = mechanism_points(moved, [K] * n, self.Rc, self.tc, np.zeros(n * K))

    def parameter_wheels(self):
        """characteristics.Wheels of the complex-step designs, row j: parameter j's."""
        return _wheel_rows(self.wheels, np.arange(self.n) * self.K)

    def _rows(self, poses):
        """Row indices of the given poses, pose after pose (row i * P + j of pose i, parameter j)."""
        return (np.asarray(poses, int)[:, None] + self.K * np.arange(self.n)).ravel()

    def vertical(self):
        """(values {key: (k,)}, slopes {key: (k, P)}) of the vertical characteristics."""
        k = len(self.travels)   # every row (the roll poses' too, cheaper than picking the travels')
        chars = ch.vertical_characteristics(self.wheels, self.points, self.axis, self.tc, self.tau)
        return _split(chars, k, self.n, np.arange(k))

    def roll(self):
        """(values {key: float}, slopes {key: (P,)}) of the roll coefficients (ROLL_GAINS)."""
        k, n = len(ROLL_ANGLES_DEG), self.n
        own, other = self._rows(self.roll_poses), self._rows(self.roll_poses[::-1])   # other at phi: own at -phi
        rows = np.concatenate((own, other) if self.side > 0 else (other, own))            # left, then right
        mirror = slice(k * n, None) if self.side > 0 else slice(0, k * n)                 # the other wheel's
        core = {c: v[rows] for c, v in self.points.items()}
        axis, t, tau = self.axis[rows], self.tc[rows], self.tau[rows]
        for x in (*core.values(), axis, t):
            x[mirror] *= _MIRROR
        tau[mirror] *= _SCREW_MIRROR
        chars = axle_characteristics(_wheel_rows(self.wheels, rows, mirror), core, axis, t, tau, k * n)
        values, slopes = _split(chars, k, n)
        ok, at = [True] * k, [ROLL_ANGLES_DEG.index(x) for x in (-ROLL_GAIN_DEG, 0.0, ROLL_GAIN_DEG)]
        return ({key: float(v) for key, v in roll_coefficients(values, ok, *at).items()},
                roll_coefficients(slopes, ok, *at))


def derivatives(design, names, travels):
    """Vertical characteristics at wheel travels (k,) and their derivatives.

    Returns (values, slopes): values[key] (k,) at the design; slopes[key] (k, P), the
    derivative of that value with respect to each parameter in ``names`` (P), per mm or
    per deg (see the module doc for the method). DesignError if a travel is out of reach.
    """
    return TravelMotion(design, names, travels).vertical()


def steering_derivatives(design, names, mode="ground", moved=None, wheels=None):
    """The steering package at design and its derivatives: (values {key: float}, slopes
    {key: (P,)}) of the rack gain at centre, the steering ratio (with the setting
    rack_travel_per_rev_mm) and, when rack_travel_mm > 0, each lock's inner and outer
    steer angle, turning-circle radius and kerb-to-kerb diameter (STEERING_SUMMARY keys),
    as engine.steering(design, mode) gives them. moved: the complex-step designs of names,
    and wheels their characteristics.Wheels (TravelMotion.parameter_wheels), if already built."""
    check_steered(design)  # a toe link has no steering table
    s = design.settings
    hold, n = STEER_MODES[mode], len(names)
    racks = np.array([0.0, -s.rack_travel_mm, s.rack_travel_mm]) if s.rack_travel_mm > 0 else np.zeros(1)
    R, t = _poses([design], hold, "rack", [racks], "rack travel")
    moved = moved or complex_step_designs(design, names)
    Rc, _, tau = complex_motion(design, moved, hold, "rack", np.repeat(racks[:, None], n, 1), R, t, screws=False)
    if wheels is None:
        wheels = ch.Wheels.of(moved, [1] * n)                    # row j: parameter j
    gain = degrees(ch.heading_rate(wheels.spin0, tau[0, :, :3]))
    out = {"rack_gain_deg_per_mm": gain}
    if s.rack_travel_per_rev_mm is not None:
        out["steering_ratio"] = steering_ratio(gain, s.rack_travel_per_rev_mm)
    if len(racks) > 1 and gain[0].real != 0:
        spin0, side = np.concatenate((wheels.spin0,) * 2), np.concatenate((wheels.side,) * 2)
        axis = np.einsum("nij,nj->ni", Rc[1:].reshape(-1, 3, 3), spin0)
        steer = degrees(ch.steer_rad(side, axis, spin0))
        at = dict(zip(racks[1:], steer.reshape(2, n)))            # the design wheel at -T, +T
        track, base = 2 * design.side * wheels.contact0[:, 1], wheels.wheelbase
        turns = lock_ends(s.rack_travel_mm, gain[0].real)          # both turns at once: rows (turn, parameter)
        own = np.array([at[end] for end in turns.values()])
        mirror = -np.array([at[-end] for end in turns.values()])  # the other wheel: the mirror at -rack
        inner, outer = ch.inner_outer(*((own, mirror) if design.side > 0 else (mirror, own)))
        radius = turning_radius_mm(inner, outer, base)
        kerb = kerb_diameter_mm(radius, base, track, wheels.tyre_width)
        for i, turn in enumerate(turns):
            out.update({f"{turn}_lock_inner_deg": inner[i], f"{turn}_lock_outer_deg": outer[i],
                        f"{turn}_lock_radius_mm": radius[i], f"{turn}_lock_kerb_diameter_mm": kerb[i]})
    return {k: float(v[0].real) for k, v in out.items()}, {k: v.imag / STEP for k, v in out.items()}


def table_keys(design, table):
    """The keys the "design" or "gains" table has for ``design``: its vertical keys
    (engine.vertical_keys) and gains (the % ones whether or not their settings are given)."""
    keys = vertical_keys(design)
    if table == "design":
        return keys
    return ([k for k in GAIN_KEYS if k in keys] + [k for k in ANTI_KEYS if k in keys]
            + list(anti_pct_keys(design)))


def design_and_gains(design, motion):
    """(values, slopes) of the vertical characteristics at design and of the gains from a
    TravelMotion at GAIN_TRAVELS_MM: values = {"design": {key: value}, "gains": {key:
    value}}; slopes the same with (P,) arrays of derivatives."""
    values, slopes = motion.vertical()
    at = {x: i for i, x in enumerate(GAIN_TRAVELS_MM)}
    keys = vertical_keys(design)
    out_values = {"design": {k: values[k][at[0.0]] for k in keys},
                  "gains": gains_of(design, values, at)}
    out_slopes = {"design": {k: slopes[k][at[0.0]] for k in keys},
                  "gains": gains_of(design, slopes, at)}
    return out_values, out_slopes


def gains_of(design, rows, at):
    """The vertical gains (engine.gains.vertical_gains) of per-travel rows {key: (k, ...)}
    (values or derivatives) at the row indices ``at`` {travel: row}; the % anti gains the
    settings do not give are left out."""
    gains = vertical_gains(design, lambda k, x: rows[k][at[x]])
    return {k: v for k, v in gains.items() if v is not None}


def _units_and_labels():
    """{table: {key: (unit, label)}} of every key a table may hold."""
    design = {k: (CHARACTERISTICS[k].unit, CHARACTERISTICS[k].label)
              for k in VERTICAL_KEYS + SPRING_KEYS + REAR_AXLE_KEYS}
    gains = {k: (GAIN_UNITS[k], CHARACTERISTICS[k].label + " gain") for k in GAIN_KEYS}
    gains.update({f"anti_{k}_{kind}": (GAIN_UNITS[f"anti_{k}_{kind}"], f"Anti-{k}" + (" (tan)" if kind == "tan" else ""))
                  for k in ("dive", "lift", "squat") for kind in ("tan", "pct")})
    return {"design": design, "gains": gains,
            "roll": {k: (c.unit, c.label) for k, c in ROLL_GAINS.items()},
            "steering": {k: (c.unit, c.label) for k, c in STEERING_SUMMARY.items()}}


UNITS_AND_LABELS = _units_and_labels()


@record
class ToleranceStack:
    """Root-sum-square spread of every characteristic and gain for given tolerances.

    tolerance: parameter -> +- tolerance (mm, or deg for static camber/toe). spread:
    {table: {key: +- spread}} (tables as SensitivityResult.tables; the value's unit) =
    sqrt(sum_j (d value/d p_j * tol_j)^2), first order, the tolerances independent.
    worst: {table: {key: [(name, contribution, share), ...]}}: the TOP_COUNT largest
    contributions |d/dp_j| * tol_j and their share of the variance (0..1).
    """
    tolerance: dict
    spread: dict
    worst: dict

    @property
    def design(self):
        return self.spread["design"]

    @property
    def gains(self):
        return self.spread["gains"]

    def to_dict(self):
        return {"tolerance": dict(self.tolerance), **{of: dict(v) for of, v in self.spread.items()},
                "worst": {of: {k: [{"coordinate": c, "contribution": x, "share": s} for c, x, s in rows]
                               for k, rows in table.items()} for of, table in self.worst.items()}}


@record
class SensitivityResult:
    """Derivatives of the characteristics at design, the gains, the roll coefficients and
    the steering package, with respect to every parameter of the design.

    coordinates: parameter names (P) - "hp3.x" ... in the design's frame (per mm), then
    static_camber_deg, static_toe_deg (per deg). tables: {"design": vertical
    characteristics at travel 0, "gains": the vertical gains, "roll": engine.roll's
    coefficients, "steering": engine.steering's summary} -> {key: (P,) array of d value /
    d parameter, in the value's unit per mm (or per deg)}. values: the same tables with
    the design's own values. frame: "cevt" | "iso". success / message: as SciPy's
    results; success is False when a table could not be made (the design cannot reach
    +-10 mm of travel, the roll angle, the rack end), the message says which and why. An
    unsteered design (toe link) has an empty steering table.
    """
    coordinates: list
    tables: dict
    values: dict
    frame: str
    success: bool = True
    message: str = "exact derivatives (implicit differentiation, complex step)"

    @property
    def design(self):
        """{key: (P,)} derivatives of the vertical characteristics at design."""
        return self.tables["design"]

    @property
    def gains(self):
        """{key: (P,)} derivatives of the vertical gains."""
        return self.tables["gains"]

    @property
    def roll(self):
        """{key: (P,)} derivatives of the roll coefficients (per degree of roll)."""
        return self.tables["roll"]

    @property
    def steering(self):
        """{key: (P,)} derivatives of the steering package (rack gain, ratio, locks)."""
        return self.tables["steering"]

    @property
    def units(self):
        """{"coordinates": name -> "mm"|"deg", table: key -> unit of its value}: a
        derivative is in its value's unit per its coordinate's unit."""
        out = {"coordinates": {c: coordinate_unit(c) for c in self.coordinates}}
        out.update({of: {k: UNITS_AND_LABELS[of][k][0] for k in table} for of, table in self.tables.items()})
        return out

    @property
    def labels(self):
        """{table: key -> label} (engine.CHARACTERISTICS, ROLL_GAINS, STEERING_SUMMARY)."""
        return {of: {k: UNITS_AND_LABELS[of][k][1] for k in table} for of, table in self.tables.items()}

    def derivative(self, key, coordinate, of="design"):
        """d(key)/d(coordinate): of "design" (value at design), "gain", "roll" or
        "steering"; DesignError naming an unknown key, coordinate or kind (what a
        worksheet function shows)."""
        if of not in TABLE_OF:
            raise DesignError(f"sensitivity: 'of' {of!r} is not design, gain, roll or steering")
        of = TABLE_OF[of]
        if key not in self.tables[of]:
            raise DesignError(f"sensitivity: no {of} key {key!r} (known: {', '.join(self.tables[of])})")
        if coordinate not in self.coordinates:
            raise DesignError(f"sensitivity: {coordinate!r} is not a coordinate of the design "
                              f"(e.g. hp14.z, static_toe_deg)")
        return float(self.tables[of][key][self.coordinates.index(coordinate)])

    def top(self, n=TOP_COUNT):
        """The n strongest levers per column: {table: {key: [name, ...]}}, hardpoint
        coordinates only (per mm), largest |derivative| first; coordinates that do not
        move the value (|d| <= 1e-12 mm^-1 in its unit) are left out."""
        mm = [i for i, c in enumerate(self.coordinates) if coordinate_unit(c) == "mm"]

        def best(col):
            order = sorted((i for i in mm if abs(col[i]) > _NO_LEVER), key=lambda i: -abs(col[i]))
            return [self.coordinates[i] for i in order[:n]]
        return {of: {k: best(v) for k, v in table.items()} for of, table in self.tables.items()}

    def tolerance_stack(self, tolerances=None, n=TOP_COUNT):
        """ToleranceStack for tolerances {name: +- tol} (default DEFAULT_TOLERANCE_MM for
        every hardpoint coordinate, DEFAULT_TOLERANCE_DEG for static camber/toe)."""
        tol = {c: default_tolerance(c) for c in self.coordinates}
        for name, value in (tolerances or {}).items():
            if name not in tol:
                raise DesignError(f"tolerance for {name!r}: not a coordinate of this design "
                                  f"(one of {', '.join(self.coordinates[:3])}, ..., static_toe_deg)")
            x = finite_number(value, f"tolerance for {name}:")
            if x < 0:
                raise DesignError(f"tolerance for {name}: {x:g} must not be negative (give the +- half-width)")
            tol[name] = x
        weights = np.array([tol[c] for c in self.coordinates])
        spread, worst = {}, {}
        for of, table in self.tables.items():
            spread[of], worst[of] = {}, {}
            for key, col in table.items():
                contrib = np.abs(col) * weights
                total = float(np.sqrt((contrib ** 2).sum()))
                spread[of][key] = total
                worst[of][key] = [(self.coordinates[i], float(contrib[i]),
                                   float(contrib[i] ** 2 / total ** 2) if total > 0 else 0.0)
                                  for i in np.argsort(-contrib)[:n]]
        return ToleranceStack(tol, spread, worst)

    def to_dict(self):
        """The JSON of `suskin solve --analysis sensitivity --json`."""
        return {"analysis": "sensitivity", "frame": self.frame, "success": self.success,
                "message": self.message, "coordinates": list(self.coordinates),
                **{of: dict(zip(table, _json_all(table.values()))) for of, table in self.tables.items()},
                "values": self.values, "units": self.units, "labels": self.labels,
                "top": self.top(), "tolerance_stack": self.tolerance_stack().to_dict()}


def sensitivity(design, steer_mode="ground"):
    """engine.SensitivityResult for every parameter of the design (coordinates(design)):
    the vertical characteristics at design and the gains, the roll coefficients, and the
    steering package (steering mode ``steer_mode``, as engine.steering); see the module doc.
    A table the design cannot make (a travel or the rack end out of reach) is left empty
    and success is False, the message says why."""
    check_steer_mode(steer_mode)
    names = coordinates(design)
    moved = complex_step_designs(design, names)
    missing, wheels = [], None
    try:
        try:
            motion = TravelMotion(design, names, GAIN_TRAVELS_MM, roll=True, moved=moved)
        except DesignError as exc:          # the roll travel out of reach: the vertical alone
            motion = TravelMotion(design, names, GAIN_TRAVELS_MM, moved=moved)
            missing.append(f"no roll table: {exc}")
        values, tables = design_and_gains(design, motion)
        wheels = motion.parameter_wheels()
        if not missing:
            values["roll"], tables["roll"] = motion.roll()
    except DesignError as exc:              # +-10 mm out of reach: the design values alone
        at_design, slope = TravelMotion(design, names, [0.0], moved=moved).vertical()
        values = {"design": {k: at_design[k][0] for k in vertical_keys(design)}, "gains": {}}
        tables = {"design": {k: slope[k][0] for k in vertical_keys(design)}, "gains": {}}
        missing = [f"no gains and no roll table: {exc}"]
    try:
        if design.steered:  # a toe-link axle has no steering table, and that is no failure
            values["steering"], tables["steering"] = steering_derivatives(design, names, steer_mode, moved, wheels)
    except DesignError as exc:
        missing.append(f"no steering table: {exc}")
    values = {of: json_scalars(values.get(of, {})) for of in TABLES}
    tables = {of: tables.get(of, {}) for of in TABLES}
    if missing:
        return SensitivityResult(names, tables, values, design.frame, False, "; ".join(missing))
    return SensitivityResult(names, tables, values, design.frame)
