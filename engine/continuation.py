"""Solving the mechanism along its sweep parameter s: direct Newton, else continuation.

Every lane (one design, one direction) starts from a solved pose - normally the design
position, s = 0 - and has targets (values of s, monotone away from the start). Only
``mech.n``, ``mech.evaluate`` and ``mech.residual_mm`` of the mechanism are used, so any
suspension type is solved the same way, vectorised over all lanes of all designs.

1. Direct: every target of every lane gets the third-order predictor from the start's
   exact tangent (J tau = -dF/ds) and its second and third derivatives (central
   differences of F and J along the tangent, one evaluation), then Newton with the
   analytic Jacobian, all targets in one vectorised pass of a few iterations; with exact
   tangents, one more pass at the solved poses gives them, and a target whose
   quadratic-convergence estimate of its next residual (r^3 / r_prev^2) was within
   SETTLE x tolerance leaves Newton after its step without an evaluation of its own:
   that pass checks its residual (<= SETTLE x tolerance, else Newton again) and applies
   its polish. A lane is accepted only if every target
   converged within DIRECT_ITERATIONS (and max_iterations), its corrector stayed small
   against the predicted motion (branch guard), its tangent did not grow beyond
   DIRECT_GROWTH times the start's (no toggle near), and each solved pose follows from its
   inner neighbour by the trapezoid rule on their tangents (continuity: a pose on another
   assembly branch fails it). Otherwise the whole lane is solved by stage 2.
2. Continuation (lanes the direct stage did not accept):
   a. Walk: continuation through every tenth target (the nodes). Each step has a
      second-order predictor from the exact tangent ds -> (dw, dt) at the last solved
      pose, plus its change over the previous step, then Newton. A step that does not
      converge within the iteration limit, diverges or jumps branch (corrector much
      larger than predictor) is retried in halves; below a minimum step the lane stops,
      keeps what converged and says why (toggle/lock-up when the tangent has blown up,
      otherwise out of reach).
   b. Fill: every target between solved nodes gets a cubic Hermite predictor from the
      bracketing nodes' poses and tangents, then the same Newton corrector; a target that
      fails there is walked to from its node instead.
A target counts as solved when its largest residual is <= the lane's tolerance; the
Newton step computed at that point is applied as well (a free polish to round-off).
Every solved pose's exact residual (mech.residual_mm) is checked against the tolerance
last; a lane keeps its solved prefix. Each solved target carries its tangent.
The direct stage gives the same poses as stage 2 (both converge to round-off on the
branch connected to the start); it needs 5-6 vectorised passes where the walk needs 13-15.
"""
import time

import numpy as np

from .records import record
from .rotation import cross, expmap, log_left_jacobian_inv, logmap

NODE_EVERY = 10             # targets per walked node
DIRECT_ITERATIONS = 8       # Newton iterations the direct stage allows a target
DIRECT_BRANCH = 1.0         # direct stage: corrector at most this times the predicted motion
DIRECT_GROWTH = 4.0         # direct stage: tangent at most this many times the start's
DIRECT_CONTINUITY = 0.25    # direct stage: trapezoid-rule error / predicted motion
SETTLE = 1e-3               # direct stage: a settled row's residual, estimated and checked, / tolerance
CURVATURE_DS = 1.0          # central-difference step (mm of s) for the start's curvature
CURVATURE_FROM_DS = 5.0     # targets this far from their start get the higher-order terms
_ROT_SCALE_MM = 1000.0      # mm per rad when comparing rotation and translation sizes
_MIN_STEP_FRACTION = 2.0 ** -14
WALK_ATTEMPTS, WALK_ATTEMPTS_PER_TARGET = 200, 40   # a walk's step budget (then it stops)
_TOGGLE_GROWTH = 25.0       # tangent this many times its design size: treated as a toggle


@record
class LaneLimits:
    """Solver limits of one lane: acceptance tolerance (mm), Newton iterations, seconds."""
    tolerance: float
    max_iterations: int
    max_time_s: float


