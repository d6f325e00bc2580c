"""Sweeps: vertical (parallel wheel travel), steering (rack travel), and batches of designs.

Vertical: driven by the wheel travel from rebound to bump in `steps` intervals, rack
fixed; the travel is the wheel centre's height change or, with the setting travel_at =
"contact_patch", the tyre contact centre's. Steering: rack from -T to +T in `steps`
intervals, with the tyre contact centre held at ground height (mode "ground", default) or
the ball-joint z held (mode "thesis", as the thesis did), and the steering package
(engine.steering_package) in its characteristics and summary. Each sweep is solved
outward from the design position in both directions (engine.continuation); the gains
come from extra solves at exactly -10 and +10 mm. The helpers here (solve_poses,
mechanism_points, points_in_input_frame, travel_hold, travel_grid) serve the other
analyses too (engine.roll, engine.bump_steer).
"""
import numpy as np

from . import characteristics as ch
from . import steering_package as sp
from .continuation import LaneLimits, solve_targets, tangent
from .errors import DesignError
from .mechanisms.base import arm_point
from .results import ANTI_KEYS, GAIN_KEYS, GAIN_TRAVEL_MM, SweepResult, vertical_keys

STEER_MODES = {"ground": "ground", "thesis": "ball_joint"}
#: the driver (engine.mechanisms.base.HOLDS) for each value of the setting travel_at
TRAVEL_HOLDS = {"wheel_centre": "wheel_centre", "contact_patch": "ground"}


def travel_hold(designs):
    """The held point for wheel travel of ``designs`` (setting travel_at; one for all)."""
    kinds = {d.settings.travel_at for d in designs}
    if len(kinds) > 1:
        raise DesignError("designs with different settings travel_at cannot be solved in one batch")
    return TRAVEL_HOLDS[kinds.pop()]


def travel_grid(settings):
    """The vertical run's wheel travels: rebound..bump in `steps` intervals (mm)."""
    return _grid(settings.rebound_mm, settings.bump_mm, settings.steps)


def _limits(design):
    s = design.settings
    return LaneLimits(s.tolerance, s.max_iterations, s.max_time_s)


class Solved:
    """Poses of designs at their values of the swept parameter, stacked design after design.

    R (m, 3, 3), t (m, 3), s (m,), ok (m,) solved mask, lane (m,) mechanism lane,
    counts (per design), stops: per design (upper lane stop, lower lane stop).
    """

    def __init__(self, mech, values, paths, starts):
        self.mech = mech
        self.counts = [len(v) for v in values]
        self.s = np.concatenate(values)
        m = len(self.s)
        self.R = np.full((m, 3, 3), np.nan)
        self.t = np.full((m, 3), np.nan)
        self.lane = np.repeat(2 * np.arange(len(values)), self.counts)
        offset = 0
        for i, v in enumerate(values):
            rows = slice(offset, offset + len(v))
            R, t = self.R[rows], self.t[rows]
            at_start = v == 0
            R[at_start] = np.eye(3) if starts is None else starts[i][0]
            t[at_start] = 0.0 if starts is None else starts[i][1]
            for path in paths[2 * i:2 * i + 2]:
                if len(path.s):
                    order = np.argsort(path.s)
                    k = np.clip(np.searchsorted(path.s, v, sorter=order), 0, len(path.s) - 1)
                    hit = path.s[order[k]] == v
                    R[hit], t[hit] = path.R[order[k[hit]]], path.t[order[k[hit]]]
            offset += len(v)
        self.ok = np.isfinite(self.t[:, 0])
        self.stops = [(paths[2 * i].stopped, paths[2 * i + 1].stopped) for i in range(len(values))]

    def filled(self):
        """(R, t) with unsolved rows replaced by the design pose (for vectorised maths)."""
        return (np.where(self.ok[:, None, None], self.R, np.eye(3)),
                np.where(self.ok[:, None], self.t, 0.0))

    def split(self, x):
        """Per-design pieces of a stacked array."""
        ends = np.cumsum(self.counts)
        return [x[e - c:e] for c, e in zip(self.counts, ends)]


