"""Target solving (inverse design): which free coordinates to move, and by how much.

    res = engine.solve_targets(design, targets, free, options=None)

targets: a list of tables
  {"key": "toe_deg", "of": "gain", "value": 0.0}                     the +-10 mm gain
  {"key": "rch_mm", "of": "design", "value": 80.0, "weight": 2.0}    value at design (travel 0)
  {"key": "toe_deg", "of": "curve", "travel_mm": [-50, 0, 50], "value": [0, 0, 0]}
  {"key": "roll_steer_pct", "of": "roll", "value": -5.0}             a roll coefficient
  {"key": "left_lock_radius_mm", "of": "steering", "value": 5200}    the steering package
with optional "weight" (default 1) and "tolerance" (default 1e-3, in the target's unit:
the target counts as met within it). Keys: engine.VERTICAL_KEYS for "design" and
"curve", the keys of engine.GAIN_UNITS for "gain", of engine.ROLL_GAINS for "roll"
(engine.roll's coefficients per degree), and rack_gain_deg_per_mm, steering_ratio and
the lock values {left,right}_lock_{inner_deg,outer_deg,radius_mm,kerb_diameter_mm} for
"steering" (engine.steering's summary, mode "ground").
free: {"hp14.z": [-20, 20], ...}: parameters of engine.sensitivity.coordinates(design)
(design frame, mm; static_camber_deg / static_toe_deg in deg) with bounds as offsets
from today's value. Nothing else moves.
options: {"starts": 3, "max_evaluations": 100, "seed": 0}.

Weighted least squares with bounds: residual weight * (achieved - value) per target (one
per curve point), in the target's own unit - the weights say how much 1 deg is worth
against 1 mm. scipy.optimize.least_squares (trust-region reflective) with the exact
Jacobian of engine.sensitivity; the first start is today's design, then the box centre,
then random points in the box (seeded); it stops at the first start that meets every
target, else keeps the lowest cost. A trial design that is invalid or cannot reach a
target's travel is refused (its residual is made huge, so the step is rejected). The
whole solve stops after the design's max_time_s (setting) with the best design so far.
"""
import time
from types import SimpleNamespace

import numpy as np

from .design import read_json
from .errors import DesignError, finite_number
from .inputs import travels
from .gains import ANTI_PCT, GAIN_TRAVELS_MM, anti_pct_factor
from .records import record
from .sensitivity import (STEERING_TABLE_KEYS, TABLE_OF, UNITS_AND_LABELS, TravelMotion, check_coordinate,
                          complex_step_designs, gains_of, moved_design, steering_derivatives, table_keys)

KINDS = ("design", "gain", "curve", "roll", "steering")
#: the SensitivityResult table of each kind of target (a curve's values are design values)
_TABLE = {**TABLE_OF, "curve": "design"}
TARGET_FIELDS = ("key", "of", "value", "weight", "tolerance", "travel_mm")
OPTIONS = {"starts": 3, "max_evaluations": 100, "seed": 0}
DEFAULT_TOLERANCE = 1e-3
MAX_TARGET_COUNT = 100           # targets of one problem
MAX_CURVE_POINTS = 101           # travels of one curve target
MAX_CURVE_TRAVEL_MM = 500.0      # |travel| of a curve target's point
_NO_LEVER = 1e-10           # |d value / d coordinate| below this: no lever at all


@record
class Target:
    """One parsed target: values (n,) wanted at travels (n,) (curve) or n = 1."""
    index: int
    key: str
    of: str
    value: np.ndarray
    weight: float
    tolerance: float
    travel: np.ndarray | None

    @property
    def unit(self):
        return UNITS_AND_LABELS[_TABLE[self.of]][self.key][0]

    @property
    def label(self):
        return f"target {self.index + 1} ({self.key}, {self.of})"


def _number_list(value, what):
    if not isinstance(value, (list, tuple)) or not value:
        raise DesignError(f"{what} must be a non-empty list of numbers")
    return np.array([finite_number(v, f"{what}:") for v in value])