@record
class LanePath:
    """What one lane solved, in target order: s (k,), R (k,3,3), t (k,3); stopped or None;
    tau (k, 6) the tangents d(w, t)/ds there; residual (k,) mech.residual_mm, mm;
    start_tau (6,), start_residual: the same at the lane's start pose.

    stopped = {"reason": str, "s": last solved value of s}.
    """
    s: np.ndarray
    R: np.ndarray
    t: np.ndarray
    stopped: dict | None
    tau: np.ndarray | None = None
    residual: np.ndarray | None = None
    start_tau: np.ndarray | None = None
    start_residual: float | None = None


def distinct(x):
    """The distinct values of x, ascending (np.unique without its import of numpy.ma)."""
    x = np.sort(x)
    keep = np.ones(x.size, bool)
    keep[1:] = x[1:] != x[:-1]
    return x[keep]


_NORM6_WEIGHTS = np.array([_ROT_SCALE_MM ** 2] * 3 + [1.0] * 3)


def _norm6(x):
    """Size of (dw, dt) rows (m, 6) in mm, rotations at _ROT_SCALE_MM mm per rad."""
    return np.sqrt((x * x) @ _NORM6_WEIGHTS)


def tangent(mech, R, t, s, lanes=slice(None)):
    """d(dw, dt)/ds (m, 6) at solved poses: solves J tau = -dF/ds."""
    _, J, dFds = mech.evaluate(R, t, s, lanes)
    return np.linalg.solve(J, -dFds[..., None])[..., 0]


def correct(mech, R, t, s, lanes, tol, max_it, with_tangent=True):
    """Newton corrector on poses (R, t), in place; returns (converged, tangent, |correction|).

    with_tangent=False skips the tangent (returned as zeros) for a cheaper solve.
    A lane fails when its step is not finite, its residual grows 1000-fold, or its
    iterations run out. The tangent is the one at the accepting iteration's pose.
    """
    return _newton(mech, R, t, s, lanes, tol, max_it, with_tangent)[:3]


def _newton(mech, R, t, s, lanes, tol, max_it, with_tangent=True, settle=None):
    """correct(), also returning which rows were settled (all False without ``settle``).

    settle (per row, mm; only with with_tangent=False): a row whose residual r fell
    from r' at the previous iteration so that the quadratic-convergence estimate of the
    next one, r^3 / r'^2, is <= settle, is counted as converged after this step without
    evaluating the new pose; the caller must check that pose's residual (_polished).
    """
    m = R.shape[0]
    ok = np.zeros(m, bool)
    settled = np.zeros(m, bool)
    tau = np.zeros((m, 6))
    corr = np.zeros(m)
    # the rows still iterating: all of them (the caller's arrays, no gathers), then compact
    # copies of those left (index: their rows); gathers by compress / take, which cost a
    # fraction of boolean or integer indexing on these small arrays
    index, Rw, tw, sw, lw, tw_tol, left = np.arange(m), R, t, s, lanes, tol, max_it
    limit = prev = None
    for it in range(int(max_it.max(initial=0))):
        F, J, dFds = mech.evaluate(Rw, tw, sw, lw)
        res = np.abs(F).max(1)
        if limit is None:
            limit = 1e3 * np.maximum(res, 1.0)   # diverged: residual grown 1000-fold
        if with_tangent:
            rhs = np.empty(F.shape + (2,), F.dtype)
            rhs[..., 0], rhs[..., 1] = F, dFds
        else:
            rhs = F[..., None]
        try:
            sol = np.linalg.solve(J, rhs)           # minus the Newton step and the tangent
        except np.linalg.LinAlgError:
            sol = np.full_like(rhs, np.nan)
        step = sol[..., 0]
        good = np.isfinite(step).all(1) & (res <= limit)
        done = good & (res <= tw_tol)
        more = it + 1 < left
        if prev is not None:   # settled: the next residual, estimated, within the bound
            settling = good & ~done & more & (res < prev) & (res ** 3 <= sw_settle * prev ** 2)
            if settling.any():
                settled[index.compress(settling)] = True
                done |= settling
        rows, every = index, good.all()
        if not every:
            rows, Rw, tw, step = (x.compress(good, 0) for x in (index, Rw, tw, step))
        Rw = expmap(-step[:, :3]) @ Rw
        tw = tw - step[:, 3:]
        if rows.size == m:   # every row: the caller's arrays whole
            R[...], t[...] = Rw, tw
            corr += _norm6(step)
        else:
            R[rows], t[rows] = Rw, tw
            corr[rows] += _norm6(step)
        if done.any():
            finished = index.compress(done)
            ok[finished] = True
            if with_tangent:
                tau[finished] = -sol.compress(done, 0)[:, :, 1]
        go = ~done & more if every else (~done & more).compress(good)
        if not go.any():
            break
        if every:
            keep = go
        else:
            keep = good.copy()
            keep[good] = go
        Rw, tw = Rw.compress(go, 0), tw.compress(go, 0)
        index, sw, lw, tw_tol, left, limit = (x.compress(keep, 0) for x in (index, sw, lw, tw_tol, left, limit))
        if settle is not None:
            prev, sw_settle = res.compress(keep), (settle.take(index) if prev is None else sw_settle.compress(keep))
    return ok, tau, corr, settled