def solve_poses(designs, hold, swept, values, fixed=None, starts=None):
    """Solve each design at each of its values of the swept parameter (outward from 0).

    values: list of 1-D arrays (per design). fixed: per design (hold_mm, rack_mm).
    starts: per design (R0, t0), the solved pose at s = 0 (default: design position).
    """
    n = len(designs)
    fixed = fixed or [(0.0, 0.0)] * n
    lanes, targets = [], []
    for d, v, f in zip(designs, values, fixed):
        check_steered(d, v if swept == "rack" else f[1])
        lanes += [d, d]
        targets += [np.unique(v[v > 0]), np.unique(v[v < 0])[::-1]]
    mech = mechanism_type(designs).Mechanism(lanes, hold, swept, np.repeat([f[0] for f in fixed], 2),
                                             np.repeat([f[1] for f in fixed], 2))
    start = None
    if starts is not None:
        start = (np.repeat(np.array([s[0] for s in starts]), 2, axis=0),
                 np.repeat(np.array([s[1] for s in starts]), 2, axis=0), np.zeros(2 * n))
    paths = solve_targets(mech, targets, [_limits(d) for d in lanes], start)
    return Solved(mech, values, paths, starts)


def mechanism_type(designs):
    """The one mechanism module of ``designs`` (engine.mechanisms); they must share it."""
    kinds = {d.suspension for d in designs}
    if len(kinds) > 1:
        raise DesignError(f"designs of different suspension types ({', '.join(sorted(kinds))}) "
                          "cannot be solved in one batch")
    return designs[0].mechanism


def _own_codes(mech):
    return {*mech.KNUCKLE_CODES, *mech.CHASSIS_CODES, *mech.CARRIED_CODES, mech.RACK_CODE, "hp21"}


def check_steered(design, rack=None):
    """A design that is not steered (toe link fixed to the body) has no rack travel
    (rack: the travel asked for; None: any)."""
    if not design.steered and (rack is None or np.any(np.asarray(rack, float) != 0)):
        raise DesignError(f"the design is not steered (\"steered\": false: {design.mechanism.RACK_CODE} "
                          "is a toe link fixed to the body): it has no rack travel")


def mechanism_points(designs, counts, R, t, rack):
    """The mechanism's hardpoints (ISO, (m, 3) each) at stacked poses and rack travel (m,).

    Knuckle points move with the knuckle, the rack point with the rack in y, chassis
    points stay; the type's carried points (e.g. a damper's lower end) move with the
    body each design puts them on (the knuckle, or an arm turning about its pivot axis);
    hp21 is the tyre contact centre: the lowest point of the wheel disc.
    """
    mech = mechanism_type(designs)
    rows = lambda c: np.repeat(np.array([d.points_iso[c] for d in designs]), counts, 0)  # noqa: E731
    out = {}
    for code in mech.KNUCKLE_CODES:
        out[code] = np.einsum("nij,nj->ni", R, rows(code)) + t
    for code in mech.CHASSIS_CODES:
        out[code] = rows(code)
    out[mech.RACK_CODE] = rows(mech.RACK_CODE) + np.outer(rack, [0.0, 1.0, 0.0])
    for code in mech.CARRIED_CODES:
        body = np.repeat([d.bodies[code] for d in designs], counts)
        out[code] = np.einsum("nij,nj->ni", R, rows(code)) + t
        for arm, (front, rear, ball) in mech.ARMS.items():
            on = body == arm
            if on.any():
                out[code][on] = arm_point(rows(front)[on], rows(rear)[on], rows(ball)[on], out[ball][on],
                                          rows(code)[on])
    wheels = ch.Wheels.of(designs, counts)
    axis = np.einsum("nij,nj->ni", R, wheels.spin0)
    out["hp21"] = ch.contact_point(wheels.radius, out["hp9"], axis)
    return out, axis, wheels