def _parse_target(design, i, raw):
    where = f"target {i + 1}"
    if not isinstance(raw, dict):
        raise DesignError(f"{where}: expected a table with key, of and value, got {raw!r}")
    unknown = [f for f in raw if f not in TARGET_FIELDS]
    if unknown:
        raise DesignError(f"{where}: unknown field {unknown[0]!r} (known: {', '.join(TARGET_FIELDS)})")
    of = raw.get("of")
    if of not in KINDS:
        raise DesignError(f"{where}: 'of' {of!r} is not one of {', '.join(KINDS)}")
    key = raw.get("key")
    keys = STEERING_TABLE_KEYS if of == "steering" else UNITS_AND_LABELS[_TABLE[of]]
    if key not in keys:
        raise DesignError(f"{where}: unknown {of} key {key!r} (known: {', '.join(keys)})")
    if of in ("design", "curve", "gain") and key not in table_keys(design, _TABLE[of]):
        raise DesignError(f"{where}: a {design.axle} {design.suspension} design has no {of} {key!r} "
                          f"(it has: {', '.join(table_keys(design, _TABLE[of]))})")
    if of == "gain" and key in ANTI_PCT and anti_pct_factor(design.settings, key) is None:
        raise DesignError(f"{where}: gain {key} needs the settings cog_height_mm and {ANTI_PCT[key][1]}")
    if key == "steering_ratio" and design.settings.rack_travel_per_rev_mm is None:
        raise DesignError(f"{where}: steering_ratio needs the setting rack_travel_per_rev_mm")
    if "_lock_" in key and design.settings.rack_travel_mm <= 0:
        raise DesignError(f"{where}: {key} needs a rack travel (setting rack_travel_mm > 0)")
    if "value" not in raw:
        raise DesignError(f"{where}: no 'value'")
    weight = finite_number(raw.get("weight", 1.0), f"{where}: weight")
    tolerance = finite_number(raw.get("tolerance", DEFAULT_TOLERANCE), f"{where}: tolerance")
    if weight <= 0:
        raise DesignError(f"{where}: weight {weight:g} must be greater than 0")
    if tolerance <= 0:
        raise DesignError(f"{where}: tolerance {tolerance:g} must be greater than 0")
    travel = None
    if of == "curve":
        travel = travels(f"{where}: travel_mm", raw.get("travel_mm"), MAX_CURVE_TRAVEL_MM, MAX_CURVE_POINTS)
        value = _number_list(raw["value"], f"{where}: value")
        if len(travel) != len(value):
            raise DesignError(f"{where}: travel_mm has {len(travel)} points but value has {len(value)}")
        if len(np.unique(travel)) != len(travel):
            raise DesignError(f"{where}: travel_mm repeats a travel")
    else:
        if "travel_mm" in raw:
            raise DesignError(f"{where}: travel_mm is for 'curve' targets only")
        value = np.array([finite_number(raw["value"], f"{where}: value")])
    return Target(i, key, of, value, weight, tolerance, travel)


def parse_targets(design, targets):
    """Checked Target list; DesignError naming the target and field at fault."""
    if not isinstance(targets, (list, tuple)) or not targets:
        raise DesignError("targets must be a non-empty list of tables")
    if len(targets) > MAX_TARGET_COUNT:
        raise DesignError(f"{len(targets)} targets, at most {MAX_TARGET_COUNT}")
    return [_parse_target(design, i, t) for i, t in enumerate(targets)]


def parse_free(design, free):
    """(names, lower, upper) of the free coordinates; DesignError naming the one at fault."""
    if not isinstance(free, dict) or not free:
        raise DesignError("no free coordinate: give free as {\"hp14.z\": [-20, 20], ...}")
    names, lower, upper = [], [], []
    for name, bounds in free.items():
        check_coordinate(design, name, "free coordinate")
        if not isinstance(bounds, (list, tuple)) or len(bounds) != 2:
            raise DesignError(f"free coordinate {name}: bounds must be [lower, upper] offsets, got {bounds!r}")
        lo, hi = (finite_number(b, f"free coordinate {name}: bound") for b in bounds)
        if lo > hi:
            raise DesignError(f"free coordinate {name}: lower bound {lo:g} is above the upper bound {hi:g}")
        if lo == hi:
            raise DesignError(f"free coordinate {name}: lower and upper bound are both {lo:g}: nothing to move")
        names.append(name)
        lower.append(lo)
        upper.append(hi)
    return names, np.array(lower), np.array(upper)


