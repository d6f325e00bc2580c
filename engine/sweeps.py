"""Sweeps: vertical (parallel wheel travel), steering (rack travel), and batches of designs.

Vertical: driven by wheel-centre z from rebound to bump in `steps` intervals, rack fixed.
Steering: rack from -T to +T in `steps` intervals, with the tyre contact centre held at
ground height (mode "ground", default) or the ball-joint z held (mode "thesis", as the
thesis did). Each sweep is solved outward from the design position in both directions
(engine.continuation); the gains come from extra solves at exactly -10 and +10 mm.
"""
import numpy as np

from . import characteristics as ch
from .continuation import LaneLimits, solve_targets
from .errors import DesignError
from .results import GAIN_KEYS, GAIN_TRAVEL_MM, SweepResult

STEER_MODES = {"ground": "ground", "thesis": "ball_joint"}


def _limits(design):
    s = design.settings
    return LaneLimits(s.tolerance, s.max_iterations, s.max_time_s)


class _Lanes:
    """How one design's values of the swept parameter map onto its two lanes.

    up / down: the lanes' targets (unique, outward from 0); side (k,): 0 up, 1 down,
    -1 at the start (value 0); index (k,): the value's position in its lane.
    """

    def __init__(self, v):
        self.up = np.unique(v[v > 0])
        below = np.unique(v[v < 0])
        self.down = below[::-1]
        self.side = np.where(v > 0, 0, np.where(v < 0, 1, -1))
        self.index = np.where(v > 0, np.searchsorted(self.up, v),
                              np.where(v < 0, len(below) - 1 - np.searchsorted(below, v), 0))


def _plan(values):
    """_Lanes per design; designs with the same values share one (a batch's common grid)."""
    seen = {}
    return [seen.setdefault(v.tobytes(), _Lanes(v)) if v.size < 100000 else _Lanes(v) for v in values]


class Solved:
    """Poses of designs at their values of the swept parameter, stacked design after design.

    R (m, 3, 3), t (m, 3), s (m,), ok (m,) solved mask, lane (m,) mechanism lane,
    tau (m, 6) tangents d(w, t)/ds, residual (m,) mm (NaN where not solved),
    counts (per design), stops: per design (upper lane stop, lower lane stop).
    """

    def __init__(self, mech, values, paths, starts, plan=None):
        self.mech = mech
        plan = plan or _plan(values)
        n = len(values)
        self.counts = [len(v) for v in values]
        self.offsets = np.r_[0, np.cumsum(self.counts)]
        self.s = np.concatenate(values)
        design = np.repeat(np.arange(n), self.counts)
        side = np.concatenate([p.side for p in plan])
        index = np.concatenate([p.index for p in plan])
        solved = np.array([len(p.s) for p in paths])
        lane_start = np.r_[0, np.cumsum(solved)]
        lane = 2 * design + np.maximum(side, 0)
        at_start = side < 0
        # rows of the solved paths, then one start row per design
        row = np.where(at_start, lane_start[-1] + design, lane_start[lane] + index)
        self.ok = at_start | (index < solved[lane])
        R0 = np.repeat(np.eye(3)[None], n, 0) if starts is None else np.array([st[0] for st in starts])
        t0 = np.zeros((n, 3)) if starts is None else np.array([st[1] for st in starts])
        self._start_tau = np.array([p.start_tau for p in paths[::2]])
        parts = (([p.R for p in paths], R0), ([p.t for p in paths], t0), ([p.tau for p in paths], self._start_tau),
                 ([p.residual for p in paths], np.array([p.start_residual for p in paths[::2]])))
        R, t, tau, residual = (np.concatenate(rows + [first]) for rows, first in parts)
        take = np.where(self.ok, row, 0)
        unsolved = ~self.ok
        self.R, self.t, self.tau, self.residual = R[take], t[take], tau[take], residual[take]
        if unsolved.any():
            for x in (self.R, self.t, self.tau, self.residual):
                x[unsolved] = np.nan
        self.lane = 2 * design
        self._design = design
        self.stops = [(paths[2 * i].stopped, paths[2 * i + 1].stopped) for i in range(n)]

    def filled(self):
        """(R, t) with unsolved rows replaced by the design pose (for vectorised maths)."""
        if self.ok.all():
            return self.R, self.t
        return (np.where(self.ok[:, None, None], self.R, np.eye(3)),
                np.where(self.ok[:, None], self.t, 0.0))

    def filled_tau(self):
        """tau with unsolved rows replaced by their design's start tangent."""
        if self.ok.all():
            return self.tau
        return np.where(self.ok[:, None], self.tau, self._start_tau[self._design])

    def rows(self, i):
        """The stacked rows of design i (a slice)."""
        return slice(self.offsets[i], self.offsets[i + 1])

    def split(self, x):
        """Per-design pieces of a stacked array."""
        return [x[self.offsets[i]:self.offsets[i + 1]] for i in range(len(self.counts))]