def _walk(mech, lanes, targets, tol, max_it, deadline, R, t, s, tau):
    """Continuation of lanes through their targets (list of arrays); see module doc.

    R, t, s, tau: solved start poses and tangents (one row per walked lane).
    Returns per lane the solved nodes (s, R, t, tau lists, start included) and stop info.
    """
    n = len(targets)
    count = np.array([len(x) for x in targets])
    T = np.full((n, max(count.max(initial=0), 2)), np.nan)
    for i, x in enumerate(targets):
        T[i, :len(x)] = x
    k = np.zeros(n, int)
    spacing = np.abs(np.where(count > 0, T[:, 0], s) - s)
    spacing = np.maximum(np.where(count > 1, np.abs(np.nan_to_num(T[:, 1] - T[:, 0])),
                                  spacing), 1e-9)
    h = spacing.copy()
    h_min = spacing * _MIN_STEP_FRACTION
    tau_design = np.maximum(_norm6(tau), 1e-12)
    tau_prev = np.full_like(tau, np.nan)
    ds_prev = np.zeros(n)
    nodes = [[(s[i], R[i].copy(), t[i].copy(), tau[i].copy())] for i in range(n)]
    stopped = [None] * n
    active = k < count
    attempts = np.zeros(n, int)
    budget = WALK_ATTEMPTS_PER_TARGET * count + WALK_ATTEMPTS

    def stop(i, reason):
        stopped[i] = {"reason": reason, "s": float(s[i])}
        active[i] = False
        if nodes[i][-1][0] != s[i]:
            nodes[i].append((s[i], R[i].copy(), t[i].copy(), tau[i].copy()))

    while active.any():
        for i in np.flatnonzero(active & (time.perf_counter() > deadline)):
            stop(i, "max time reached (setting max_time_s)")
        for i in np.flatnonzero(active & (attempts > budget)):
            stop(i, f"{attempts[i]} step attempts without reaching the next target "
                    "(setting max_iterations too low for these steps?)")
        idx = np.flatnonzero(active)
        attempts[idx] += 1
        if idx.size == 0:
            break
        goal = T[idx, k[idx]]
        gap = goal - s[idx]
        reach = np.abs(gap) <= h[idx] * (1 + 1e-9)
        ds = np.where(reach, gap, np.sign(gap) * h[idx])
        usable = np.abs(ds_prev[idx]) > 1e-3 * spacing[idx]
        curv = (tau[idx] - tau_prev[idx]) / np.where(usable, ds_prev[idx], 1.0)[:, None]
        curv = np.where(usable[:, None] & np.isfinite(curv), curv, 0.0)
        xi = ds[:, None] * tau[idx] + 0.5 * (ds * ds)[:, None] * curv
        Rk = expmap(xi[:, :3]) @ R[idx]
        tk = t[idx] + xi[:, 3:]
        sk = np.where(reach, goal, s[idx] + ds)
        ok, tau_k, corr = correct(mech, Rk, tk, sk, lanes[idx], tol[idx], max_it[idx])
        ok &= corr <= 0.5 * _norm6(xi) + 0.01   # branch guard
        bad = idx[~ok]
        h[bad] *= 0.5
        for i in bad[h[bad] < h_min[bad]]:
            if _norm6(tau[i:i + 1])[0] > _TOGGLE_GROWTH * tau_design[i]:
                stop(i, "the mechanism locks (toggle: the driver no longer moves the knuckle)")
            else:
                stop(i, "no solution further on: beyond the mechanism's reach")
        good = idx[ok]
        R[good], t[good], s[good] = Rk[ok], tk[ok], sk[ok]
        tau_prev[good], tau[good], ds_prev[good] = tau[good], tau_k[ok], ds[ok]
        h[good] = np.minimum(h[good] * 2.0, spacing[good])
        for i in good[reach[ok]]:
            nodes[i].append((s[i], R[i].copy(), t[i].copy(), tau[i].copy()))
            k[i] += 1
            active[i] = k[i] < count[i]
    return nodes, stopped


