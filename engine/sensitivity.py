"""Sensitivity: how each hardpoint coordinate moves every vertical characteristic and gain.

Parameters ("coordinates"): every hardpoint coordinate the design gives, named "hp3.x",
"hp3.y", "hp3.z", ..., in the design's own frame (CEVT or ISO), per mm; and the static
settings ``static_camber_deg`` and ``static_toe_deg``, per deg. Moving a parameter means
the design with that one value changed and everything derived from it re-derived as
load_design does (engine.design.derive_points): hp20 and hp21 follow hp9 and the static
camber/toe, so moving hp9 z moves the ground (the contact centre's height at design) and
the zero of wheel travel with it; the links keep the lengths of the moved design.

Exact derivatives by implicit differentiation through the constraint Jacobian. At each
needed pose q = (R, t) (wheel travel -10, 0, +10 mm, or the travels asked for) the
constraints F(q, p, s) = 0 give dq/dp = -J_q^-1 J_p. The instant screw
tau = -J_q^-1 dF/ds (roll centre, anti-dive/lift, installation ratio) is differentiated
along the exact first-order motion (q + dq, p + dp); so are the characteristics.

J_p and the derivatives along that motion come from the complex-step method (Squire &
Trapp 1998; Martins, Sturdza & Alonso 2003): the derived points, the mechanism's
equations and the characteristics are evaluated at p + i h e_j with h = 1e-30, and
Im f / h = df/dp_j to round-off - there is no subtraction, so no step-size error (the
error is O(h^2) = 1e-60 relative) and no cancellation. A finite difference of evaluate
could not be exact; an analytic J_p would be one more hand derivation per suspension
type. The engine's geometry is complex-step safe for this (engine.rotation.norm and
atan2, complex-preserving dtypes in the mechanisms' evaluate); tests check every
registered mechanism against central differences of full sweeps.

Cost: one continuation of the design to the needed travels, then two evaluations of all
(travel x parameter) lanes at once - no perturbed sweeps.
"""
from dataclasses import dataclass, replace

import numpy as np

from . import characteristics as ch
from .continuation import LaneLimits
from .continuation import solve_targets as continue_lanes
from .design import derive_points, load_design
from .errors import DesignError, finite_number
from .frames import to_iso
from .results import CHARACTERISTICS, GAIN_KEYS, GAIN_TRAVEL_MM, GAIN_UNITS, VERTICAL_KEYS
from .sweeps import mechanism_points

#: the static settings that are parameters too (deg)
SETTING_PARAMETERS = ("static_camber_deg", "static_toe_deg")
AXES = "xyz"
DEFAULT_TOLERANCE_MM = 1.0
DEFAULT_TOLERANCE_DEG = 0.0   # static camber/toe are alignment settings, not jig tolerances
TOP_COUNT = 5
GAIN_TRAVELS_MM = (-GAIN_TRAVEL_MM, 0.0, GAIN_TRAVEL_MM)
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


def complex_step_design(design, name):
    """The design with parameter ``name`` moved by i * STEP (complex points), derived
    points re-derived: evaluating anything of it gives f + i * STEP * df/d(name)."""
    mech = design.mechanism
    p = {c: v + 0j for c, v in design.points_iso.items() if c not in mech.DERIVED_CODES}
    settings = design.settings
    if name in SETTING_PARAMETERS:
        settings = replace(settings, **{name: getattr(settings, name) + 1j * STEP})
    else:
        code, axis = name.split(".")
        step = np.zeros(3)
        step[AXES.index(axis)] = STEP
        p[code] = p[code] + 1j * to_iso(step, design.frame)
    derive_points(p, settings, design.side, mech)
    return replace(design, points_iso=p, settings=settings)