def _solve(designs, hold, swept, values, fixed=None, starts=None, exact_tangents=True):
    """Solve each design at each of its values of the swept parameter (outward from 0).

    values: list of 1-D arrays (per design). fixed: per design (hold_mm, rack_mm).
    starts: per design (R0, t0), the solved pose at s = 0 (default: design position).
    exact_tangents: False when the results need no tangents beyond a branch check.
    """
    n = len(designs)
    fixed = fixed or [(0.0, 0.0)] * n
    plan = _plan(values)
    lanes, targets = [], []
    for d, p in zip(designs, plan):
        lanes += [d, d]
        targets += [p.up, p.down]
    mech = mechanism_type(designs).Mechanism(lanes, hold, swept, np.repeat([f[0] for f in fixed], 2),
                                             np.repeat([f[1] for f in fixed], 2))
    start = None
    if starts is not None:
        start = (np.repeat(np.array([s[0] for s in starts]), 2, axis=0),
                 np.repeat(np.array([s[1] for s in starts]), 2, axis=0), np.zeros(2 * n))
    limits = [_limits(d) for d in designs]
    paths = solve_targets(mech, targets, [lim for lim in limits for _ in (0, 1)], start,
                          exact_tangents=exact_tangents)
    return Solved(mech, values, paths, starts, plan)


def mechanism_type(designs):
    """The one mechanism module of ``designs`` (engine.mechanisms); they must share it."""
    kinds = {d.suspension for d in designs}
    if len(kinds) > 1:
        raise DesignError(f"designs of different suspension types ({', '.join(sorted(kinds))}) "
                          "cannot be solved in one batch")
    return designs[0].mechanism


def _own_codes(mech):
    return {*mech.KNUCKLE_CODES, *mech.CHASSIS_CODES, mech.RACK_CODE, "hp21"}


def mechanism_points(designs, counts, R, t, rack):
    """The mechanism's hardpoints (ISO, (m, 3) each) at stacked poses and rack travel (m,).

    Knuckle points move with the knuckle, the rack point with the rack in y, chassis
    points stay; hp21 is the tyre contact centre: the lowest point of the wheel disc.
    Returns (code -> points, outboard spin axes (m, 3), characteristics.Wheels).
    """
    codes, block, axis, wheels = _mechanism_block(designs, counts, R, t, rack)
    return {c: block[:, j] for j, c in enumerate(codes)}, axis, wheels