def parse_options(options):
    """Solver options with defaults (OPTIONS); DesignError for an unknown or bad one."""
    out = dict(OPTIONS)
    for name, value in (options or {}).items():
        if name not in OPTIONS:
            raise DesignError(f"option {name!r} is not one of {', '.join(OPTIONS)}")
        x = finite_number(value, f"option {name}:")
        if x != int(x) or x < (0 if name == "seed" else 1):
            raise DesignError(f"option {name}: {value!r} must be a whole number"
                              + ("" if name == "seed" else " of at least 1"))
        out[name] = int(x)
    if out["starts"] > 20 or out["max_evaluations"] > 10000:
        raise DesignError("options: at most 20 starts and 10000 evaluations")
    return out


def read_problem(source):
    """(targets, free, options) from a targets-JSON path or dict
    {"targets": [...], "free": {...}, "options": {...} (optional)}; DesignError if unreadable."""
    raw = read_json(source, "targets")
    if not isinstance(raw, dict):
        raise DesignError("a targets file must be a table with 'targets' and 'free'")
    unknown = [k for k in raw if k not in ("targets", "free", "options", "description")]
    if unknown:
        raise DesignError(f"targets file: unknown entry {unknown[0]!r} (known: targets, free, options)")
    return raw.get("targets"), raw.get("free"), raw.get("options")


def _travels(targets):
    """The wheel travels the design, gain and curve targets need (sorted, mm)."""
    need = {0.0} if any(t.of == "design" for t in targets) else set()
    if any(t.of == "gain" for t in targets):
        need.update(GAIN_TRAVELS_MM)
    for t in targets:
        if t.travel is not None:
            need.update(float(x) for x in t.travel)
    return np.array(sorted(need))


def achieved(design, targets, names, travels):
    """Per target: achieved values (n,) and their derivatives (n, P) wrt ``names``
    (travels: _travels(targets)); DesignError if the design cannot be solved there."""
    kinds = {t.of for t in targets}
    moved = complex_step_designs(design, names)
    tables, wheels = {}, None
    if len(travels) or "roll" in kinds:
        motion = TravelMotion(design, names, travels, roll="roll" in kinds, moved=moved)
        if len(travels):
            values, slopes = motion.vertical()
            at = {float(x): i for i, x in enumerate(travels)}
        if "gain" in kinds:
            tables["gain"] = (gains_of(design, values, at), gains_of(design, slopes, at))
        if "roll" in kinds:
            tables["roll"] = motion.roll()
        if "steering" in kinds:
            wheels = motion.parameter_wheels()   # the steering table's wheels, from this motion
    if "steering" in kinds:
        tables["steering"] = steering_derivatives(design, names, "ground", moved, wheels)
    out = []
    for t in targets:
        if t.of in tables:
            value, slope = tables[t.of]
            out.append((np.atleast_1d(value[t.key]), np.atleast_2d(slope[t.key])))
        else:
            rows = [at[0.0]] if t.of == "design" else [at[float(x)] for x in t.travel]
            out.append((values[t.key][rows], slopes[t.key][rows]))
    return out


@record
class TargetResult:
    """Result of solve_targets.

    success: every target met within its tolerance. message: why the solver stopped and,
    if not, which targets were missed and by how much. changes: free coordinate -> offset
    from today (mm, or deg). hardpoints: code -> [x, y, z] of every hardpoint of the
    proposal, design frame (derived points included). design: the proposal (engine.Design;
    design.to_dict() is its design JSON). achieved: per target {"key", "of", "unit",
    "target", "before", "after", "error" (after - target), "tolerance", "met"
    (+ "travel_mm" for a curve)}; values are lists for a curve. cost: 0.5 * sum of
    squared weighted residuals (None if no start could be solved). evaluations / starts:
    solver effort.
    """
    success: bool
    message: str
    changes: dict
    hardpoints: dict
    design: object
    achieved: list
    cost: float | None
    evaluations: int
    starts: int

    def to_dict(self):
        """The JSON of `suskin solve --targets ... --json`."""
        return {"analysis": "targets", "frame": self.design.frame, "success": self.success,
                "message": self.message, "changes": dict(self.changes),
                "hardpoints": {c: list(p) for c, p in self.hardpoints.items()},
                "achieved": self.achieved, "cost": self.cost, "evaluations": self.evaluations,
                "starts": self.starts, "design": self.design.to_dict()}


