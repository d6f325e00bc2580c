"""Sweeps: vertical (parallel wheel travel), steering (rack travel), and batches of designs.

Vertical: driven by the wheel travel from rebound to bump in `steps` intervals, rack
fixed; the travel is the wheel centre's height change or, with the setting travel_at =
"contact_patch", the tyre contact centre's. Steering: rack from -T to +T in `steps`
intervals, with the tyre contact centre held at ground height (mode "ground", default) or
the ball-joint z held (mode "thesis", as the thesis did), and the steering package
(engine.steering_package) in its characteristics and summary. Each sweep is solved
outward from the design position in both directions (engine.continuation); the gains
come from extra solves at exactly -10 and +10 mm. The helpers here (solve_poses,
mechanism_points, points_in_input_frame, travel_hold, travel_grid, sweep_grid) serve the other
analyses too (engine.roll, engine.bump_steer).
"""
import numpy as np

from . import characteristics as ch
from . import steering_package as sp
from .continuation import LaneLimits, distinct, solve_targets
from .errors import DesignError, quoted
from .inputs import travels, within
from .mechanisms.base import HOLDS, arm_point
from .gains import vertical_gains
from .results import GAIN_TRAVEL_MM, SweepResult, vertical_keys
from .settings import MAX_RACK_TRAVEL_MM, check_steering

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
    return sweep_grid(settings.rebound_mm, settings.bump_mm, settings.steps)


def _limits(design):
    s = design.settings
    return LaneLimits(s.tolerance, s.max_iterations, s.max_time_s)


class _Lanes:
    """How one design's values of the swept parameter map onto its two lanes.

    up / down: the lanes' targets (unique, outward from 0); side (k,): 0 up, 1 down,
    -1 at the start (value 0); index (k,): the value's position in its lane.
    """

    def __init__(self, v):
        values = distinct(v)                              # ascending
        first_up = int(np.searchsorted(values, 0.0, side="right"))
        below = int(np.searchsorted(values, 0.0))         # how many are < 0
        self.up, self.down = values[first_up:], values[below - 1::-1] if below else values[:0]
        at = np.searchsorted(values, v)                   # each value's place among them
        up, down = v > 0, v < 0
        self.side = np.where(up, 0, np.where(down, 1, -1))
        self.index = np.where(up, at - first_up, np.where(down, below - 1 - at, 0))


def _plan(values):
    """_Lanes per design; designs with the same values share one (a batch's common grid)."""
    seen = {}
    return [seen.setdefault(v.tobytes(), _Lanes(v)) if v.size < 100000 else _Lanes(v) for v in values]


class Solved:
    """Poses of designs at their values of the swept parameter, stacked design after design.

    R (m, 3, 3), t (m, 3), s (m,), ok (m,) solved mask, tau (m, 6) tangents d(w, t)/ds, residual (m,) mm (NaN where not solved), start_tau
    (designs, 6) the tangents at the start poses, counts (per design), stops: per design
    (upper lane stop, lower lane stop).
    """

    def __init__(self, values, paths, starts, plan=None):
        plan = plan or _plan(values)
        n = len(values)
        self.counts = [len(v) for v in values]
        self.offsets = np.concatenate(([0], np.cumsum(self.counts)))
        self.s = np.concatenate(values)
        design = np.repeat(np.arange(n), self.counts)
        side = np.concatenate([p.side for p in plan])
        index = np.concatenate([p.index for p in plan])
        solved = np.array([len(p.s) for p in paths])
        lane_start = np.concatenate(([0], np.cumsum(solved)))
        lane = 2 * design + np.maximum(side, 0)
        at_start = side < 0
        # rows of the solved paths, then one start row per design
        row = np.where(at_start, lane_start[-1] + design, lane_start[lane] + index)
        self.ok = at_start | (index < solved[lane])
        R0 = np.repeat(np.eye(3)[None], n, 0) if starts is None else np.array([st[0] for st in starts])
        t0 = np.zeros((n, 3)) if starts is None else np.array([st[1] for st in starts])
        self.start_tau = np.array([p.start_tau for p in paths[::2]])
        parts = (([p.R for p in paths], R0), ([p.t for p in paths], t0), ([p.tau for p in paths], self.start_tau),
                 ([p.residual for p in paths], np.array([p.start_residual for p in paths[::2]])))
        R, t, tau, residual = (np.concatenate(rows + [first]) for rows, first in parts)
        take = np.where(self.ok, row, 0)
        unsolved = ~self.ok
        self.R, self.t, self.tau, self.residual = (x.take(take, 0) for x in (R, t, tau, residual))
        if unsolved.any():
            for x in (self.R, self.t, self.tau, self.residual):
                x[unsolved] = np.nan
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
        return np.where(self.ok[:, None], self.tau, self.start_tau[self._design])

    def rows(self, i):
        """The stacked rows of design i (a slice)."""
        return slice(self.offsets[i], self.offsets[i + 1])