def _mechanism_block(designs, counts, R, t, rack):
    """mechanism_points as one array: (codes, points (m, len(codes), 3), axis, wheels)."""
    mech = mechanism_type(designs)
    fixed = (*mech.CHASSIS_CODES, mech.RACK_CODE)
    codes = (*mech.KNUCKLE_CODES, *fixed)
    design = np.array([[d.points_iso[c] for c in codes] for d in designs])  # (designs, k, 3)
    rows = design if len(designs) == 1 else np.repeat(design, counts, axis=0)
    m, nk = len(t), len(mech.KNUCKLE_CODES)
    block = np.empty((m, len(codes) + 1, 3))
    block[:, :nk] = rows[:, :nk] @ R.transpose(0, 2, 1) + t[:, None, :]
    block[:, nk:-1] = rows[:, nk:]
    block[:, -2, 1] += rack
    wheels = ch.Wheels.of(designs, counts)
    axis = np.einsum("nij,nj->ni", R, wheels.spin0)
    block[:, -1] = ch.contact_point(wheels.radius, block[:, codes.index("hp9")], axis)
    return (*codes, "hp21"), block, axis, wheels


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


def _points_in_input_frame(design, codes, block, R, t, rack, keep):
    """code -> (k, 3) points in the design's input frame at the kept rows: the mechanism's
    (block, as _mechanism_block gives it) and the design's other points."""
    kept = design.to_input_frame(block[keep])
    pts = {c: kept[:, j] for j, c in enumerate(codes)}
    if len(design.points_iso) > len(codes):
        extra = other_points(design, R[keep], t[keep], rack[keep])
        pts.update({c: design.to_input_frame(p) for c, p in extra.items()})
    return pts


def _stop_info(key, upper, lower):
    names = ("bump", "rebound") if key == "travel_mm" else ("rack +", "rack -")
    reasons = [(side, st) for side, st in zip(names, (upper, lower)) if st]
    if not reasons:
        return None
    text = "; ".join(f"{side}: {st['reason']} (last solved {st['s']:g} mm)" for side, st in reasons)
    return {"reason": text, key: reasons[0][1]["s"]}


def _grid(lo, hi, steps):
    return np.linspace(lo, hi, steps + 1)


def _anti_pct(tan, fraction, s):
    """% anti-dive / anti-lift = tan * front share * wheelbase / CoG height; None if not set."""
    if fraction is None or s.cog_height_mm is None:
        return None
    return tan * fraction * s.wheelbase_mm / s.cog_height_mm * 100.0


def batch_vertical(designs, rack_mm=0.0, travel_mm=None):
    """Vertical sweeps of many designs solved together (vectorised); list of SweepResult.

    Gives the same numbers as vertical() on each design alone. travel_mm: wheel travels
    (mm, any order) to solve instead of each design's rebound..bump grid.
    """
    designs = list(designs)
    if not designs:
        return []
    starts = None
    if rack_mm:
        first = _solve(designs, "wheel_centre", "rack", [np.array([rack_mm])] * len(designs))
        if not first.ok.all():
            raise DesignError(f"the rack cannot reach {rack_mm:g} mm at design height")
        starts = list(zip(first.R, first.t))
    if travel_mm is None:
        grids = [_grid(d.settings.rebound_mm, d.settings.bump_mm, d.settings.steps) for d in designs]
    else:
        grids = [np.atleast_1d(np.asarray(travel_mm, float))] * len(designs)
    extra = np.array([-GAIN_TRAVEL_MM, 0.0, GAIN_TRAVEL_MM])
    values = [np.r_[g, extra] for g in grids]
    sol = _solve(designs, "wheel_centre", "travel", values, fixed=[(0.0, rack_mm)] * len(designs),
                 starts=starts)
    # every step of every design in one vectorised pass
    R, t = sol.filled()
    rack = np.full(len(sol.s), float(rack_mm))
    codes, block, axis, wheels = _mechanism_block(designs, sol.counts, R, t, rack)
    core = {c: block[:, j] for j, c in enumerate(codes)}
    chars = ch.vertical_characteristics(wheels, core, axis, t, sol.filled_tau())
    names = list(chars)
    table = np.stack([chars[k] for k in names])          # (keys, m)
    results = []
    for i, (d, g) in enumerate(zip(designs, grids)):
        rows = sol.rows(i)
        m = len(g)
        ok = sol.ok[rows]
        c = table[:, rows]
        keep = np.flatnonzero(ok[:m]) if not ok.all() else np.arange(m)
        lo, mid, hi = m, m + 1, m + 2
        secant = (c[:, hi] - c[:, lo]) * (1000.0 / (2 * GAIN_TRAVEL_MM))
        gains = {k: float(secant[names.index(k)]) if ok[lo] and ok[hi] else None for k in GAIN_KEYS}
        gains["anti_dive_tan"] = float(c[names.index("anti_dive_tan"), mid])
        gains["anti_lift_tan"] = float(c[names.index("anti_lift_tan"), mid])
        gains["anti_dive_pct"] = _anti_pct(gains["anti_dive_tan"], d.settings.brake_front_fraction, d.settings)
        gains["anti_lift_pct"] = _anti_pct(gains["anti_lift_tan"], d.settings.drive_front_fraction, d.settings)
        kept = c[:, keep]
        points = _points_in_input_frame(d, codes, block[rows], R[rows], t[rows], rack[rows], keep)
        results.append(SweepResult("vertical", g[keep], dict(zip(names, kept)), gains, points,
                                   sol.residual[rows][keep], _stop_info("travel_mm", *sol.stops[i]), d.frame))
    return results