class _OutOfTime(Exception):
    """The solve has used the design's max_time_s."""


class _Problem:
    """Residuals and Jacobian of the weighted targets, cached per x (offsets of names)."""

    def __init__(self, base, targets, names):
        self.base, self.targets, self.names = base, targets, names
        self.travels = _travels(targets)
        self.weights = np.concatenate([np.full(len(t.value), t.weight) for t in targets])
        self.wanted = np.concatenate([t.value for t in targets])
        self.evaluations = 0
        self.deadline = time.perf_counter() + base.settings.max_time_s
        self.best = None        # (cost, x) of the best design evaluated
        self._cache = {}

    def evaluate(self, x):
        """(residual, jacobian) at offsets x, or None if that design cannot be solved.
        Raises _OutOfTime once the design's max_time_s is spent."""
        key = np.asarray(x, float).tobytes()
        if key not in self._cache:
            if time.perf_counter() > self.deadline:
                raise _OutOfTime
            try:
                design = moved_design(self.base, dict(zip(self.names, map(float, x))))
                rows = achieved(design, self.targets, self.names, self.travels)
            except DesignError:
                rows = None
            self.store(x, rows)
        got = self._cache[key]
        return None if got is None else got[:2]

    def store(self, x, rows):
        """Cache one evaluation at offsets x: achieved(...)'s rows, None if unsolvable."""
        self.evaluations += 1
        key = np.asarray(x, float).tobytes()
        if rows is None:
            self._cache[key] = None
        else:
            value = np.concatenate([r[0] for r in rows])
            jac = np.concatenate([r[1] for r in rows])
            residual = self.weights * (value - self.wanted)
            self._cache[key] = (residual, self.weights[:, None] * jac, value)
            cost = 0.5 * float(residual @ residual)
            if self.best is None or cost < self.best[0]:
                self.best = (cost, np.array(x, float))
        if len(self._cache) > 64:
            self._cache.pop(next(iter(self._cache)))

    def values(self, x):
        """(proposal design, achieved values per target (list of (n,))) at offsets x; from
        the cache when x was evaluated."""
        design = moved_design(self.base, dict(zip(self.names, map(float, x))))
        got = self._cache.get(np.asarray(x, float).tobytes())
        if got is not None:
            value = got[2]
        else:
            value = np.concatenate([r[0] for r in achieved(design, self.targets, self.names, self.travels)])
        return design, np.split(value, np.cumsum([len(t.value) for t in self.targets])[:-1])


def _starts(lower, upper, count, seed):
    rng = np.random.default_rng(seed)
    starts = [np.clip(np.zeros_like(lower), lower, upper), 0.5 * (lower + upper)]
    while len(starts) < count:
        starts.append(rng.uniform(lower, upper))
    return starts[:count]


def _fmt(x):
    return f"{x:.4g}"


def _report(targets, before, after, names, x, lower, upper, jac0):
    """(achieved list, met flags, failure texts) for the final offsets x."""
    rows, met, missed = [], [], []
    near = 1e-9 * (upper - lower)
    at_bound = [f"{n} at its {'lower' if xi <= lo + e else 'upper'} bound {xi:+.4g}"
                for n, xi, lo, hi, e in zip(names, x, lower, upper, near) if xi <= lo + e or xi >= hi - e]
    offset = 0
    for t, b, a in zip(targets, before, after):
        err = a - t.value
        ok = bool(np.all(np.abs(err) <= t.tolerance))
        one = t.of != "curve"
        row = {"key": t.key, "of": t.of, "unit": t.unit,
               "target": float(t.value[0]) if one else t.value.tolist(),
               "before": float(b[0]) if one else b.tolist(), "after": float(a[0]) if one else a.tolist(),
               "error": float(err[0]) if one else err.tolist(), "tolerance": t.tolerance, "met": ok}
        if not one:
            row["travel_mm"] = t.travel.tolist()
        rows.append(row)
        met.append(ok)
        if not ok:
            worst = int(np.argmax(np.abs(err)))
            where = "" if one else f" at travel {t.travel[worst]:g} mm"
            text = (f"{t.label}: wanted {_fmt(t.value[worst])} {t.unit}{where}, best "
                    f"{_fmt(a[worst])} (off by {_fmt(err[worst])})")
            if np.abs(jac0[offset:offset + len(t.value)]).max() <= _NO_LEVER:
                text += " - it does not depend on any free coordinate"
            missed.append(text)
        offset += len(t.value)
    return rows, met, missed, at_bound