def solve_poses(design, travels):
    """Knuckle poses R (k, 3, 3), t (k, 3) of the design at wheel travels (k,) mm (rack at
    centre), by continuation from the design position; DesignError if one is out of reach."""
    travels = np.asarray(travels, float)
    up, down = np.unique(travels[travels > 0]), np.unique(travels[travels < 0])[::-1]
    s = design.settings
    limits = LaneLimits(s.tolerance, s.max_iterations, s.max_time_s)
    mech = design.mechanism.Mechanism([design, design], "wheel_centre", "travel")
    solved = {0.0: (np.eye(3), np.zeros(3))}
    for wanted, path in zip((up, down), continue_lanes(mech, [up, down], [limits, limits])):
        if len(path.s) < len(wanted):
            reason = path.stopped["reason"] if path.stopped else "no convergence"
            raise DesignError(f"the design cannot reach wheel travel {wanted[len(path.s)]:g} mm ({reason})")
        solved.update({float(x): (R, t) for x, R, t in zip(path.s, path.R, path.t)})
    R = np.array([solved[float(x)][0] for x in travels])
    t = np.array([solved[float(x)][1] for x in travels])
    return R, t


def derivatives(design, names, travels):
    """Vertical characteristics at wheel travels (k,) and their derivatives.

    Returns (values, slopes): values[key] (k,) at the design; slopes[key] (k, P), the
    derivative of that value with respect to each parameter in ``names`` (P), per mm or
    per deg (see the module doc for the method). DesignError if a travel is out of reach.
    """
    travels = np.asarray(travels, float)
    R, t = solve_poses(design, travels)
    k, n = len(travels), len(names)
    lanes = [complex_step_design(design, name) for name in names] * k      # lane i*n + j
    mech = design.mechanism.Mechanism(lanes, "wheel_centre", "travel")
    R, t, s = np.repeat(R, n, 0), np.repeat(t, n, 0), np.repeat(travels, n)
    F, J, _ = mech.evaluate(R, t, s)
    dq = -np.linalg.solve(J.real, F.imag[..., None] / STEP)[..., 0]  # dq/dp = -J_q^-1 J_p
    # the exact first-order motion of the pose: R -> exp(i h [dw]x) R, t -> t + i h dt
    Rc = R + 1j * STEP * np.cross(dq[:, None, :3], R.transpose(0, 2, 1)).transpose(0, 2, 1)
    tc = t + 1j * STEP * dq[:, 3:]
    _, Jc, dFds = mech.evaluate(Rc, tc, s)
    tau = np.linalg.solve(Jc, -dFds[..., None])[..., 0]                # tau and d tau/dp
    points, axis, wheels = mechanism_points(lanes, [1] * len(lanes), Rc, tc, np.zeros(len(lanes)))
    chars = ch.vertical_characteristics(wheels, points, axis, tc, tau)
    values = {key: v.real.reshape(k, n)[:, 0] for key, v in chars.items()}
    slopes = {key: v.imag.reshape(k, n) / STEP for key, v in chars.items()}
    return values, slopes


def anti_pct_factor(settings, fraction_name):
    """% anti per unit tan (front share x wheelbase / CoG height x 100), or None if not set."""
    fraction = getattr(settings, fraction_name)
    if fraction is None or settings.cog_height_mm is None:
        return None
    return fraction * settings.wheelbase_mm / settings.cog_height_mm * 100.0


def gain_rows(design, rows_at):
    """The vertical gains from per-travel rows: rows_at(key, travel) -> array (value or
    derivative). Secants between -10 and +10 mm per metre; anti tangents at design and
    as % where the settings give the CoG height and the front share."""
    out = {k: (rows_at(k, GAIN_TRAVEL_MM) - rows_at(k, -GAIN_TRAVEL_MM)) / (2 * GAIN_TRAVEL_MM) * 1000.0
           for k in GAIN_KEYS}
    for kind, fraction in (("dive", "brake_front_fraction"), ("lift", "drive_front_fraction")):
        out[f"anti_{kind}_tan"] = rows_at(f"anti_{kind}_tan", 0.0)
        factor = anti_pct_factor(design.settings, fraction)
        if factor is not None:
            out[f"anti_{kind}_pct"] = out[f"anti_{kind}_tan"] * factor
    return out