def vertical(design, rack_mm=0.0, travel_mm=None):
    """Vertical (parallel wheel travel) sweep of one design; engine.SweepResult.

    travel_mm: wheel travels (mm, any order) to solve instead of the settings' grid;
    the gains are still the secants between -10 and +10 mm.
    """
    return batch_vertical([design], rack_mm, travel_mm)[0]


def steering(design, mode="ground"):
    """Steering sweep over rack travel -T..+T; mode "ground" (contact centre held at
    ground height) or "thesis" (ball-joint z held, as the thesis did)."""
    if mode not in STEER_MODES:
        raise DesignError(f"steering mode {mode!r} is not one of {', '.join(STEER_MODES)}")
    s = design.settings
    rack = _grid(-s.rack_travel_mm, s.rack_travel_mm, s.steps)
    sol = _solve([design], STEER_MODES[mode], "rack", [rack], exact_tangents=False)
    ok = sol.ok
    # unsolved rows stay NaN so the mirrored wheel's missing steps show as NaN too
    codes, block, axis, wheels = _mechanism_block([design], [len(rack)], sol.R, sol.t, rack)
    chars = ch.steering_characteristics(wheels, {c: block[:, j] for j, c in enumerate(codes)}, axis)
    keep = np.flatnonzero(ok)
    return SweepResult("steering", rack[keep], {k: v[keep] for k, v in chars.items()}, {},
                       _points_in_input_frame(design, codes, block, sol.R, sol.t, rack, keep),
                       sol.residual[keep], _stop_info("rack_mm", *sol.stops[0]), design.frame, mode)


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
        first = _solve([design], hold, "travel", [travel[:1]])
        values, key, racks = rack, "rack_mm", rack
        fixed, swept = (travel[0], 0.0), "rack"
    else:
        first = _solve([design], hold, "rack", [rack[:1]])
        values, key, racks = travel, "travel_mm", np.full(travel.size, rack[0])
        fixed, swept = (0.0, rack[0]), "travel"
    if not first.ok[0]:
        raise DesignError(f"sweep: cannot reach the start (travel {travel[0]:g} mm, rack {rack[0]:g} mm)")
    sol = _solve([design], hold, swept, [values], fixed=[fixed], starts=[(first.R[0], first.t[0])])
    R, t = sol.filled()
    codes, block, axis, wheels = _mechanism_block([design], [len(values)], R, t, racks)
    chars = ch.pose_characteristics(wheels, {c: block[:, j] for j, c in enumerate(codes)}, axis)
    keep = np.flatnonzero(sol.ok)
    return SweepResult("steering" if swept_rack else "vertical", values[keep],
                       {k: v[keep] for k, v in chars.items()}, {},
                       _points_in_input_frame(design, codes, block, R, t, racks, keep), sol.residual[keep],
                       _stop_info(key, *sol.stops[0]), design.frame)
