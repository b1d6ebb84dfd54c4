"""Integrators for frame equations on S³ (docs/design.md §4, Part III), numpy only.

A moving frame ``R(t)`` has the *body* angular velocity ``omega`` with ``R' = R [omega]x``; its
quaternion obeys ``q' = 1/2 q (0, omega)`` (:func:`quaternion_frame_equation_matrix` is that
equation as ``q' = A q``).  The *world* angular velocity ``Omega = R omega`` gives
``q' = 1/2 (0, Omega) q``.  :func:`integrate_rates` integrates either with a 4th-order Magnus
method: one quaternion exponential per step, so ``|q| = 1`` exactly.
"""

from __future__ import annotations

import numpy as np

from . import quaternion as quat

__all__ = ["GAUSS_NODES", "angular_velocity", "check_times", "integrate_rates", "magnus_exponents",
           "prefix_products", "quaternion_frame_equation_matrix"]

def quaternion_frame_equation_matrix(omega) -> np.ndarray:
    """The 4x4 matrix ``A(omega)`` with ``q' = A q`` equivalent to ``q' = 1/2 q (0, omega)``.

    ``omega`` (..., 3) is the body angular velocity (``R(q)' = R(q) [omega]x``); returns
    (..., 4, 4)::

        A = 1/2 [[ 0,  -w1, -w2, -w3],
                 [ w1,  0,   w3, -w2],
                 [ w2, -w3,  0,   w1],
                 [ w3,  w2, -w1,  0 ]]

    ``A`` is antisymmetric (so ``|q|`` is conserved) and ``A² = -|omega|²/4 I``: the "square
    root" of the 3x3 frame equation ``R' = R [omega]x``.
    """
    w = np.asarray(omega, dtype=np.float64)
    if w.ndim == 0 or w.shape[-1] != 3:
        raise ValueError(f"omega must have shape (..., 3), got {w.shape}")
    w1, w2, w3 = 0.5 * w[..., 0], 0.5 * w[..., 1], 0.5 * w[..., 2]
    z = np.zeros_like(w1)
    rows = [
        [z, -w1, -w2, -w3],
        [w1, z, w3, -w2],
        [w2, -w3, z, w1],
        [w3, w2, -w1, z],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def prefix_products(e: np.ndarray, right: bool) -> np.ndarray:
    """Inclusive prefix products of quaternions ``e`` (m, 4), in log2(m) vectorized passes.

    ``right=True``: ``P_k = e_0 e_1 ... e_k``; ``right=False``: ``P_k = e_k ... e_1 e_0``.
    """
    p = e.copy()
    d = 1
    while d < len(p):
        if right:
            p[d:] = quat.multiply(p[:-d], p[d:])
        else:
            p[d:] = quat.multiply(p[d:], p[:-d])
        d *= 2
    return p


GAUSS_NODES = (0.5 - np.sqrt(3.0) / 6.0, 0.5 + np.sqrt(3.0) / 6.0)


def check_times(t) -> np.ndarray:
    t = np.asarray(t, dtype=np.float64)
    if t.ndim != 1 or len(t) < 1:
        raise ValueError(f"t must have shape (n,) with n >= 1, got {t.shape}")
    if not np.isfinite(t).all():
        raise ValueError("t must be finite")
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ValueError(f"t must be strictly increasing (t[{int(np.argmax(dt <= 0)) + 1}] <= its predecessor)")
    return t


def magnus_exponents(rate, t0, h, frame):
    """Step quaternions ``exp(W_k)`` of the 4th-order Magnus method for steps ``[t0_k, t0_k + h_k]``."""
    m = len(t0)
    nodes = np.concatenate([t0 + GAUSS_NODES[0] * h, t0 + GAUSS_NODES[1] * h])
    w = np.asarray(rate(nodes), dtype=np.float64)
    if w.shape != (2 * m, 3):
        raise ValueError(f"the rate function must return shape ({2 * m}, 3) for {2 * m} times, got {w.shape}")
    if not np.isfinite(w).all():
        i = int(np.argmax(~np.isfinite(w).all(axis=1)))
        raise ValueError(f"the angular velocity is not finite at t = {nodes[i]}")
    a1, a2 = 0.5 * w[:m], 0.5 * w[m:]
    cross = np.cross(a1, a2) if frame == "body" else np.cross(a2, a1)
    hh = h[:, None]
    return quat.exp(0.5 * hh * (a1 + a2) + (np.sqrt(3.0) / 6.0) * hh**2 * cross)


def integrate_rates(rate, t, q0, substeps: int = 8, frame: str = "body") -> np.ndarray:
    """Integrate a frame's quaternion ODE from an angular velocity; returns ``q`` (n, 4) at ``t``.

    ``frame="body"``: ``q' = 1/2 q (0, omega(t))`` (``R' = R [omega]x``);
    ``frame="world"``: ``q' = 1/2 (0, omega(t)) q`` (``R' = [omega]x R``).
    ``rate`` maps parameter values (m,) to angular velocities (m, 3); ``t`` (n,) strictly
    increasing output times, ``q0`` (4,) the (normalized) value at ``t[0]``.

    Each output interval is split into ``substeps`` equal steps of the 4th-order Magnus method
    with two Gauss–Legendre nodes, ``q_{k+1} = q_k exp(W_k)`` (body) with
    ``W = h/2 (a1 + a2) + sqrt(3)/6 h² a1 × a2``, ``a_i = omega(t_k + c_i h)/2`` (world:
    ``exp(W) q_k``, cross product reversed).  Every step is an exact unit quaternion, so
    ``|q| = 1`` to rounding; the global error is O(h⁴), and zero for a constant ``omega``.
    The step products are formed by a vectorized prefix scan.  The result is sign-continuous
    (it is a continuous solution).
    """
    if frame not in ("body", "world"):
        raise ValueError(f"frame must be 'body' or 'world', got {frame!r}")
    substeps = int(substeps)
    if substeps < 1:
        raise ValueError(f"substeps must be >= 1, got {substeps}")
    t = check_times(t)
    q0 = quat.normalize(np.asarray(q0, dtype=np.float64))
    if q0.shape != (4,):
        raise ValueError(f"q0 must have shape (4,), got {q0.shape}")
    out = np.empty((len(t), 4))
    out[0] = q0
    if len(t) == 1:
        return out
    frac = np.arange(substeps) / substeps
    dt = np.diff(t)
    starts = (t[:-1, None] + dt[:, None] * frac[None, :]).ravel()
    h = np.repeat(dt / substeps, substeps)
    e = magnus_exponents(rate, starts, h, frame)
    if frame == "body":
        q = quat.multiply(q0, prefix_products(e, right=True))
    else:
        q = quat.multiply(prefix_products(e, right=False), q0)
    out[1:] = q[substeps - 1 :: substeps]
    return quat.normalize(out)


def angular_velocity(q, t, frame: str = "body") -> np.ndarray:
    """Angular velocity ``(n, 3)`` of a sampled sign-continuous quaternion curve ``q`` (n, 4).

    ``body``: ``omega = 2 vec(q̄ q')``; ``world``: ``Omega = 2 vec(q' q̄)``, with ``q'`` from
    second-order finite differences in ``t`` (n,) (``numpy.gradient``, second-order ends).
    """
    q = np.asarray(q, dtype=np.float64)
    t = check_times(t)
    if q.shape != (len(t), 4) or len(t) < 3:
        raise ValueError(f"q must have shape ({len(t)}, 4) with at least 3 samples, got {q.shape}")
    dq = np.gradient(q, t, axis=0, edge_order=2)
    if frame == "body":
        return 2.0 * quat.multiply(quat.conjugate(q), dq)[:, 1:]
    if frame == "world":
        return 2.0 * quat.multiply(dq, quat.conjugate(q))[:, 1:]
    raise ValueError(f"frame must be 'body' or 'world', got {frame!r}")