def solve_poses(designs, hold, swept, values, fixed=None, starts=None, exact_tangents=True):
    """Solve each design at each of its values of the swept parameter (outward from 0).

    values: list of 1-D arrays (per design). fixed: per design (hold_mm, rack_mm).
    starts: per design (R0, t0), the solved pose at s = 0 (default: design position).
    exact_tangents: False when the results need no tangents beyond a branch check.
    """
    n = len(designs)
    fixed = fixed or [(0.0, 0.0)] * n
    plan = _plan(values)
    lanes, targets = [], []
    for d, p, v, f in zip(designs, plan, values, fixed):
        check_steered(d, v if swept == "rack" else f[1])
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
    return Solved(values, paths, starts, plan)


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
    Returns (code -> points, outboard spin axes (m, 3), characteristics.Wheels).
    """
    codes, block, axis, wheels = _mechanism_block(designs, counts, R, t, rack)
    return {c: block[:, j] for j, c in enumerate(codes)}, axis, wheels


def _mechanism_block(designs, counts, R, t, rack):
    """mechanism_points as one array: (codes, points (m, len(codes), 3), axis, wheels)."""
    mech = mechanism_type(designs)
    turned = (*mech.KNUCKLE_CODES, *mech.CARRIED_CODES)
    codes = (*turned, *mech.CHASSIS_CODES, mech.RACK_CODE)
    design = np.array([[d.points_iso[c] for c in codes] for d in designs])  # (designs, k, 3)
    rows = design if len(designs) == 1 else np.repeat(design, counts, axis=0)
    m, nk = len(t), len(turned)
    block = np.empty((m, len(codes) + 1, 3), np.result_type(rows, R, t))  # complex under a complex step
    if len(designs) == 1:   # one design: its knuckle points turned by one 2-D product
        block[:, :nk] = (design[0, :nk] @ R.reshape(3 * m, 3).T).reshape(nk, m, 3).transpose(1, 0, 2) + t[:, None, :]
    else:
        block[:, :nk] = rows[:, :nk] @ R.transpose(0, 2, 1) + t[:, None, :]
    block[:, nk:-1] = rows[:, nk:]
    block[:, -2, 1] += rack
    if mech.CARRIED_CODES:   # those on an arm turn with it instead
        full = np.broadcast_to(rows, (m,) + rows.shape[1:])
        at = {c: j for j, c in enumerate(codes)}
        for code in mech.CARRIED_CODES:
            body = np.repeat([d.bodies[code] for d in designs], counts)
            for arm, (front, rear, ball) in mech.ARMS.items():
                on = body == arm
                if on.any():
                    block[on, at[code]] = arm_point(full[on, at[front]], full[on, at[rear]], full[on, at[ball]],
                                                    block[on, at[ball]], full[on, at[code]])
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


def points_in_input_frame(design, core, R, t, rack, keep):
    """code -> (k, 3) points in the design's input frame at the kept rows: the mechanism's
    (core: code -> (m, 3), ISO) and the design's other points."""
    pts = dict(core)
    pts.update(other_points(design, R, t, rack))
    return {c: design.to_input_frame(p[keep]) for c, p in pts.items()}


