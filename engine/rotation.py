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


# (a (x) b).ravel() @ _LEVI_CIVITA = a x b
_LEVI_CIVITA = np.zeros((9, 3))
for _i, _j, _k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
    _LEVI_CIVITA[3 * _i + _j, _k] = 1.0
    _LEVI_CIVITA[3 * _j + _i, _k] = -1.0


def cross(a, b):
    """Cross product over the last axis; small arrays go through one matmul (less overhead)."""
    if a.size > 3000:
        return np.cross(a, b)
    outer = (a[..., :, None] * b[..., None, :]).reshape(a.shape[:-1] + (9,))
    return outer @ _LEVI_CIVITA


# [w]x = w @ _HAT, reshaped to (3, 3)
_HAT = np.array([[0, 0, 0, 0, 0, -1, 0, 1, 0],
                 [0, 0, 1, 0, 0, 0, -1, 0, 0],
                 [0, -1, 0, 1, 0, 0, 0, 0, 0]], dtype=float)
_EYE = np.eye(3)


def expmap(w):
    """Rotation matrices exp([w]x) for rotation vectors w (..., 3), rad (Rodrigues).

    exp([w]x) = (1 - b|w|^2) I + a [w]x + b w w^T, a = sin|w|/|w|, b = (1 - cos|w|)/|w|^2.
    """
    t2 = (w * w).sum(axis=-1)[..., None, None]
    small = t2 < 1e-16
    th = np.sqrt(np.where(small, 1.0, t2))
    a = np.where(small, 1.0 - t2 / 6.0, np.sin(th) / th)
    b = np.where(small, 0.5 - t2 / 24.0, (1.0 - np.cos(th)) / (th * th))
    hat = (w @ _HAT).reshape(w.shape[:-1] + (3, 3))
    return (1.0 - b * t2) * _EYE + a * hat + b * (w[..., :, None] * w[..., None, :])


def log_left_jacobian_inv(phi):
    """J_l(phi)^-1 (..., 3, 3): maps a world angular velocity to d(phi)/ds for R = exp(phi) R0."""
    t2 = (phi * phi).sum(axis=-1)[..., None, None]
    small = t2 < 1e-12
    th = np.sqrt(np.where(small, 1.0, t2))
    c = np.where(small, 1.0 / 12.0 + t2 / 720.0,
                 (1.0 - th * np.sin(th) / (2.0 * (1.0 - np.cos(th)))) / (th * th))
    hat = (phi @ _HAT).reshape(phi.shape[:-1] + (3, 3))
    return _EYE - 0.5 * hat + c * (hat @ hat)
