"""The solver's direct stage (engine.continuation): its third-order predictor from the
start, and the Newton rows it settles by the quadratic-convergence estimate."""
import numpy as np
import pytest

import engine
from engine import continuation as cont
from engine.rotation import expmap, logmap


def _mech(standin_raw, swept):
    design = engine.load_design(standin_raw)
    hold = "wheel_centre" if swept == "travel" else "ground"
    return design.mechanism.Mechanism([design], hold, swept)


def _start(mech):
    R0, t0, s0 = np.eye(3)[None], np.zeros((1, 3)), np.zeros(1)
    _, J0, dF0 = mech.evaluate(R0, t0, s0)
    J0_inv = np.linalg.inv(J0)
    return R0, t0, s0, -(J0_inv @ dF0[..., None])[..., 0], J0_inv


@pytest.mark.parametrize("swept", ["travel", "rack"])
def test_third_order_predictor_error_falls_with_the_fourth_power(standin_raw, swept):
    """The predictor ds tau + ds^2 kappa / 2 + ds^3 lam / 6 (exponential coordinates about
    the start) against the solved poses: its error falls ~16x when ds halves (fourth
    order), the second-order predictor's ~8x; a wrong sign of the Baker-Campbell-Hausdorff
    term or of lam would leave a third-order error."""
    mech = _mech(standin_raw, swept)
    R0, t0, s0, tau0, J0_inv = _start(mech)
    kappa, lam = cont._start_curvature(mech, R0, t0, s0, tau0, J0_inv)
    ds = np.array([16.0, 8.0, 4.0])
    paths = cont.solve_targets(mech, [ds], [cont.LaneLimits(1e-9, 100, 10.0)])
    exact = np.concatenate((logmap(paths[0].R), paths[0].t), axis=1)   # about R0 = I, t0 = 0
    second = ds[:, None] * tau0 + 0.5 * ds[:, None] ** 2 * kappa
    third = second + ds[:, None] ** 3 / 6.0 * lam
    e2 = cont._norm6(second - exact)
    e3 = cont._norm6(third - exact)
    assert (e3 < e2).all()
    assert 5.0 < e2[0] / e2[1] < 11.0 and 5.0 < e2[1] / e2[2] < 11.0
    assert 11.0 < e3[0] / e3[1] < 22.0 and 11.0 < e3[1] / e3[2] < 22.0


def _newton_rows(standin_raw):
    mech = _mech(standin_raw, "travel")
    R0, t0, s0, tau0, J0_inv = _start(mech)
    kappa, lam = cont._start_curvature(mech, R0, t0, s0, tau0, J0_inv)
    s = np.linspace(-110.0, 80.0, 20)
    xi = s[:, None] * tau0 + 0.5 * s[:, None] ** 2 * kappa + s[:, None] ** 3 / 6.0 * lam
    lanes = np.zeros(s.size, int)
    return mech, expmap(xi[:, :3]), xi[:, 3:].copy(), s, lanes


def _reference(standin_raw):
    """Newton to the tolerance, the polish step, then the tangents at the final poses."""
    mech, R, t, s, lanes = _newton_rows(standin_raw)
    tol, it = np.full(s.size, 1e-6), np.full(s.size, 8)
    ok, _, _, settled = cont._newton(mech, R, t, s, lanes, tol, it, with_tangent=False)
    assert ok.all() and not settled.any()
    return R, t, cont.tangent(mech, R, t, s, lanes)


def test_settled_rows_get_the_poses_and_tangents_of_full_newton(standin_raw):
    """Rows settled by the estimate and checked and polished by _polished end where full
    Newton (one more evaluation each) ends, with the tangents at those poses."""
    R_ref, t_ref, tau_ref = _reference(standin_raw)
    mech, R, t, s, lanes = _newton_rows(standin_raw)
    tol, it = np.full(s.size, 1e-6), np.full(s.size, 8)
    ok, tau, corr, settled = cont._newton(mech, R, t, s, lanes, tol, it, with_tangent=False,
                                          settle=cont.SETTLE * tol)
    assert ok.all() and settled.any()
    cont._polished(mech, R, t, s, lanes, tol, it, ok, settled, tau, corr)
    assert ok.all()
    np.testing.assert_allclose(R, R_ref, atol=1e-12)
    np.testing.assert_allclose(t, t_ref, atol=1e-9)
    np.testing.assert_allclose(tau, tau_ref, rtol=1e-9, atol=1e-12)
    assert mech.residual_mm(R, t, s, lanes).max() < 1e-9


def test_a_settled_row_that_fails_the_check_is_corrected_anew(standin_raw, monkeypatch):
    """A settled row whose residual is above SETTLE x tolerance at the checking pass
    (here: an estimate made loose, a check made strict) gets Newton again: the same
    poses and exact tangents as full Newton, nothing reported converged that is not."""
    R_ref, t_ref, tau_ref = _reference(standin_raw)
    mech, R, t, s, lanes = _newton_rows(standin_raw)
    tol, it = np.full(s.size, 1e-6), np.full(s.size, 8)
    ok, tau, corr, settled = cont._newton(mech, R, t, s, lanes, tol, it, with_tangent=False,
                                          settle=np.full(s.size, 1e3))
    assert settled.any()
    monkeypatch.setattr(cont, "SETTLE", 1e-12)
    cont._polished(mech, R, t, s, lanes, tol, it, ok, settled, tau, corr)
    assert ok.all()
    # tangents at the poses Newton reached, not at the unchecked settled ones (~1e-9 mm off)
    np.testing.assert_allclose(t, t_ref, atol=1e-12)
    np.testing.assert_allclose(tau, tau_ref, rtol=1e-12, atol=1e-15)
