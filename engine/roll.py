"""Roll: opposite wheel travel of both wheels of the axle, on a fixed-body rig.

The axle is the design wheel and its mirror image in y = 0, each solved as a mechanism
of its own (the right wheel is not copied from the left, so mirror symmetry is a check).
Roll angle phi (deg; ISO 8855: + = the body's left side up relative to the ground) runs
from -roll_deg to +roll_deg in roll_steps intervals; 0 is always a step. With T the
design track between the tyre contact centres, the left wheel travels -(T/2) tan(phi)
relative to the body and the right wheel +(T/2) tan(phi), measured where the setting
travel_at says (wheel-centre or contact-centre height); the rack stays at 0.

Per step (keys and units: engine.results.ROLL_KEYS, CHARACTERISTICS): camber of each
wheel to the body and to the ground (the roll-only plane through both contact centres),
toe, the mean steer angle, the wheel-centre and contact-centre tracks, each wheel
centre's x, and the roll centre (engine.characteristics.axle_roll_centre: each side's
line through its contact centre perpendicular to that point's front-view velocity, the
two intersected) as its height above the line through both contact centres (rch_mm) and
its body y (rc_y_mm, + left).

Coefficients at design, per degree of roll (engine.results.ROLL_GAINS): secants
between -1 and +1 deg (ROLL_GAIN_DEG); for the quantities a symmetric axle keeps even in
phi (rch_mm, track_mm, track_ground_mm) the change from 0 to +1 deg instead (the same
towards -1 deg). roll_steer_pct = mean steer change / roll angle x 100 (ADAMS/Car's roll
steer; negative = the axle steers against the direction of the turn that rolls the body
that way, i.e. roll understeer on a front axle).
"""

import numpy as np

from . import characteristics as ch
from .records import record
from .results import ROLL_EVEN_KEYS, ROLL_GAIN_DEG, ROLL_KEYS, Outcome, _json_all, json_scalars
from .rotation import degrees
from .settings import check_roll
from .sweeps import mechanism_points, points_in_input_frame, solve_poses, sweep_grid, travel_hold

SIDES = ("left", "right")


@record
class RollResult(Outcome):
    """A solved roll run (both wheels).

    roll_deg: (n,) roll angles. travel_mm: "left"/"right" -> (n,) wheel travel relative to
    the body at the travel_at point, + bump. characteristics: ROLL_KEYS -> (n,). gains:
    coefficients at design per degree (ROLL_GAIN_UNITS), None where a gain step did not
    solve. points: "left"/"right" -> code -> (n, 3), input frame. residual_mm: (n,), the
    larger of the two wheels' constraint residuals. stopped: None or {"reason", "roll_deg"
    (last roll angle solved for both wheels on the side that stopped)}.
    """
    roll_deg: np.ndarray
    travel_mm: dict
    characteristics: dict
    gains: dict
    points: dict
    residual_mm: np.ndarray
    stopped: dict | None
    frame: str
    travel_at: str
    analysis: str = "roll"

    def to_dict(self):
        """The JSON object of `suskin solve --analysis roll --json`."""
        sides = [(side, list(pts)) for side, pts in self.points.items()]
        values = iter(_json_all([self.roll_deg, self.travel_mm["left"], self.travel_mm["right"], self.residual_mm,
                                 *self.characteristics.values(),
                                 *(p for pts in self.points.values() for p in pts.values())]))
        out = {"analysis": self.analysis, "frame": self.frame, "travel_at": self.travel_at,
               "roll_deg": next(values), "travel_left_mm": next(values), "travel_right_mm": next(values)}
        residual = next(values)
        out.update(characteristics=dict(zip(self.characteristics, values)), gains=json_scalars(self.gains),
                   points={side: dict(zip(codes, values)) for side, codes in sides}, residual_mm=residual)
        out.update(self._outcome())
        return out


def roll_travel(design, roll_deg, contact_y=None):
    """The right wheel's travel relative to the body (mm, + bump) at roll angles ``roll_deg``
    (deg): (T/2) tan(phi), T/2 the design contact centre's distance from the centre
    plane; the left wheel travels minus that. Complex-step safe (T moves with the design).
    contact_y: the contact centre's y (ISO, mm) instead of the design's, e.g. an array of
    those of designs on the same side (broadcast against roll_deg)."""
    y = design.points_iso["hp21"][1] if contact_y is None else contact_y
    return design.side * y * np.tan(np.radians(roll_deg))


def axle(design):
    """(left wheel, right wheel): the design and its mirror image in y = 0."""
    return (design, design.mirrored()) if design.side > 0 else (design.mirrored(), design)


