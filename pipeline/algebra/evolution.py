"""Frame evolution: grow a curve from its curvature and torsion (docs/design.md §4, Part III).

Given ``kappa(s)``, ``tau(s)`` and a speed ``v(s)`` along a parameter ``s``, integrate the Frenet
quaternion equation

    q' = (v/2) q (0, tau, 0, kappa)        (body angular velocity v (tau, 0, kappa))

and then ``x' = v T`` with ``T = R(q) x̂`` (the first column of the frame).  The quaternion is
integrated by the 4th-order Magnus method of :func:`pipeline.algebra.integrators.integrate_rates`
(exact unit quaternions every step); the position by 2-point Gauss–Legendre quadrature of
``v T`` on every step, with the frames at the Gauss nodes from their own Magnus steps, so the
points are 4th-order accurate as well (exact frames for constant ``kappa``, ``tau``, ``v``).

Constant ``kappa``, ``tau`` (unit speed) give a helix of radius ``kappa/(kappa²+tau²)`` and
pitch (rise per turn) ``2 pi tau/(kappa²+tau²)`` about the Darboux axis ``tau T + kappa B``;
``tau = 0`` gives a planar circle of radius ``1/kappa``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import quaternion as quat
from .integrators import GAUSS_NODES, check_times, magnus_exponents, prefix_products

__all__ = ["Evolution", "evolve", "profile"]


class Evolution(NamedTuple):
    """A grown curve: parameters ``s`` (n,), ``points`` (n, 3), sign-continuous unit quaternions
    ``q`` (n, 4) and their Frenet frames ``frames = R(q)`` (n, 3, 3), columns T, N, B."""

    s: np.ndarray
    points: np.ndarray
    q: np.ndarray
    frames: np.ndarray


def profile(f, s, name: str = "profile"):
    """A callable ``g(x)`` ((m,) -> (m,)) for a curvature/torsion/speed profile ``f``.

    ``f`` is a number (a constant), a callable of ``s`` (used as is; it must return an array
    of the same shape as its argument or a broadcastable scalar), or samples of shape (n,) at
    the parameters ``s`` (n,), then interpolated by local cubic Lagrange polynomials through
    the 4 nearest samples (4th-order accurate; linear when n < 4).
    """
    if callable(f):

        def call(x):
            return np.broadcast_to(np.asarray(f(x), dtype=np.float64), np.shape(x)).astype(np.float64)

        return call
    a = np.asarray(f, dtype=np.float64)
    if a.ndim == 0:
        if not np.isfinite(a):
            raise ValueError(f"{name} must be finite, got {f!r}")
        c = float(a)
        return lambda x: np.full(np.shape(x), c)
    s = np.asarray(s, dtype=np.float64)
    if a.shape != s.shape:
        raise ValueError(f"{name} samples must have the shape of s {s.shape}, got {a.shape}")
    if not np.isfinite(a).all():
        raise ValueError(f"{name} samples must be finite")
    n = len(s)
    if n < 4:
        return lambda x: np.interp(x, s, a)

    def lagrange(x):
        x = np.asarray(x, dtype=np.float64)
        i = np.clip(np.searchsorted(s, x) - 2, 0, n - 4)
        nodes = s[i[..., None] + np.arange(4)]
        vals = a[i[..., None] + np.arange(4)]
        out = np.zeros(x.shape)
        for j in range(4):
            w = np.ones(x.shape)
            for m in range(4):
                if m != j:
                    w *= (x - nodes[..., m]) / (nodes[..., j] - nodes[..., m])
            out += w * vals[..., j]
        return out

    return lagrange


def evolve(kappa, tau, s, speed=1.0, q0=None, x0=None, substeps: int = 4) -> Evolution:
    """Grow the curve with curvature ``kappa(s)`` and torsion ``tau(s)``; returns :class:`Evolution`.

    ``s`` (n,) strictly increasing output parameters (``s[0]`` is the start); ``kappa``, ``tau``
    and ``speed`` (``v = |x'|``; 1 means ``s`` is arc length) are numbers, callables or samples
    at ``s`` (see :func:`profile`).  ``q0`` (4,) is the start frame (default identity: T = x̂,
    N = ŷ, B = ẑ), ``x0`` (3,) the start point (default origin).  ``substeps`` Magnus steps per
    interval of ``s``.  ``kappa`` may be negative or zero (the frame ODE does not care; a zero
    or sign-changing ``kappa`` just means the frame is not the geometric Frenet frame there).
    """
    s = check_times(s)
    substeps = int(substeps)
    if substeps < 1:
        raise ValueError(f"substeps must be >= 1, got {substeps}")
    k_fn, t_fn, v_fn = profile(kappa, s, "kappa"), profile(tau, s, "tau"), profile(speed, s, "speed")
    q0 = quat.identity() if q0 is None else quat.normalize(np.asarray(q0, dtype=np.float64))
    if q0.shape != (4,):
        raise ValueError(f"q0 must have shape (4,), got {q0.shape}")
    x0 = np.zeros(3) if x0 is None else np.asarray(x0, dtype=np.float64)
    if x0.shape != (3,) or not np.isfinite(x0).all():
        raise ValueError(f"x0 must be a finite 3-vector, got {x0!r}")

    def rate(x):
        v = v_fn(x)
        return v[:, None] * np.stack([t_fn(x), np.zeros_like(x), k_fn(x)], axis=1)

    n = len(s)
    q = np.empty((n, 4))
    pts = np.empty((n, 3))
    q[0], pts[0] = q0, x0
    if n > 1:
        frac = np.arange(substeps) / substeps
        ds = np.diff(s)
        start = (s[:-1, None] + ds[:, None] * frac[None, :]).ravel()
        h = np.repeat(ds / substeps, substeps)
        steps = magnus_exponents(rate, start, h, "body")
        qk = np.concatenate([q0[None], quat.multiply(q0, prefix_products(steps, right=True))])  # (M+1, 4)
        # frames at the two Gauss nodes of each step: a Magnus step of length c_i h from q_k
        xs = []
        for c in GAUSS_NODES:
            part = magnus_exponents(rate, start, c * h, "body")
            qg = quat.multiply(qk[:-1], part)
            tg = quat.rotate(qg, np.array([1.0, 0.0, 0.0]))
            xs.append(v_fn(start + c * h)[:, None] * tg)
        dx = 0.5 * h[:, None] * (xs[0] + xs[1])
        xk = x0 + np.concatenate([np.zeros((1, 3)), np.cumsum(dx, axis=0)])
        q[1:] = qk[substeps::substeps]
        pts[1:] = xk[substeps::substeps]
    q = quat.make_continuous(quat.normalize(q))
    return Evolution(s, pts, q, quat.to_matrix(q))