def other_points(design, R, t, rack):
    """The design's other hardpoints (ISO) by body: knuckle points move with the knuckle,
    "rack" points shift in y, points of the type's other bodies move as its mechanism
    module says (MacPherson: hp36 on the strut axis), chassis points and points of
    unknown body stay where they are."""
    mech = design.mechanism
    own = _own_codes(mech)
    out = {}
    for code, p in design.points_iso.items():
        if code in own:
            continue
        body = design.bodies.get(code)
        if body == "knuckle":
            out[code] = R @ p + t
        elif body == "rack":
            out[code] = p + np.outer(rack, [0.0, 1.0, 0.0])
        elif body in (None, "chassis"):
            out[code] = np.repeat(p[None], len(t), 0)
        else:
            out[code] = mech.move_body_point(design, body, p, R, t)
    return out


def points_in_input_frame(design, core, R, t, rack, keep):
    pts = dict(core)
    pts.update(other_points(design, R, t, rack))
    return {c: design.to_input_frame(p[keep]) for c, p in pts.items()}


def stop_info(key, upper, lower):
    """{"reason", key: last solved value} from a design's two lane stops, or None."""
    names = ("bump", "rebound") if key == "travel_mm" else ("rack +", "rack -")
    reasons = [(side, st) for side, st in zip(names, (upper, lower)) if st]
    if not reasons:
        return None
    text = "; ".join(f"{side}: {st['reason']} (last solved {st['s']:g} mm)" for side, st in reasons)
    return {"reason": text, key: reasons[0][1]["s"]}


def _grid(lo, hi, steps):
    """The sweep grid: ``steps`` equal intervals from lo to hi, plus the design position 0.

    0 is always a row, so every sweep gives its values at design: it is inserted when it
    is not a grid point (then the sweep has steps + 2 rows), and a grid point within
    1e-9 of the range's span from 0 is snapped to exactly 0.
    """
    grid = np.linspace(lo, hi, steps + 1)
    grid[np.abs(grid) <= 1e-9 * max(hi - lo, 1.0)] = 0.0
    if not np.any(grid == 0.0):
        grid = np.insert(grid, np.searchsorted(grid, 0.0), 0.0)
    return grid


def _anti_pct(tan, fraction, s):
    """% anti = tan * the axle's share of the force * wheelbase / CoG height; None if not set."""
    if fraction is None or s.cog_height_mm is None:
        return None
    return tan * fraction * s.wheelbase_mm / s.cog_height_mm * 100.0


def _anti_gains(design, tan):
    """Anti-dive / anti-lift (front axle) and anti-squat (rear axle) at design: tan (the
    characteristics at design: anti_dive_tan, anti_lift_tan, anti_squat_tan) and %.

    Front: % anti-dive on the front braking share, % anti-lift on the front driving share.
    Rear: % anti-squat on the rear driving share 1 - drive_front_fraction; the front-axle
    percentages are None there.
    """
    s = design.settings
    out = {"anti_dive_tan": tan["anti_dive_tan"], "anti_lift_tan": tan["anti_lift_tan"]}
    if design.axle == "rear":
        rear = None if s.drive_front_fraction is None else 1.0 - s.drive_front_fraction
        out.update(anti_dive_pct=None, anti_lift_pct=None, anti_squat_tan=tan["anti_squat_tan"],
                   anti_squat_pct=_anti_pct(tan["anti_squat_tan"], rear, s))
    else:
        out["anti_dive_pct"] = _anti_pct(tan["anti_dive_tan"], s.brake_front_fraction, s)
        out["anti_lift_pct"] = _anti_pct(tan["anti_lift_tan"], s.drive_front_fraction, s)
    return out