def axle_characteristics(wheels, core, axis, t, tau, m):
    """Roll characteristics (ROLL_KEYS -> (m,)) of left rows [:m] and right rows [m:]."""
    c = core["hp21"]
    v = ch.point_velocity(t, tau, c)
    out = ch.axle_roll_centre(c[:m], v[:m], c[m:], v[m:])
    camber, toe = ch.wheel_angles(wheels.side, axis)      # (the kingpin is not needed here)
    normal = ch.ground_normal(c[:m], c[m:])
    to_ground = ch.camber_to_ground(axis, np.concatenate([normal, normal]))
    steer = degrees(ch.steer_rad(wheels.side, axis, wheels.spin0))
    wc = core["hp9"]
    wc_x = wc[:, 0] - wheels.wc0[:, 0]
    for i, side in enumerate(SIDES):
        rows = slice(i * m, (i + 1) * m)
        out[f"camber_{side}_deg"] = camber[rows]
        out[f"camber_ground_{side}_deg"] = to_ground[rows]
        out[f"toe_{side}_deg"] = toe[rows]
        out[f"wc_x_{side}_mm"] = wc_x[rows]
    out["steer_mean_deg"] = (steer[:m] + steer[m:]) / 2
    out["track_mm"] = wc[:m, 1] - wc[m:, 1]
    out["track_ground_mm"] = c[:m, 1] - c[m:, 1]
    return {k: out[k] for k in ROLL_KEYS}


def roll_coefficients(c, ok, lo, mid, hi):
    """The roll coefficients (ROLL_GAINS) from characteristics c at rows lo, mid, hi (roll
    -1, 0, +1 deg); None where a needed row is not ok. Rows may be arrays (derivatives)."""
    gains = {}
    for k in ROLL_KEYS:
        if k in ROLL_EVEN_KEYS:
            gains[k] = (c[k][hi] - c[k][mid]) / ROLL_GAIN_DEG if ok[hi] else None
        else:
            gains[k] = (c[k][hi] - c[k][lo]) / (2 * ROLL_GAIN_DEG) if ok[hi] and ok[lo] else None
    steer = gains["steer_mean_deg"]
    gains["roll_steer_pct"] = None if steer is None else steer * 100.0
    return gains


def _stop_info(stops, phis, keep):
    """Why and where the roll run stopped: lanes (upper = + travel, lower = - travel)."""
    (left_up, left_down), (right_up, right_down) = stops
    reasons = [(direction, side, st) for direction, side, st in
               (("roll +", "left", left_down), ("roll +", "right", right_up),
                ("roll -", "left", left_up), ("roll -", "right", right_down)) if st]
    if not reasons:
        return None
    text = "; ".join(f"{d}: {side} wheel: {st['reason']} (last solved travel {st['s']:g} mm)"
                     for d, side, st in reasons)
    solved = phis[keep]
    last = solved.max() if reasons[0][0] == "roll +" else solved.min()
    return {"reason": text, "roll_deg": float(last)}


def roll(design, roll_deg=None, steps=None):
    """Roll run of the axle of ``design`` (the design wheel and its mirror); RollResult.

    roll_deg, steps: the range +-roll_deg (deg) and its intervals instead of the settings
    roll_deg / roll_steps (DesignError when out of range, as for the settings).
    """
    s = design.settings
    phi_max, n = check_roll(s.roll_deg if roll_deg is None else roll_deg,
                            s.roll_steps if steps is None else steps)
    grid = sweep_grid(-phi_max, phi_max, n)
    m = len(grid)
    phis = np.r_[grid, -ROLL_GAIN_DEG, ROLL_GAIN_DEG]
    z = roll_travel(design, phis)
    pair = axle(design)
    sol = solve_poses(list(pair), travel_hold([design]), "travel", [-z, z])
    R, t = sol.filled()
    count = len(phis)
    core, axis, wheels = mechanism_points(list(pair), sol.counts, R, t, np.zeros(2 * count))
    chars = axle_characteristics(wheels, core, axis, t, sol.filled_tau(), count)
    residual = sol.residual
    ok = sol.ok[:count] & sol.ok[count:]
    gains = roll_coefficients(chars, ok, m, int(np.flatnonzero(grid == 0)[0]), m + 1)
    keep = np.flatnonzero(ok[:m])
    points = {}
    for i, (side, d) in enumerate(zip(SIDES, pair)):
        rows = slice(i * count, (i + 1) * count)
        points[side] = points_in_input_frame(d, {c: p[rows] for c, p in core.items()}, R[rows], t[rows],
                                             np.zeros(count), keep)
    return RollResult(grid[keep], {"left": -z[keep], "right": z[keep]},
                      {k: v[keep] for k, v in chars.items()}, gains, points,
                      np.maximum(residual[:count], residual[count:])[keep],
                      _stop_info(sol.stops, grid, keep), design.frame, s.travel_at)
