"""Shortest framing of an open curve between two prescribed end frames (docs/design.md §4, Part III).

The closed case's correction (:mod:`pipeline.algebra.optimal`) applied between given ends:
parallel transport from the start frame ``q_a`` arrives at ``q_PT(L)``, which differs from the
prescribed end ``q_b`` by a rotation about the end tangent, ``h = q_PT(L)⁻¹ q_b =
(cos D/2, sin D/2, 0, 0)`` (``D`` in (-2 pi, 2 pi]: both end frames must have T as first
column).  Twisting the transport by ``phi(s)`` about T gives the S³ length
``1/2 ∫ sqrt(kappa² + phi'²) ds``; with ``phi(0) = 0`` and ``phi(L) = delta`` fixed it is
shortest for ``phi = delta K(s)/K_tot`` (a straight line in the (K, phi) plane), length
``1/2 sqrt(K_tot² + delta²)``.  ``delta = D`` ends at ``+q_b``; ``delta = D - 2 pi sign D`` at
``-q_b`` (the same end frame, the other homotopy class of paths in SO(3)).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import quaternion as quat
from .frames import as_curve, discrete_parallel_transport, tangents, twist_frames
from .optimal import ClosingClass, twist_quaternions

__all__ = ["OpenFraming", "minimize_open_twist", "open_framing"]


class OpenFraming(NamedTuple):
    """Result of :func:`open_framing`: ``points`` (n, 3), ``parallel_q`` (n, 4) the transport
    from the start frame, ``K`` (n,) the accumulated turning, ``K_total``, ``D`` the end
    mismatch angle and ``classes``, two :class:`pipeline.algebra.optimal.ClosingClass` es
    (``sign`` +1: ends at ``+q_b``, -1: at ``-q_b``; ``n`` unused, 0), shortest first."""

    points: np.ndarray
    parallel_q: np.ndarray
    K: np.ndarray
    K_total: float
    D: float
    classes: tuple


def _turning(a, b):
    """Angles between unit vectors row-wise, ``2 atan2(|b - a|, |b + a|)`` (accurate near 0 and pi)."""
    return 2.0 * np.arctan2(np.linalg.norm(b - a, axis=-1), np.linalg.norm(b + a, axis=-1))


def _frame_q(frame, name, T):
    f = np.asarray(frame, dtype=np.float64)
    if f.shape != (3, 3):
        raise ValueError(f"{name} must be a 3x3 rotation matrix, got shape {f.shape}")
    if np.abs(f[:, 0] - T).max() > 1e-6:
        raise ValueError(f"{name}'s first column must be the curve's tangent there {T}, got {f[:, 0]}")
    return quat.from_matrix(f)


def open_framing(points, start_frame, end_frame) -> OpenFraming:
    """The two shortest framings of the polyline ``points`` (n, 3) from ``start_frame`` to
    ``end_frame`` (3x3 rotations, first column = the central-difference tangent at each end).

    Discrete: double-reflection parallel transport from the start frame, ``K`` the sum of
    turning angles between consecutive tangents, twist ``phi_i = delta K_i / K_tot``.
    """
    p = as_curve(points)
    T = tangents(p)
    qa = _frame_q(start_frame, "start_frame", T[0])
    qb = _frame_q(end_frame, "end_frame", T[-1])
    fr = discrete_parallel_transport(p, initial_normal=np.asarray(start_frame, float)[:, 1])
    q = quat.make_continuous(quat.from_matrix(fr))
    if q[0] @ qa < 0:
        q = -q
    turn = _turning(T[:-1], T[1:])
    K = np.concatenate([[0.0], np.cumsum(turn)])
    K_tot = float(K[-1])
    if not K_tot > 0:
        raise ValueError("the curve has no curvature (K_total = 0)")
    h = quat.multiply(quat.conjugate(q[-1]), qb)
    D = float(2.0 * np.arctan2(h[1], h[0]))
    out = []
    for sign, delta in ((1, D), (-1, D - 2 * np.pi * (1.0 if D > 0 else -1.0))):
        phi = delta * K / K_tot
        out.append(ClosingClass(0, float(delta), sign, phi, 0.5 * float(np.hypot(K_tot, delta)),
                                twist_quaternions(q, phi), twist_frames(fr, phi)))
    out.sort(key=lambda c: c.length)
    return OpenFraming(p, q, K, K_tot, D, tuple(out))


def minimize_open_twist(q, target, phi0=None):
    """Directly minimize the discrete S³ length ``Σ 2 asin(|q̃_{i+1} - q̃_i|/2)`` over the inner
    twists ``phi_1 .. phi_{n-2}`` with ``phi_0 = 0`` and the end pinned, ``q̃_{n-1} = target``
    (``q_{n-1}`` turned onto ``target`` about T: ``target`` must be ``q_{n-1} e^{delta i/2}``).
    scipy L-BFGS-B with a finite-difference gradient (an independent cross-check).  Returns
    ``(phi (n,), length, OptimizeResult)``."""
    from scipy.optimize import minimize

    q = np.asarray(q, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != 4 or len(q) < 3:
        raise ValueError(f"q must have shape (n, 4) with n >= 3, got {q.shape}")
    h = quat.multiply(quat.conjugate(q[-1]), np.asarray(target, dtype=np.float64))
    if np.hypot(h[2], h[3]) > 1e-9:
        raise ValueError("target is not q[-1] turned about its tangent")
    delta = float(2.0 * np.arctan2(h[1], h[0]))
    n = len(q)
    x0 = np.zeros(n - 2) if phi0 is None else np.asarray(phi0, dtype=np.float64)[1:-1]

    def length(x):
        phi = np.concatenate([[0.0], x, [delta]])
        qt = twist_quaternions(q, phi)
        return float(np.sum(2.0 * np.arcsin(np.clip(0.5 * np.linalg.norm(np.diff(qt, axis=0), axis=1), 0, 1))))

    res = minimize(length, x0, method="L-BFGS-B", options={"maxiter": 20000, "ftol": 1e-15, "gtol": 1e-10})
    return np.concatenate([[0.0], res.x, [delta]]), float(res.fun), res
