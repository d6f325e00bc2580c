"""The bump-steer map: toe (and the other pose characteristics) over wheel travel x rack.

A grid of wheel travel (rebound..bump as the vertical run, or given) by rack positions
(setting map_rack_mm, default -T, -T/2, 0, T/2, T with T = rack_travel_mm; + rack
towards the vehicle's left). At each rack position the rack is set first with the wheel
at design height, then the wheel travels with the rack held, its height held where the
setting travel_at says (wheel centre, as Chrono's suspension test rig, or contact
centre). Every rack position is one pair of lanes of one vectorised solve.

Per grid point (engine.results.MAP_KEYS): toe, camber, caster, KPI, the wheel-centre and
contact-centre tracks and the wheel centre's x; arrays are [rack][travel], NaN (JSON
null) where a point did not solve. Per rack position the gains of those keys: the
secant between -10 and +10 mm of wheel travel per m (engine.gains, as the vertical
run's), from two more targets of the same solve.
"""

import numpy as np

from . import characteristics as ch
from .inputs import travels
from .gains import secant_per_m
from .records import record
from .results import GAIN_TRAVEL_MM, MAP_KEYS, Outcome, _json_all
from .settings import check_racks, rack_positions
from .sweeps import mechanism_points, points_in_input_frame, solve_poses, stop_info, travel_grid, travel_hold


@record
class MapResult(Outcome):
    """A solved bump-steer map.

    travel_mm: (nt,) wheel travels (+ bump, at the travel_at point); rack_mm: (nr,) rack
    positions. characteristics: MAP_KEYS -> (nr, nt); gains: MAP_KEYS -> (nr,), the
    secant between -10 and +10 mm per m at each rack position (unit: the key's per m);
    points: code -> (nr, nt, 3) in the input frame; residual_mm: (nr, nt); NaN where a
    point (or a gain's travel) did not solve. stopped: None or
    {"reason" (every rack position that stopped, and why), "rack_mm" (the first of them),
    "travel_mm" (its last solved travel, None when the rack was not reached)}.
    """
    travel_mm: np.ndarray
    rack_mm: np.ndarray
    characteristics: dict
    gains: dict
    points: dict
    residual_mm: np.ndarray
    stopped: dict | None
    frame: str
    travel_at: str
    analysis: str = "map"

    def to_dict(self):
        """The JSON object of `suskin solve --analysis map --json` (2-D lists [rack][travel])."""
        chars, gains, points = list(self.characteristics), list(self.gains), list(self.points)
        values = iter(_json_all([self.travel_mm, self.rack_mm, self.residual_mm, *self.characteristics.values(),
                                 *self.gains.values(), *self.points.values()]))
        out = {"analysis": self.analysis, "frame": self.frame, "travel_at": self.travel_at,
               "travel_mm": next(values), "rack_mm": next(values)}
        residual = next(values)
        out.update(characteristics=dict(zip(chars, values)), gains=dict(zip(gains, values)),
                   points=dict(zip(points, values)), residual_mm=residual)
        out.update(self._outcome())
        return out


def _stop(stops):
    """One stop for the map from (rack, stop dict) pairs."""
    stops = [(r, st) for r, st in stops if st]
    if not stops:
        return None
    return {"reason": "; ".join(f"rack {r:g} mm: {st['reason']}" for r, st in stops),
            "rack_mm": float(stops[0][0]), "travel_mm": stops[0][1]["travel_mm"]}


def bump_steer_map(design, travel_mm=None, rack_mm=None):
    """Bump-steer map of ``design``; MapResult ([rack][travel] arrays).

    travel_mm: wheel travels (mm) instead of the vertical run's grid; rack_mm: rack
    positions (mm) instead of the setting map_rack_mm (each within +-rack_travel_mm). A
    design that is not steered (toe link) has the one rack position 0 by default.
    """
    s = design.settings
    travel = travel_grid(s) if travel_mm is None else travels("travel_mm", travel_mm)
    default = s.map_racks if design.steered else (0.0,)
    racks = np.array(default if rack_mm is None else rack_positions(rack_mm, "rack_mm"))
    check_racks(racks, s.rack_travel_mm, "rack_mm" if rack_mm is not None else "setting map_rack_mm")
    hold = travel_hold([design])
    nr, nt = len(racks), len(travel)
    first = solve_poses([design] * nr, hold, "rack", [np.array([r]) for r in racks])
    reached = np.flatnonzero(first.ok)
    stops = {}
    for i in np.flatnonzero(~first.ok):
        why = first.stops[i][0] or first.stops[i][1]
        stops[i] = {"reason": "the rack does not reach it at design height" + (f": {why['reason']}" if why else ""),
                    "travel_mm": None}
    chars = {k: np.full((nr, nt), np.nan) for k in MAP_KEYS}
    gains = {k: np.full(nr, np.nan) for k in MAP_KEYS}
    residual = np.full((nr, nt), np.nan)
    points = {}
    if reached.size:
        k, n = reached.size, nt + 2          # each rack's travels, then -10 and +10 mm for the gains
        sol = solve_poses([design] * k, hold, "travel", [np.r_[travel, -GAIN_TRAVEL_MM, GAIN_TRAVEL_MM]] * k,
                          fixed=[(0.0, racks[i]) for i in reached], starts=[(first.R[i], first.t[i]) for i in reached])
        R, t = sol.filled()
        rack_rows = np.repeat(racks[reached], n)
        core, axis, wheels = mechanism_points([design] * k, sol.counts, R, t, rack_rows)
        pose = ch.pose_characteristics(wheels, core, axis)
        ok = sol.ok.reshape(k, n)
        residual[reached] = np.where(sol.ok, sol.residual, np.nan).reshape(k, n)[:, :nt]
        for key in MAP_KEYS:
            value = np.where(sol.ok, pose[key], np.nan).reshape(k, n)
            chars[key][reached] = value[:, :nt]
            gains[key][reached] = np.where(ok[:, nt] & ok[:, nt + 1], secant_per_m(value[:, nt], value[:, nt + 1]),
                                           np.nan)
        grid = np.flatnonzero(np.tile(np.arange(n) < nt, k))
        solved = points_in_input_frame(design, core, R, t, rack_rows, grid)
        for code, p in solved.items():
            points[code] = np.full((nr, nt, 3), np.nan)
            points[code][reached] = np.where(sol.ok[grid, None], p, np.nan).reshape(k, nt, 3)
        for j, i in enumerate(reached):
            st = stop_info("travel_mm", *sol.stops[j])
            if st:
                stops[i] = st
    return MapResult(travel, racks, chars, gains, points, residual,
                     _stop([(racks[i], stops.get(i)) for i in range(nr)]), design.frame, s.travel_at)