def _block_in_input_frame(design, codes, block, R, t, rack, keep):
    """points_in_input_frame from the mechanism's points as one block (_mechanism_block)."""
    kept = design.to_input_frame(block[keep])
    pts = {c: kept[:, j] for j, c in enumerate(codes)}
    if len(design.points_iso) > len(codes):
        extra = other_points(design, R[keep], t[keep], rack[keep])
        pts.update({c: design.to_input_frame(p) for c, p in extra.items()})
    return pts


def stop_info(key, upper, lower):
    """{"reason", key: last solved value} from a design's two lane stops, or None."""
    names = ("bump", "rebound") if key == "travel_mm" else ("rack +", "rack -")
    reasons = [(side, st) for side, st in zip(names, (upper, lower)) if st]
    if not reasons:
        return None
    text = "; ".join(f"{side}: {st['reason']} (last solved {st['s']:g} mm)" for side, st in reasons)
    return {"reason": text, key: reasons[0][1]["s"]}


def sweep_grid(lo, hi, steps):
    """The sweep grid: ``steps`` equal intervals from lo to hi, plus the design position 0.

    0 is always a row, so every sweep gives its values at design: it is inserted when it
    is not a grid point (then the sweep has steps + 2 rows), and a grid point within
    1e-9 of the range's span from 0 is snapped to exactly 0.
    """
    grid = np.arange(steps + 1.0) * ((hi - lo) / steps) + lo   # np.linspace(lo, hi, steps + 1)
    grid[-1] = hi
    grid[np.abs(grid) <= 1e-9 * max(hi - lo, 1.0)] = 0.0
    at = int(np.searchsorted(grid, 0.0))
    if at == grid.size or grid[at] != 0.0:
        grid = np.concatenate((grid[:at], [0.0], grid[at:]))
    return grid


def batch_vertical(designs, rack_mm=0.0, travel_mm=None):
    """Vertical sweeps of many designs solved together (vectorised); list of SweepResult.

    Gives the same numbers as vertical() on each design alone. travel_mm: wheel travels
    (mm, any order) to solve instead of each design's rebound..bump grid.
    """
    designs = list(designs)
    if not designs:
        return []
    rack_mm = within(rack_mm, "rack_mm:", MAX_RACK_TRAVEL_MM)
    hold = travel_hold(designs)
    starts = None
    if rack_mm:
        first = solve_poses(designs, hold, "rack", [np.array([rack_mm])] * len(designs))
        if not first.ok.all():
            raise DesignError(f"the rack cannot reach {rack_mm:g} mm at design height")
        starts = list(zip(first.R, first.t))
    if travel_mm is None:
        grids = [travel_grid(d.settings) for d in designs]
    else:
        grids = [travels("travel_mm", travel_mm)] * len(designs)
    extra = np.array([-GAIN_TRAVEL_MM, 0.0, GAIN_TRAVEL_MM])
    values = [np.concatenate((g, extra)) for g in grids]
    sol = solve_poses(designs, hold, "travel", values, fixed=[(0.0, rack_mm)] * len(designs),
                      starts=starts)
    return _vertical_results(designs, grids, sol, rack_mm, gains=True)


def _vertical_results(designs, grids, sol, rack_mm, gains):
    """SweepResults of vertical solves (sol: Solved, rows design after design; with
    gains, each design's rows end with its solves at -10, 0 and +10 mm)."""
    R, t = sol.filled()
    rack = np.full(len(sol.s), float(rack_mm))
    codes, block, axis, wheels = _mechanism_block(designs, sol.counts, R, t, rack)
    core = {c: block[:, j] for j, c in enumerate(codes)}
    chars = ch.vertical_characteristics(wheels, core, axis, t, sol.filled_tau())
    names = list(chars)
    table = np.array([chars[k] for k in names])          # (keys, m)
    results = []
    for i, (d, g) in enumerate(zip(designs, grids)):
        rows = sol.rows(i)
        m = len(g)
        ok = sol.ok[rows]
        c = table[:, rows]
        keep = slice(0, m) if ok[:m].all() else np.flatnonzero(ok[:m])
        keys = vertical_keys(d)  # a front design batched with rear ones has no anti-squat
        picked = [j for j, k in enumerate(names) if k in keys]
        c = c.take(picked, 0)
        values = _vertical_gains(d, [names[j] for j in picked], c, ok, m) if gains else {}
        points = _block_in_input_frame(d, codes, block[rows], R[rows], t[rows], rack[rows], keep)
        poses = {"R": R[rows][keep], "t": t[rows][keep], "tau": sol.tau[rows][keep], "rack_mm": float(rack_mm)}
        results.append(SweepResult("vertical", g[keep], dict(zip((names[j] for j in picked), c[:, keep])), values, points,
                                   sol.residual[rows][keep], stop_info("travel_mm", *sol.stops[i]), d.frame,
                                   travel_at=d.settings.travel_at, poses=poses))
    return results