def _hermite(sa, Ra, ta, wa, sb, Rb, tb, wb, s):
    """Pose predictors at s (m,) between solved nodes a and b (cubic Hermite on SO(3) x R3).

    Rotation in exponential coordinates about node a: phi(sa) = 0, phi'(sa) = w_a,
    phi(sb) = log(Rb Ra^T), phi'(sb) = J_l^-1 w_b; translation Hermite on t directly.
    """
    h = (sb - sa)[:, None]
    u = (s - sa)[:, None] / h
    h00, h10 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u
    h01, h11 = -2 * u**3 + 3 * u**2, u**3 - u**2
    phi_b = logmap(Rb @ Ra.transpose(0, 2, 1))
    dphi_b = np.einsum("nij,nj->ni", log_left_jacobian_inv(phi_b), wb[:, :3])
    phi = h10 * h * wa[:, :3] + h01 * phi_b + h11 * h * dphi_b
    t = h00 * ta + h10 * h * wa[:, 3:] + h01 * tb + h11 * h * wb[:, 3:]
    return expmap(phi) @ Ra, t


def _rewalk(mech, mech_lanes, rows, lane_of, a, s, NR, NT, NS, NW, tol, max_it, deadline, R, t, ok):
    """Walk to the given fill rows from their node a (one walk per lane and node, all at
    once); writes the solved poses into R, t and sets ok where a target was reached.
    lane_of and the per-lane arrays index the continued lanes; mech_lanes maps them to
    the mechanism's lanes."""
    groups = {}
    for q in rows:
        groups.setdefault((lane_of[q], a[q]), []).append(q)
    if not groups:
        return
    keys = list(groups)
    order = [sorted(groups[key], key=lambda q: abs(s[q] - NS[key[0], key[1]])) for key in keys]
    lanes = np.array([key[0] for key in keys])
    nodes = np.array([key[1] for key in keys])
    got, _ = _walk(mech, mech_lanes[lanes], [s[qs] for qs in order], tol[lanes], max_it[lanes],
                   deadline[lanes], NR[lanes, nodes].copy(), NT[lanes, nodes].copy(),
                   NS[lanes, nodes].copy(), NW[lanes, nodes].copy())
    for qs, reached in zip(order, got):
        for q, node in zip(qs, reached[1:]):
            if node[0] == s[q]:
                R[q], t[q], ok[q] = node[1], node[2], True