def design_and_gains(design, names):
    """(values, slopes) of the vertical characteristics at design and of the gains:
    values = {"design": {key: float}, "gains": {key: float}}; slopes the same with (P,)
    arrays of derivatives with respect to ``names``."""
    values, slopes = derivatives(design, names, GAIN_TRAVELS_MM)
    at = {x: i for i, x in enumerate(GAIN_TRAVELS_MM)}
    out_values = {"design": {k: _float(values[k][at[0.0]]) for k in VERTICAL_KEYS},
                  "gains": {k: _float(v) for k, v in gain_rows(design, lambda k, x: values[k][at[x]]).items()}}
    out_slopes = {"design": {k: slopes[k][at[0.0]] for k in VERTICAL_KEYS},
                  "gains": gain_rows(design, lambda k, x: slopes[k][at[x]])}
    return out_values, out_slopes


def _float(v):
    """float for JSON; NaN / inf (e.g. a roll centre at infinity) become None."""
    return float(v) if np.isfinite(v) else None


def _floats(a):
    return [_float(v) for v in np.asarray(a, float)]


def _labels():
    design = {k: CHARACTERISTICS[k].label for k in VERTICAL_KEYS}
    gains = {k: CHARACTERISTICS[k].label + " gain" for k in GAIN_KEYS}
    gains.update(anti_dive_tan="Anti-dive (tan)", anti_lift_tan="Anti-lift (tan)",
                 anti_dive_pct="Anti-dive", anti_lift_pct="Anti-lift")
    return {"design": design, "gains": gains}


@dataclass
class ToleranceStack:
    """Root-sum-square spread of every characteristic and gain for given tolerances.

    tolerance: parameter -> +- tolerance (mm, or deg for static camber/toe). design /
    gains: key -> +- spread (the value's unit) = sqrt(sum_j (d value/d p_j * tol_j)^2),
    first order, the tolerances independent. worst: {"design"|"gains": {key: [(name,
    contribution, share), ...]}}: the TOP_COUNT largest contributions |d/dp_j| * tol_j
    and their share of the variance (0..1).
    """
    tolerance: dict
    design: dict
    gains: dict
    worst: dict

    def to_dict(self):
        return {"tolerance": dict(self.tolerance), "design": dict(self.design), "gains": dict(self.gains),
                "worst": {of: {k: [{"coordinate": c, "contribution": x, "share": s} for c, x, s in rows]
                               for k, rows in table.items()} for of, table in self.worst.items()}}