def solve_targets(design, targets, free, options=None):
    """Move the free coordinates (within their bounds) so the targets are met, in the
    weighted least-squares sense; engine.TargetResult (see the module doc).

    Bad input (unknown key or "of", a coordinate the design does not have, lower bound
    above upper, a curve whose travel and value lengths differ, no free coordinate, a
    target travel today's design cannot reach) raises DesignError naming the item;
    targets that cannot be met give success False and the best compromise.
    """
    from scipy.optimize import least_squares  # optimisation only: off the import path of engine

    targets = parse_targets(design, targets)
    names, lower, upper = parse_free(design, free)
    opts = parse_options(options)
    problem = _Problem(design, targets, names)
    try:
        rows0 = achieved(design, targets, names, problem.travels)
    except DesignError as exc:
        raise DesignError(f"targets: today's design cannot be evaluated: {exc}") from None
    before = [r[0] for r in rows0]
    jac0 = np.concatenate([r[1] for r in rows0])
    today = np.zeros(len(names))
    if np.all((lower <= today) & (today <= upper)) and time.perf_counter() <= problem.deadline:
        problem.store(today, rows0)  # the first start is today's design (within max_time_s, as evaluate)
    best = None
    tried = 0
    for x0 in _starts(lower, upper, opts["starts"], opts["seed"]):
        out_of_time = False
        try:
            first = problem.evaluate(x0)
            if first is None:
                continue
            tried += 1
            penalty = 1e6 * (1.0 + np.abs(first[0]).max())

            def fun(x):
                got = problem.evaluate(x)
                return np.full(len(problem.wanted), penalty) if got is None else got[0]

            def jac(x):
                got = problem.evaluate(x)
                return np.zeros((len(problem.wanted), len(names))) if got is None else got[1]

            fit = least_squares(fun, x0, jac=jac, bounds=(lower, upper), method="trf", x_scale="jac",
                                xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=opts["max_evaluations"])
        except _OutOfTime:
            if problem.best is None:
                break
            out_of_time = True
            fit = SimpleNamespace(cost=problem.best[0], x=problem.best[1],
                                  message="max time reached (setting max_time_s)")
        proposal, after = problem.values(fit.x)
        report = _report(targets, before, after, names, fit.x, lower, upper, jac0)
        if best is None or fit.cost < best[0].cost:
            best = (fit, proposal, after, report)
        if all(report[1]) or out_of_time:
            break
    if best is None:  # no start in the box gives a design that can be solved (in time)
        rows = _report(targets, before, before, names, np.zeros(len(names)), lower, upper, jac0)[0]
        return TargetResult(False, "no start point inside the bounds gives a design that can be solved "
                            "(invalid geometry, a target travel out of reach, or max_time_s spent); "
                            "nothing moved",
                            {n: 0.0 for n in names}, {c: list(p) for c, p in design.input_points.items()},
                            design, rows, None, problem.evaluations, 0)
    fit, proposal, after, (rows, met, missed, at_bound) = best
    success = all(met)
    # the search was cut short: say so, whichever start gave the best design
    stop = "max time reached (setting max_time_s)" if out_of_time else fit.message.rstrip(".")
    if success:
        met_text = "the target is met" if len(targets) == 1 else f"all {len(targets)} targets met"
        message = f"{met_text} (solver: {stop})"
    else:
        message = (f"{len(missed)} of {len(targets)} targets not met - " + "; ".join(missed)
                   + (f"; {', '.join(at_bound)}" if at_bound else "")
                   + f" (best compromise of {tried} start{'s' if tried != 1 else ''}; solver: {stop})")
    changes = {n: float(v) for n, v in zip(names, fit.x)}
    hardpoints = {c: list(p) for c, p in proposal.input_points.items()}
    return TargetResult(success, message, changes, hardpoints, proposal, rows, float(fit.cost),
                        problem.evaluations, tried)