def _stack(targets):
    """Targets of several lanes as one column: (lane index per row, s per row)."""
    count = np.array([len(x) for x in targets], int)
    s = np.concatenate(targets) if targets else np.zeros(0)
    return np.repeat(np.arange(len(targets)), count), s


def _start_curvature(mech, R0, t0, s0, tau0, J0_inv):
    """The second and third derivatives kappa, lam (n, 6) of (w, t) along s at the start
    poses, for the predictor xi = ds tau + ds^2 kappa / 2 + ds^3 lam / 6 (exponential
    coordinates about the start).

    One evaluation at s0 +- h (h = CURVATURE_DS, 2n rows) on the first-order curve
    c(ds) = (exp(ds w') R0, t0 + ds t'), where F is zero to first order, gives F+-, J+-.
    Even part: F+ + F- = g h^2, and J kappa = -g (J at the start; J0_inv its inverse). Odd part: the third
    derivative g3 of F along the second-order curve exp(X) c(ds), X = (h^2 kappa_w / 2 -
    h^3 (kappa_w x w') / 4, h^2 kappa_t / 2) (the Baker-Campbell-Hausdorff term of putting
    the added rotation left of c): g3 h^3 / 3 = F+ - F- + (J+ - J-) X2 + (J+ + J-) X3 to
    O(h^5), X2 / X3 the h^2 / h^3 parts of X; then J lam = -g3.
    """
    n = len(s0)
    h = CURVATURE_DS
    ds = np.repeat([h, -h], n)
    xi = ds[:, None] * np.concatenate((tau0, tau0))
    lanes = np.tile(np.arange(n), 2)
    F, J, _ = mech.evaluate(expmap(xi[:, :3]) @ np.concatenate((R0, R0)), np.concatenate((t0, t0)) + xi[:, 3:],
                            np.concatenate((s0, s0)) + ds, lanes)
    kappa = (J0_inv @ (F[:n] + F[n:])[..., None])[..., 0] * (-1.0 / h ** 2)
    x3 = np.zeros_like(kappa)
    x3[:, :3] = (-0.25 * h ** 3) * cross(kappa[:, :3], tau0[:, :3])
    odd = (F[:n] - F[n:]) + np.einsum("nij,nj->ni", J[:n] - J[n:], (0.5 * h * h) * kappa) \
        + np.einsum("nij,nj->ni", J[:n] + J[n:], x3)
    lam = (J0_inv @ odd[..., None])[..., 0] * (-3.0 / h ** 3)
    return kappa, lam