def _vertical_gains(d, names, c, ok, m):
    """The value table of one design (engine.gains.vertical_gains): c (keys ``names``,
    rows), rows m, m+1, m+2 at -10, 0 and +10 mm (read as one list)."""
    column = {-GAIN_TRAVEL_MM: 0, 0.0: 1, GAIN_TRAVEL_MM: 2}
    rows = c[:, m:m + 3].tolist()
    at = {k: i for i, k in enumerate(names)}
    return vertical_gains(d, lambda k, x: rows[at[k]][column[x]], secants=bool(ok[m] and ok[m + 2]))


def vertical(design, rack_mm=0.0, travel_mm=None):
    """Vertical (parallel wheel travel) sweep of one design; engine.SweepResult.

    Default grid: ``steps`` intervals from rebound to bump, plus travel 0 (the design
    position) when it is not one of them.

    travel_mm: wheel travels (mm, any order) to solve instead of the settings' grid;
    the gains are still the secants between -10 and +10 mm. Travel is measured where
    the setting travel_at says (wheel centre or contact centre height).
    """
    return batch_vertical([design], rack_mm, travel_mm)[0]


def vertical_near(design, sweep, travel_mm):
    """The vertical solution at wheel travels travel_mm (mm, any order), each solved from
    the nearest solved step of ``sweep`` (a vertical SweepResult of this design): a few
    Newton iterations from a close pose instead of a whole sweep. Same numbers as
    vertical(design, rack_mm, travel_mm); no gains. A travel that cannot be reached
    from its nearest step is left out (stopped says so).
    """
    if getattr(sweep, "analysis", None) != "vertical" or sweep.poses is None:
        raise DesignError("vertical_near needs a vertical sweep result (engine.vertical) to start from")
    x = travels("travel_mm", travel_mm)
    solved = np.asarray(sweep.travel, float)
    if not solved.size:
        raise DesignError("the sweep solved no step to start from")
    near = np.abs(x[:, None] - solved[None, :]).argmin(1)
    poses = sweep.poses
    mech = mechanism_type([design]).Mechanism([design] * len(x), travel_hold([design]), "travel", 0.0,
                                              poses["rack_mm"])
    paths = solve_targets(mech, [x[i:i + 1] for i in range(len(x))], [_limits(design)] * len(x),
                          (poses["R"][near], poses["t"][near], solved[near], poses["tau"][near]))
    out = _vertical_results([design], [x], _OneTargetLanes(x, paths), poses["rack_mm"], gains=False)[0]
    stop = next((p.stopped for p in paths if p.stopped), None)
    if stop is not None:
        out.stopped = {"reason": f"{stop['reason']} (from the step at {stop['s']:g} mm)",
                       "travel_mm": stop["s"]}
    return out


class _OneTargetLanes(Solved):
    """Solved for one design whose every lane holds one target (vertical_near)."""

    def __init__(self, x, paths):
        self.counts = [len(x)]
        self.offsets = np.array([0, len(x)])
        self.s = x
        self.ok = np.array([len(p.s) == 1 for p in paths])
        nan = np.full((1, 6), np.nan)
        pick = lambda attr, blank: np.concatenate([getattr(p, attr) if len(p.s) else blank  # noqa: E731
                                                   for p in paths])
        self.R = pick("R", np.full((1, 3, 3), np.nan))
        self.t = pick("t", nan[:, :3])
        self.tau = pick("tau", nan)
        self.residual = pick("residual", nan[:, 0])
        self._design = np.zeros(len(x), int)
        self.start_tau = np.array([p.start_tau for p in paths[:1]])
        self.stops = [(None, None)]


