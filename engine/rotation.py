"""Rotation helpers, vectorised over leading axes.

Rotations act on column vectors in ISO axes; a small rotation vector w (rad) turns a
vector v into v + w x v to first order.

``norm``, ``atan2`` and ``degrees`` are complex-step safe: given x + i h x' (h tiny) they return
f(x) + i h f'(x) x', so derivatives can be taken through the engine's geometry by the
complex-step method (engine.sensitivity). np.linalg.norm, np.arctan2 and np.degrees are not.
"""
import numpy as np


def norm(x, axis=-1, keepdims=False):
    """Euclidean length over ``axis``: sqrt(sum x*x), analytic (complex-step safe)."""
    return np.sqrt((x * x).sum(axis=axis, keepdims=keepdims))


def degrees(x):
    """Radians -> degrees (np.degrees, which refuses complex numbers)."""
    return x * (180.0 / np.pi)


def atan2(y, x):
    """np.arctan2(y, x), extended to complex-step arguments (real part: the angle; imaginary
    part: its first-order change, (x Im y - y Im x) / (x^2 + y^2))."""
    if not (np.iscomplexobj(y) or np.iscomplexobj(x)):
        return np.arctan2(y, x)
    yr, xr = np.real(y), np.real(x)
    return np.arctan2(yr, xr) + 1j * (xr * np.imag(y) - yr * np.imag(x)) / (xr * xr + yr * yr)


_NEXT, _AFTER = np.array([1, 2, 0]), np.array([2, 0, 1])


def cross(a, b):
    """Cross product over the last axis, with less overhead than np.cross on small arrays:
    a x b = a[next] b[after] - a[after] b[next], the shifted components gathered by take."""
    if a.size > 3000:
        return np.cross(a, b)
    return a.take(_NEXT, -1) * b.take(_AFTER, -1) - a.take(_AFTER, -1) * b.take(_NEXT, -1)


# [w]x = w @ _HAT, reshaped to (3, 3)
_HAT = np.array([[0, 0, 0, 0, 0, -1, 0, 1, 0],
                 [0, 0, 1, 0, 0, 0, -1, 0, 0],
                 [0, -1, 0, 1, 0, 0, 0, 0, 0]], dtype=float)
_EYE = np.eye(3)


# exp([w]x) flattened = [cos|w|, a w] @ _COS_HAT (the identity's and [w]x's entries) + b w w^T
_COS_HAT = np.concatenate((_EYE.reshape(1, 9), _HAT))
_OUTER_I, _OUTER_J = np.repeat(np.arange(3), 3), np.tile(np.arange(3), 3)   # (w w^T).ravel() = w[I] w[J]
_ONES = np.ones(3)


def expmap(w):
    """Rotation matrices exp([w]x) for rotation vectors w (m, 3), rad (Rodrigues).

    exp([w]x) = cos|w| I + a [w]x + b w w^T, a = sin|w|/|w|, b = (1 - cos|w|)/|w|^2, with
    a tiny constant added to |w| and |w|^2 under the divisions: w = 0 gives I exactly
    (a and b then multiply zeros), and below |w| ~ 1e-8, where b loses its digits, b w w^T
    is far below round-off. Complex-step safe (the added constants are real).
    """
    t2 = (w * w) @ _ONES
    th = np.sqrt(t2)
    c = np.cos(th)
    ab = np.empty((len(w), 4), np.promote_types(w.dtype, float))
    ab[:, 0] = c
    np.multiply(w, (np.sin(th) / (th + 1e-300))[:, None], out=ab[:, 1:])
    bw = w * ((1.0 - c) / (t2 + 1e-300))[:, None]
    R = ab @ _COS_HAT
    R += bw.take(_OUTER_I, 1) * w.take(_OUTER_J, 1)
    return R.reshape(-1, 3, 3)


def log_left_jacobian_inv(phi):
    """J_l(phi)^-1 (..., 3, 3): maps a world angular velocity to d(phi)/ds for R = exp(phi) R0."""
    t2 = (phi * phi).sum(axis=-1)[..., None, None]
    small = t2 < 1e-12
    th = np.sqrt(np.where(small, 1.0, t2))
    c = np.where(small, 1.0 / 12.0 + t2 / 720.0,
                 (1.0 - th * np.sin(th) / (2.0 * (1.0 - np.cos(th)))) / (th * th))
    hat = (phi @ _HAT).reshape(phi.shape[:-1] + (3, 3))
    return _EYE - 0.5 * hat + c * (hat @ hat)


_VEE_UPPER, _VEE_LOWER = np.array([7, 2, 3]), np.array([5, 6, 1])   # R[2,1], R[0,2], R[1,0] and R[1,2], R[2,0], R[0,1] flattened


def logmap(R):
    """Rotation vectors w (..., 3), rad, |w| <= pi, with exp([w]x) = R for rotation
    matrices R (..., 3, 3): the inverse of expmap.

    From the antisymmetric part (R - R^T)/2 = sin|w| [u]x and the trace 1 + 2 cos|w|;
    rotations within 0.1 rad of pi (where the antisymmetric part vanishes) go through
    the unit quaternion from R's largest diagonal pivot (Shepperd's method).
    """
    R = np.asarray(R, float)
    flat = R.reshape(R.shape[:-2] + (9,))
    v = flat.take(_VEE_UPPER, -1) - flat.take(_VEE_LOWER, -1)     # 2 sin|w| u
    cos = 0.5 * (R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2] - 1.0)
    sin2 = np.sqrt((v * v).sum(-1))                                 # 2 sin|w|
    angle = np.arctan2(0.5 * sin2, cos)
    small = sin2 < 1e-8
    w = v * np.where(small, 0.5 + angle * angle / 12.0, angle / np.where(small, 1.0, sin2))[..., None]
    near_pi = cos < np.cos(np.pi - 0.1)
    if near_pi.any():
        w[near_pi] = _logmap_quaternion(R[near_pi])
    return w


def _logmap_quaternion(R):
    """logmap for rotation matrices (k, 3, 3) by way of their unit quaternions."""
    d0, d1, d2 = R[:, 0, 0], R[:, 1, 1], R[:, 2, 2]
    tr = d0 + d1 + d2
    r = lambda i, j: R[:, i, j]  # noqa: E731
    # row k: 4 q_k * (q0, q1, q2, q3); the row of the largest |q_k| is used
    q = np.stack([
        np.stack([1 + tr, r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1)], -1),
        np.stack([r(2, 1) - r(1, 2), 1 + d0 - d1 - d2, r(0, 1) + r(1, 0), r(0, 2) + r(2, 0)], -1),
        np.stack([r(0, 2) - r(2, 0), r(0, 1) + r(1, 0), 1 - d0 + d1 - d2, r(1, 2) + r(2, 1)], -1),
        np.stack([r(1, 0) - r(0, 1), r(0, 2) + r(2, 0), r(1, 2) + r(2, 1), 1 - d0 - d1 + d2], -1),
    ], axis=1)
    k = np.stack([1 + tr, 1 + d0 - d1 - d2, 1 - d0 + d1 - d2, 1 - d0 - d1 + d2], -1).argmax(-1)
    q = q[np.arange(len(R)), k]
    q = q * np.where(q[:, :1] < 0, -1.0, 1.0)      # q0 >= 0: the angle within [0, pi]
    sin_half = np.sqrt((q[:, 1:] ** 2).sum(-1))    # both scaled by the same 4 q_k
    angle = 2.0 * np.arctan2(sin_half, q[:, 0])
    return q[:, 1:] * (angle / sin_half)[:, None]