def _direct(mech, targets, tol, max_it, R0, t0, s0, tau0, J0_inv, exact_tangents=True):
    """Stage 1 (module doc): every target from the start's tangent in one Newton pass.

    Returns (accepted lanes (n,) bool, lane per row, s, R, t, tau per row); the rows of
    a lane that is not accepted are to be solved again by continuation.
    """
    n = len(targets)
    lane_of, s = _stack(targets)
    # per-row copies of the lanes' values by take (a fraction of integer indexing's cost)
    ds = s - s0.take(lane_of)
    xi = ds[:, None] * tau0.take(lane_of, 0)
    if s.size and np.abs(ds).max() > CURVATURE_FROM_DS:
        if J0_inv is None:
            J0_inv = np.linalg.inv(mech.evaluate(R0, t0, s0)[1])
        kappa, lam = _start_curvature(mech, R0, t0, s0, tau0, J0_inv)
        xi += (0.5 * ds * ds)[:, None] * kappa.take(lane_of, 0) + (ds ** 3 / 6.0)[:, None] * lam.take(lane_of, 0)
    R = expmap(xi[:, :3]) @ R0.take(lane_of, 0)
    t = t0.take(lane_of, 0) + xi[:, 3:]
    # the accepting pass's tangent is at the pre-polish pose: exact ones come from a pass
    # at the final poses instead (and the Newton passes then solve for the step alone)
    row_tol, row_it = tol.take(lane_of), np.minimum(max_it.take(lane_of), DIRECT_ITERATIONS)
    ok, tau, corr, settled = _newton(mech, R, t, s, lane_of, row_tol, row_it, with_tangent=not exact_tangents,
                                     settle=SETTLE * row_tol if exact_tangents else None)
    if exact_tangents and ok.any():
        _polished(mech, R, t, s, lane_of, row_tol, row_it, ok, settled, tau, corr)
    ok &= corr <= DIRECT_BRANCH * _norm6(xi) + 0.01                        # branch guard
    ok &= _norm6(tau) <= DIRECT_GROWTH * _norm6(tau0).take(lane_of)        # no toggle near
    # continuity: each pose from its inner neighbour (the start for a lane's first target)
    first = np.ones(s.size, bool)
    first[1:] = lane_of[1:] != lane_of[:-1]
    prev = np.where(first, s.size + lane_of, np.arange(-1, s.size - 1))   # rows of (targets, starts)
    Rp, tp, taup, sp = (np.concatenate((x, x0)).take(prev, 0) for x, x0 in ((R, R0), (t, t0), (tau, tau0), (s, s0)))
    moved = np.concatenate((logmap(R @ Rp.transpose(0, 2, 1)), t - tp), axis=1)
    predicted = 0.5 * (tau + taup) * (s - sp)[:, None]
    ok &= _norm6(moved - predicted) <= DIRECT_CONTINUITY * _norm6(predicted) + 1e-9
    accepted = np.ones(n, bool)
    accepted[lane_of[~ok]] = False
    return accepted, lane_of, s, R, t, tau


def _polished(mech, R, t, s, lanes, tol, max_it, ok, settled, tau, corr):
    """Exact tangents tau at the converged rows ``ok``, in place (with R, t, corr).

    One pass at their poses: a settled row (_newton's settle) must have its residual
    within SETTLE times its tolerance there; every row gets its tangent at that pose and
    the Newton step (the settled rows' polish, as _newton gives its converged rows; the
    others move by round-off). A settled row that fails the check is corrected by Newton
    anew and gets its tangent at the pose reached.
    """
    every = ok.all()
    rows = slice(None) if every else np.flatnonzero(ok)
    Rk, tk, sk, lk = R[rows], t[rows], s[rows], lanes[rows]
    F, J, dFds = mech.evaluate(Rk, tk, sk, lk)
    rhs = np.empty(F.shape + (2,), F.dtype)
    rhs[..., 0], rhs[..., 1] = F, dFds
    sol = np.linalg.solve(J, rhs)
    step = sol[..., 0]
    R[rows] = expmap(-step[:, :3]) @ Rk
    t[rows] = tk - step[:, 3:]
    corr[rows] += _norm6(step)
    tau[rows] = -sol[..., 1]
    missed = settled[rows] & (np.abs(F).max(1) > SETTLE * tol[rows])
    if missed.any():
        again = np.flatnonzero(ok)[missed] if not every else np.flatnonzero(missed)
        R[again], t[again] = Rk[missed], tk[missed]
        corr[again] -= _norm6(step[missed])
        Ra, ta = R[again], t[again]
        conv, _, c = correct(mech, Ra, ta, s[again], lanes[again], tol[again], max_it[again], with_tangent=False)
        R[again], t[again] = Ra, ta
        corr[again] += c
        ok[again] = conv
        tau[again] = tangent(mech, Ra, ta, s[again], lanes[again])