def steering(design, mode="ground", rack_travel_mm=None, steps=None):
    """Steering sweep over rack travel -T..+T (``steps`` intervals, plus rack 0); mode
    "ground" (contact centre held at ground height) or "thesis" (ball-joint z held, as
    the thesis did).

    rack_travel_mm, steps: the range T (mm) and its intervals instead of the settings
    rack_travel_mm / steps (DesignError when out of range, as for the settings); the
    lock values are then those at +-T.
    The summary holds the steering package (engine.results.STEERING_SUMMARY): the rack
    gain at centre (exact, from the mechanism's tangent at the design position), the
    overall steering ratio (with rack_travel_per_rev_mm) and the lock values."""
    check_steer_mode(mode)
    check_steered(design)
    s = design.settings
    travel, n = check_steering(s.rack_travel_mm if rack_travel_mm is None else rack_travel_mm,
                               s.steps if steps is None else steps)
    rack = sweep_grid(-travel, travel, n)
    sol = solve_poses([design], STEER_MODES[mode], "rack", [rack], exact_tangents=False)
    ok = sol.ok
    # unsolved rows stay NaN so the mirrored wheel's missing steps show as NaN too
    codes, block, axis, wheels = _mechanism_block([design], [len(rack)], sol.R, sol.t, rack)
    chars = ch.steering_characteristics(wheels, {c: block[:, j] for j, c in enumerate(codes)}, axis)
    if ok.all():
        keep = slice(None)
    else:
        keep = np.flatnonzero(ok)
        chars = {k: v[keep] for k, v in chars.items()}
    summary = sp.summary(rack[keep], chars, travel,
                         rack_gain_deg_per_mm(wheels, sol.start_tau[:1]), s.rack_travel_per_rev_mm)
    return SweepResult("steering", rack[keep], chars, {},
                       _block_in_input_frame(design, codes, block, sol.R, sol.t, rack, keep),
                       sol.residual[keep], stop_info("rack_mm", *sol.stops[0]), design.frame, mode, summary)


def check_steer_mode(mode):
    """DesignError unless ``mode`` is one of STEER_MODES (the steering run's constraint)."""
    if not isinstance(mode, str) or mode not in STEER_MODES:
        raise DesignError(f"steering mode {quoted(mode)} is not one of {', '.join(STEER_MODES)}")


def rack_gain_deg_per_mm(wheels, tau):
    """Mean steer per mm of rack at straight ahead (deg/mm, + steers left), exact.

    tau: the design's tangent d(w, t)/d rack (1, 6) at the design position (the rack
    sweep's start tangent); the right wheel at rack r is the left one mirrored at -r, so
    both wheels' steer rates at centre equal the design wheel's.
    """
    return float(np.degrees(ch.heading_rate(wheels.spin0[:1], tau[:, :3]))[0])


def sweep(design, travel_mm=0.0, rack_mm=0.0, hold="wheel_centre"):
    """General sweep for scripting and cross-checks: one of travel_mm / rack_mm is a 1-D
    array (swept, solved outward from design), the other a fixed value reached first.

    hold: the held point ("wheel_centre", "ground", "ball_joint"); travel is the held
    point's height change. Returns a SweepResult with the solved points and the pose
    characteristics (camber, toe, track, wc_x, kpi, caster).
    """
    if hold not in HOLDS:
        raise DesignError(f"sweep: hold {quoted(hold)} is not one of {', '.join(HOLDS)}")
    travel = travels("travel_mm", travel_mm)
    rack = travels("rack_mm", rack_mm, MAX_RACK_TRAVEL_MM)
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
    codes, block, axis, wheels = _mechanism_block([design], [len(values)], R, t, racks)
    chars = ch.pose_characteristics(wheels, {c: block[:, j] for j, c in enumerate(codes)}, axis)
    keep = np.flatnonzero(sol.ok)
    return SweepResult("steering" if swept_rack else "vertical", values[keep],
                       {k: v[keep] for k, v in chars.items()}, {},
                       _block_in_input_frame(design, codes, block, R, t, racks, keep), sol.residual[keep],
                       stop_info(key, *sol.stops[0]), design.frame)