def batch_vertical(designs, rack_mm=0.0, travel_mm=None):
    """Vertical sweeps of many designs solved together (vectorised); list of SweepResult.

    Gives the same numbers as vertical() on each design alone. travel_mm: wheel travels
    (mm, any order) to solve instead of each design's rebound..bump grid.
    """
    designs = list(designs)
    if not designs:
        return []
    hold = travel_hold(designs)
    starts = None
    if rack_mm:
        first = solve_poses(designs, hold, "rack", [np.array([rack_mm])] * len(designs))
        if not first.ok.all():
            raise DesignError(f"the rack cannot reach {rack_mm:g} mm at design height")
        starts = list(zip(first.R, first.t))
    grids = [travel_grid(d.settings) if travel_mm is None
             else np.atleast_1d(np.asarray(travel_mm, float)) for d in designs]
    extra = np.array([-GAIN_TRAVEL_MM, 0.0, GAIN_TRAVEL_MM])
    values = [np.r_[g, extra] for g in grids]
    sol = solve_poses(designs, hold, "travel", values, fixed=[(0.0, rack_mm)] * len(designs),
                      starts=starts)
    # every step of every design in one vectorised pass
    R, t = sol.filled()
    tau = tangent(sol.mech, R, t, sol.s, sol.lane)
    residual = sol.mech.residual_mm(R, t, sol.s, sol.lane)
    rack = np.full(len(sol.s), float(rack_mm))
    core, axis, wheels = mechanism_points(designs, sol.counts, R, t, rack)
    chars = ch.vertical_characteristics(wheels, core, axis, t, tau)
    parts = {"R": sol.split(R), "t": sol.split(t), "res": sol.split(residual), "ok": sol.split(sol.ok),
             "rack": sol.split(rack)}
    core_parts = {c: sol.split(p) for c, p in core.items()}
    char_parts = {k: sol.split(v) for k, v in chars.items()}
    results = []
    for i, (d, g) in enumerate(zip(designs, grids)):
        m = len(g)
        ok = parts["ok"][i]
        keep = np.flatnonzero(ok[:m])
        keys = vertical_keys(d)  # a front design batched with rear ones has no anti-squat
        c = {k: v[i] for k, v in char_parts.items() if k in keys}
        lo, mid, hi = m, m + 1, m + 2
        gains = {k: (c[k][hi] - c[k][lo]) / (2 * GAIN_TRAVEL_MM) * 1000.0 if ok[lo] and ok[hi] else None
                 for k in GAIN_KEYS if k in c}
        gains.update(_anti_gains(d, {k: float(c[k][mid]) for k in ANTI_KEYS if k in c}))
        points = points_in_input_frame(d, {k: v[i] for k, v in core_parts.items()}, parts["R"][i],
                                        parts["t"][i], parts["rack"][i], keep)
        results.append(SweepResult("vertical", g[keep], {k: v[keep] for k, v in c.items()}, gains, points,
                                   parts["res"][i][keep], stop_info("travel_mm", *sol.stops[i]), d.frame,
                                   travel_at=d.settings.travel_at))
    return results


def vertical(design, rack_mm=0.0, travel_mm=None):
    """Vertical (parallel wheel travel) sweep of one design; engine.SweepResult.

    Default grid: ``steps`` intervals from rebound to bump, plus travel 0 (the design
    position) when it is not one of them.

    travel_mm: wheel travels (mm, any order) to solve instead of the settings' grid;
    the gains are still the secants between -10 and +10 mm. Travel is measured where
    the setting travel_at says (wheel centre or contact centre height).
    """
    return batch_vertical([design], rack_mm, travel_mm)[0]