def _continue(mech, lanes, targets, tol, max_it, deadline, R0, t0, s0, tau0):
    """Stage 2 (module doc) for the given mechanism lanes; per-lane arrays index them.

    Returns one (s, R, t, stopped) per lane: the solved prefix of its targets.
    """
    n = len(lanes)
    local = np.arange(n)
    node_targets = [distinct(np.concatenate((x[NODE_EVERY - 1::NODE_EVERY], x[-1:]))) if x.size else x
                    for x in targets]
    node_targets = [x[np.argsort(np.abs(x - s0[i]))] for i, x in enumerate(node_targets)]
    nodes, stopped = _walk(mech, lanes, node_targets, tol, max_it, deadline,
                           R0.copy(), t0.copy(), s0.copy(), tau0.copy())
    # fill: Hermite predictor between the bracketing nodes, then Newton
    width = max(max((len(x) for x in targets), default=0), 1)
    T = np.full((n, width), np.nan)
    for i, x in enumerate(targets):
        T[i, :len(x)] = x
    K = max(len(nd) for nd in nodes)
    NS = np.full((n, K), np.inf)
    NR = np.repeat(np.eye(3)[None, None], n * K, 0).reshape(n, K, 3, 3)
    NT = np.zeros((n, K, 3))
    NW = np.zeros((n, K, 6))
    for i, nd in enumerate(nodes):
        NS[i, :len(nd)] = [x[0] for x in nd]
        NR[i, :len(nd)] = [x[1] for x in nd]
        NT[i, :len(nd)] = [x[2] for x in nd]
        NW[i, :len(nd)] = [x[3] for x in nd]
    count = np.array([len(nd) for nd in nodes])
    node_dist = np.abs(NS - s0[:, None])
    reach = node_dist[local, count - 1]
    dist = np.abs(T - s0[:, None])
    lane_of, col = np.nonzero(dist <= reach[:, None] + 1e-12)  # NaN padding drops out
    s = T[lane_of, col]
    a = np.maximum((node_dist[lane_of] < dist[lane_of, col][:, None]).sum(1) - 1, 0)
    b = np.minimum(a + 1, count[lane_of] - 1)
    sa, sb = NS[lane_of, a], NS[lane_of, b]
    R, t = NR[lane_of, a].copy(), NT[lane_of, a].copy()
    wa = NW[lane_of, a]
    # a bracket that ends at a stop node (lock-up, toggle) is walked, never interpolated:
    # the tangent there has blown up and a Hermite predictor would be wild
    at_stop = np.array([stopped[i] is not None for i in range(n)], bool)[lane_of] \
        & (b == count[lane_of] - 1) & (b != a)
    interp = (sb != sa) & (s != sa) & ~at_stop
    if interp.any():
        R[interp], t[interp] = _hermite(sa[interp], R[interp], t[interp], wa[interp], sb[interp],
                                        NR[lane_of, b][interp], NT[lane_of, b][interp],
                                        NW[lane_of, b][interp], s[interp])
    ok, _, corr = correct(mech, R, t, s, lanes[lane_of], tol[lane_of], max_it[lane_of], with_tangent=False)
    # branch guard: the corrector must stay small against the first-order motion from node a
    ok &= ~at_stop & (corr <= 0.5 * _norm6((s - sa)[:, None] * wa) + 0.01)
    _rewalk(mech, lanes, np.flatnonzero(~ok), lane_of, a, s, NR, NT, NS, NW, tol, max_it, deadline,
            R, t, ok)
    out = []
    bounds = np.searchsorted(lane_of, np.arange(n + 1))
    for i in range(n):
        rows = np.arange(bounds[i], bounds[i + 1])
        stop = stopped[i]
        if not ok[rows].all():  # keep the solved prefix only
            first_bad = rows[~ok[rows]][0]
            rows = rows[:np.searchsorted(rows, first_bad)]
            last = s[rows[-1]] if rows.size else s0[i]
            stop = stop or {"reason": "no convergence at the next step", "s": float(last)}
        out.append((s[rows], R[rows], t[rows], stop))
    return out