@dataclass
class SensitivityResult:
    """Derivatives of the vertical characteristics at design and of the gains.

    coordinates: parameter names (P) - "hp3.x" ... in the design's frame (per mm), then
    static_camber_deg, static_toe_deg (per deg). design[key] / gains[key]: (P,) arrays,
    d value / d parameter, in the value's unit per mm (or per deg). values: the design's
    own {"design": {key: value}, "gains": {key: value}}. frame: "cevt" | "iso".
    success / message: as SciPy's results; success is False (and gains {}) when the
    design cannot reach +-10 mm of wheel travel, the message says why.
    """
    coordinates: list
    design: dict
    gains: dict
    values: dict
    frame: str
    success: bool = True
    message: str = "exact derivatives (implicit differentiation, complex step)"

    @property
    def units(self):
        """{"coordinates": name -> "mm"|"deg", "design": key -> unit, "gains": key -> unit}:
        a derivative is in its value's unit per its coordinate's unit."""
        return {"coordinates": {c: coordinate_unit(c) for c in self.coordinates},
                "design": {k: CHARACTERISTICS[k].unit for k in self.design},
                "gains": {k: GAIN_UNITS[k] for k in self.gains}}

    def derivative(self, key, coordinate, of="design"):
        """d(key)/d(coordinate): of "design" (value at design) or "gain"; DesignError naming
        an unknown key, coordinate or kind (what a worksheet function shows)."""
        tables = {"design": self.design, "gain": self.gains, "gains": self.gains}
        if of not in tables:
            raise DesignError(f"sensitivity: 'of' {of!r} is not design or gain")
        if key not in tables[of]:
            raise DesignError(f"sensitivity: no {of} key {key!r} (known: {', '.join(tables[of])})")
        if coordinate not in self.coordinates:
            raise DesignError(f"sensitivity: {coordinate!r} is not a coordinate of the design "
                              f"(e.g. hp14.z, static_toe_deg)")
        return float(tables[of][key][self.coordinates.index(coordinate)])

    def top(self, n=TOP_COUNT):
        """The n strongest levers per column: {"design"|"gains": {key: [name, ...]}},
        hardpoint coordinates only (per mm), largest |derivative| first; coordinates
        that do not move the value (|d| <= 1e-12 mm^-1 in its unit) are left out."""
        mm = [i for i, c in enumerate(self.coordinates) if coordinate_unit(c) == "mm"]

        def best(col):
            order = sorted((i for i in mm if abs(col[i]) > _NO_LEVER), key=lambda i: -abs(col[i]))
            return [self.coordinates[i] for i in order[:n]]
        return {"design": {k: best(v) for k, v in self.design.items()},
                "gains": {k: best(v) for k, v in self.gains.items()}}

    def tolerance_stack(self, tolerances=None, n=TOP_COUNT):
        """ToleranceStack for tolerances {name: +- tol} (default DEFAULT_TOLERANCE_MM for
        every hardpoint coordinate, DEFAULT_TOLERANCE_DEG for static camber/toe)."""
        tol = {c: DEFAULT_TOLERANCE_DEG if coordinate_unit(c) == "deg" else DEFAULT_TOLERANCE_MM
               for c in self.coordinates}
        for name, value in (tolerances or {}).items():
            if name not in tol:
                raise DesignError(f"tolerance for {name!r}: not a coordinate of this design "
                                  f"(one of {', '.join(self.coordinates[:3])}, ..., static_toe_deg)")
            x = finite_number(value, f"tolerance for {name}:")
            if x < 0:
                raise DesignError(f"tolerance for {name}: {x:g} must not be negative (give the +- half-width)")
            tol[name] = x
        weights = np.array([tol[c] for c in self.coordinates])

        def stack(table):
            rss, worst = {}, {}
            for key, col in table.items():
                contrib = np.abs(col) * weights
                total = float(np.sqrt((contrib ** 2).sum()))
                order = np.argsort(-contrib)[:n]
                rss[key] = total
                worst[key] = [(self.coordinates[i], float(contrib[i]),
                               float(contrib[i] ** 2 / total ** 2) if total > 0 else 0.0) for i in order]
            return rss, worst
        design, worst_design = stack(self.design)
        gains, worst_gains = stack(self.gains)
        return ToleranceStack(tol, design, gains, {"design": worst_design, "gains": worst_gains})

    def to_dict(self):
        """The JSON of `suskin solve --analysis sensitivity --json`."""
        return {"analysis": "sensitivity", "frame": self.frame, "success": self.success,
                "message": self.message, "coordinates": list(self.coordinates),
                "design": {k: _floats(v) for k, v in self.design.items()},
                "gains": {k: _floats(v) for k, v in self.gains.items()},
                "values": self.values, "units": self.units, "labels": _labels(),
                "top": self.top(), "tolerance_stack": self.tolerance_stack().to_dict()}


def sensitivity(design):
    """engine.SensitivityResult: d(characteristic at design)/d(parameter) and d(gain)/
    d(parameter) for every parameter of the design (coordinates(design)); see the module doc."""
    names = coordinates(design)
    try:
        values, slopes = design_and_gains(design, names)
    except DesignError as exc:  # +-10 mm out of reach: the design values alone, no gains
        at_design, slope = derivatives(design, names, [0.0])
        return SensitivityResult(names, {k: slope[k][0] for k in VERTICAL_KEYS}, {},
                                 {"design": {k: _float(at_design[k][0]) for k in VERTICAL_KEYS}, "gains": {}},
                                 design.frame, False, f"no gains: {exc}")
    return SensitivityResult(names, slopes["design"], slopes["gains"], values, design.frame)