def steering(design, mode="ground"):
    """Steering sweep over rack travel -T..+T (``steps`` intervals, plus rack 0); mode
    "ground" (contact centre held at ground height) or "thesis" (ball-joint z held, as
    the thesis did).

    The summary holds the steering package (engine.results.STEERING_SUMMARY): the rack
    gain at centre (exact, from the mechanism's tangent at the design position), the
    overall steering ratio (with rack_travel_per_rev_mm) and the lock values."""
    if mode not in STEER_MODES:
        raise DesignError(f"steering mode {mode!r} is not one of {', '.join(STEER_MODES)}")
    check_steered(design)
    s = design.settings
    rack = _grid(-s.rack_travel_mm, s.rack_travel_mm, s.steps)
    sol = solve_poses([design], STEER_MODES[mode], "rack", [rack])
    ok = sol.ok
    # unsolved rows stay NaN so the mirrored wheel's missing steps show as NaN too
    core, axis, wheels = mechanism_points([design], [len(rack)], sol.R, sol.t, rack)
    chars = ch.steering_characteristics(wheels, core, axis)
    R, t = sol.filled()
    residual = sol.mech.residual_mm(R, t, rack, sol.lane)
    keep = np.flatnonzero(ok)
    chars = {k: v[keep] for k, v in chars.items()}
    summary = sp.summary(rack[keep], chars, s.rack_travel_mm, rack_gain_deg_per_mm(sol.mech, wheels),
                         s.rack_travel_per_rev_mm)
    return SweepResult("steering", rack[keep], chars, {},
                       points_in_input_frame(design, core, sol.R, sol.t, rack, keep), residual[keep],
                       stop_info("rack_mm", *sol.stops[0]), design.frame, mode, summary)


def rack_gain_deg_per_mm(mech, wheels):
    """Mean steer per mm of rack at straight ahead (deg/mm, + steers left), exact.

    mech: a rack-swept mechanism whose lane 0 is the design; the right wheel at rack r is
    the left one mirrored at -r, so both wheels' steer rates at centre equal lane 0's.
    """
    tau = tangent(mech, np.eye(3)[None], np.zeros((1, 3)), np.zeros(1), np.zeros(1, int))
    return float(np.degrees(ch.heading_rate(wheels.spin0[:1], tau[:, :3]))[0])


def sweep(design, travel_mm=0.0, rack_mm=0.0, hold="wheel_centre"):
    """General sweep for scripting and cross-checks: one of travel_mm / rack_mm is a 1-D
    array (swept, solved outward from design), the other a fixed value reached first.

    hold: the held point ("wheel_centre", "ground", "ball_joint"); travel is the held
    point's height change. Returns a SweepResult with the solved points and the pose
    characteristics (camber, toe, track, wc_x, kpi, caster).
    """
    travel = np.atleast_1d(np.asarray(travel_mm, float))
    rack = np.atleast_1d(np.asarray(rack_mm, float))
    if travel.size > 1 and rack.size > 1:
        raise DesignError("sweep: give an array for only one of travel_mm and rack_mm")
    swept_rack = rack.size > 1 or (travel[0] == 0 and rack[0] != 0)
    if swept_rack:
        first = solve_poses([design], hold, "travel", [travel[:1]])
        values, key, racks = rack, "rack_mm", rack
        fixed, swept = (travel[0], 0.0), "rack"
    else:
        first = solve_poses([design], hold, "rack", [rack[:1]])
        values, key, racks = travel, "travel_mm", np.full(travel.size, rack[0])
        fixed, swept = (0.0, rack[0]), "travel"
    if not first.ok[0]:
        raise DesignError(f"sweep: cannot reach the start (travel {travel[0]:g} mm, rack {rack[0]:g} mm)")
    sol = solve_poses([design], hold, swept, [values], fixed=[fixed], starts=[(first.R[0], first.t[0])])
    R, t = sol.filled()
    core, axis, wheels = mechanism_points([design], [len(values)], R, t, racks)
    chars = ch.pose_characteristics(wheels, core, axis)
    residual = sol.mech.residual_mm(R, t, values, sol.lane)
    keep = np.flatnonzero(sol.ok)
    return SweepResult("steering" if swept_rack else "vertical", values[keep],
                       {k: v[keep] for k, v in chars.items()}, {},
                       points_in_input_frame(design, core, R, t, racks, keep), residual[keep],
                       stop_info(key, *sol.stops[0]), design.frame)