def solve_targets(mech, targets, limits, start=None, exact_tangents=True):
    """Solve every lane at every target; returns one LanePath per lane (module doc).

    targets: list (one per lane) of 1-D sequences of finite s, monotone away from the
    start. limits: list of LaneLimits. start: optional (R0, t0, s0) solved start poses,
    or (R0, t0, s0, tau0) with their tangents when known.
    exact_tangents=False: the caller needs the tangents for nothing but their size (the
    direct stage then keeps those of its accepting Newton pass, taken before the last
    correction, instead of a pass at the final poses).
    """
    n = mech.n
    tau0 = None
    if start is None:
        R0, t0, s0 = np.repeat(np.eye(3)[None], n, 0), np.zeros((n, 3)), np.zeros(n)
    else:
        R0, t0, s0 = (np.array(x, float) for x in start[:3])
        if len(start) > 3:
            tau0 = np.array(start[3], float)
    targets = [np.asarray(x, float) for x in targets]
    tol = np.array([lim.tolerance for lim in limits])
    max_it = np.array([lim.max_iterations for lim in limits])
    deadline = time.perf_counter() + np.array([lim.max_time_s for lim in limits])
    J0_inv = None
    if tau0 is None:   # the start's inverse Jacobian serves the tangent and _start_curvature
        _, J0, dF0 = mech.evaluate(R0, t0, s0)
        J0_inv = np.linalg.inv(J0)
        tau0 = -(J0_inv @ dF0[..., None])[..., 0]
    accepted, lane_of, s, R, t, tau = _direct(mech, targets, tol, max_it, R0, t0, s0, tau0, J0_inv,
                                              exact_tangents)
    accepted &= time.perf_counter() <= deadline   # past max_time_s: the walk stops it, as it says
    stops = [None] * n
    again = np.flatnonzero(~accepted)
    if again.size:   # those lanes' rows are replaced by what continuation solves
        walked = _continue(mech, again, [targets[i] for i in again], tol[again], max_it[again],
                           deadline[again], R0[again], t0[again], s0[again], tau0[again])
        keep = accepted[lane_of]
        parts = [(lane_of[keep], s[keep], R[keep], t[keep], tau[keep])]
        for i, (si, Ri, ti, stop) in zip(again, walked):
            parts.append((np.full(len(si), i), si, Ri, ti, np.full((len(si), 6), np.nan)))
            stops[i] = stop
        lane_of, s, R, t, tau = (np.concatenate(x) for x in zip(*parts))
        order = np.argsort(lane_of, kind="stable")
        lane_of, s, R, t, tau = lane_of[order], s[order], R[order], t[order], tau[order]
        need = ~accepted[lane_of]
        if need.any():
            tau[need] = tangent(mech, R[need], t[need], s[need], lane_of[need])
    return _checked(mech, lane_of, s, R, t, tau, stops, tol, (R0, t0, s0, tau0))


def _checked(mech, lane, s, R, t, tau, stops, tol, start):
    """LanePaths from the solved rows (sorted by lane, in target order), with their exact
    residuals, each cut before its first pose whose residual is above the lane's
    tolerance (round-off leaves one there only when the tolerance is near what double
    precision resolves)."""
    R0, t0, s0, tau0 = start
    n = len(s0)
    # one residual pass: every solved pose, then the start poses
    residual = mech.residual_mm(np.concatenate((R, R0)), np.concatenate((t, t0)),
                                np.concatenate((s, s0)), np.concatenate((lane, np.arange(n))))
    residual, start_residual = residual[:lane.size], residual[lane.size:]
    above = residual > tol[lane]
    bounds = np.searchsorted(lane, np.arange(n + 1))
    paths = []
    for i, (a, b) in enumerate(zip(bounds[:-1], bounds[1:])):
        stop, k = stops[i], b
        if above.any() and above[a:b].any():
            k = a + np.flatnonzero(above[a:b])[0]
            last = s[k - 1] if k > a else s0[i]
            stop = {"reason": f"residual {residual[k]:.2g} mm above the tolerance {tol[i]:g} mm",
                    "s": float(last)}
        paths.append(LanePath(s[a:k], R[a:k], t[a:k], stop, tau[a:k], residual[a:k],
                              tau0[i], float(start_residual[i])))
    return paths
