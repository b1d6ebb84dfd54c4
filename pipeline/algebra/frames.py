"""Frames along space curves (DESIGN.md §4, Part III), numpy only.

A *frame* at a curve sample is a 3x3 rotation matrix whose columns are
``(T, N, B)``: unit tangent, normal, binormal, right-handed (``T x N = B``).
A framing of a sampled curve is an ``(n, 3, 3)`` array, ``frames[i][:, 0]`` the
tangent at ``points[i]``.  Frames are matrices of the DESIGN.md §3 convention,
so ``frames[i]`` is the ``R(q_i)`` of the frame's quaternion.

Curves are polylines ``points`` of shape ``(n, 3)``.  ``closed=True`` means the
polyline continues from ``points[-1]`` back to ``points[0]``; the first point is
*not* repeated at the end (a repeated point is reported as a zero-length
segment).

This module starts with discrete parallel transport (the rotation-minimizing,
"Bishop" framing); Frenet frames, the geodesic reference frame and optimal
closed framings build on the same conventions.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "as_curve",
    "closing_twist",
    "discrete_parallel_transport",
    "perpendicular",
    "tangents",
    "twist_frames",
]

# A segment shorter than this fraction of the curve's size counts as zero length.
_ZERO_SEGMENT = 1e-12


def as_curve(points, closed: bool = False) -> np.ndarray:
    """Validate a sampled curve and return it as a float64 ``(n, 3)`` array.

    Raises ValueError for a wrong shape, fewer than 2 points (3 when closed),
    non-finite coordinates, or a zero-length segment (zero speed: two equal
    consecutive points, or for a closed curve a last point equal to the first),
    naming the offending index.
    """
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (n, 3), got {p.shape}")
    n = len(p)
    need = 3 if closed else 2
    if n < need:
        kind = "a closed" if closed else "an open"
        raise ValueError(f"{kind} curve needs at least {need} points, got {n}")
    bad = ~np.isfinite(p).all(axis=1)
    if bad.any():
        raise ValueError(f"points must be finite; point {int(np.argmax(bad))} is {p[bad][0]}")
    seg = np.diff(p, axis=0, append=p[:1]) if closed else np.diff(p, axis=0)
    length = np.linalg.norm(seg, axis=1)
    scale = max(1.0, float(np.abs(p).max()))
    zero = length <= _ZERO_SEGMENT * scale
    if zero.any():
        i = int(np.argmax(zero))
        j = (i + 1) % n
        hint = " (a closed curve must not repeat its first point)" if closed and j == 0 else ""
        raise ValueError(f"zero speed: points {i} and {j} coincide (zero-length segment {i}){hint}")
    return p


def perpendicular(v) -> np.ndarray:
    """A deterministic unit vector perpendicular to ``v`` (shape (3,)).

    The world axis least aligned with ``v`` (ties broken x, then y, then z),
    with its component along ``v`` removed: for ``v = z`` it is ``x``.
    """
    v = np.asarray(v, dtype=np.float64)
    norm = np.linalg.norm(v)
    if v.shape != (3,) or not np.isfinite(norm) or norm == 0.0:
        raise ValueError(f"need a finite non-zero 3-vector, got {v!r}")
    v = v / norm
    e = np.eye(3)[int(np.argmin(np.abs(v)))]
    w = e - (e @ v) * v
    return w / np.linalg.norm(w)


def tangents(points, closed: bool = False) -> np.ndarray:
    """Unit tangents ``(n, 3)`` of a sampled curve by central differences.

    Interior samples use ``p[i+1] - p[i-1]``; the ends of an open curve use the
    one-sided differences ``p[1] - p[0]`` and ``p[-1] - p[-2]``; a closed curve
    wraps around.  Raises ValueError (see ``as_curve``) for bad input, and when
    the central difference vanishes (the curve doubles back on itself at i).
    """
    p = as_curve(points, closed)
    if closed:
        d = np.roll(p, -1, axis=0) - np.roll(p, 1, axis=0)
    else:
        d = np.empty_like(p)
        d[1:-1] = p[2:] - p[:-2]
        d[0] = p[1] - p[0]
        d[-1] = p[-1] - p[-2]
    length = np.linalg.norm(d, axis=1)
    scale = max(1.0, float(np.abs(p).max()))
    zero = length <= _ZERO_SEGMENT * scale
    if zero.any():
        i = int(np.argmax(zero))
        raise ValueError(f"tangent undefined at point {i}: the curve doubles back on itself there")
    return d / length[:, None]


def _reflect(v, u):
    """Reflect rows of v in the planes with unit normals u (rows; u = 0 is identity)."""
    return v - 2.0 * np.sum(v * u, axis=-1, keepdims=True) * u


def _unit_or_zero(v, eps=1e-15):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.where(n > eps, v / np.where(n > eps, n, 1.0), 0.0)


def discrete_parallel_transport(points, closed: bool = False, initial_normal=None) -> np.ndarray:
    """Rotation-minimizing frames ``(n, 3, 3)`` (columns T, N, B) along a polyline.

    The double-reflection method (Wang, Jüttler, Zheng, Liu, "Computation of
    rotation minimizing frames", ACM TOG 27(1), 2008): frame i+1 is frame i
    reflected in the plane bisecting the segment ``p[i] -> p[i+1]``, then in the
    plane that takes the reflected tangent onto ``T[i+1]``.  Tangents come from
    ``tangents(points, closed)``.  The error in the rotation-minimizing property
    is O(h^2) per step (h the sample spacing), and it is exact for planar curves
    (the plane normal is transported unchanged).

    initial_normal: a vector not parallel to ``T[0]``; its component
    perpendicular to ``T[0]`` becomes ``N[0]``.  Default: ``perpendicular(T[0])``.

    For ``closed=True`` the frames are the transport from ``p[0]`` once around
    to ``p[-1]``; they generally do *not* close up: ``closing_twist`` measures by
    how much (``-∫τ ds`` mod 2π for a smooth curve).
    """
    p = as_curve(points, closed)
    t = tangents(p, closed)
    if initial_normal is None:
        r0 = perpendicular(t[0])
    else:
        r0 = np.asarray(initial_normal, dtype=np.float64)
        if r0.shape != (3,) or not np.isfinite(r0).all():
            raise ValueError(f"initial_normal must be a finite 3-vector, got {initial_normal!r}")
        r0 = r0 - (r0 @ t[0]) * t[0]
        norm = np.linalg.norm(r0)
        if norm < 1e-9 * max(1.0, float(np.linalg.norm(initial_normal))):
            raise ValueError("initial_normal is parallel to the first tangent")
        r0 = r0 / norm

    # The two mirror normals of every step do not depend on the normal being
    # transported, so they are computed for all steps at once.
    u1 = _unit_or_zero(p[1:] - p[:-1])  # segment directions (never zero: validated)
    t_left = _reflect(t[:-1], u1)
    u2 = _unit_or_zero(t[1:] - t_left)  # zero when the reflection already matches
    r = np.empty_like(p)
    r[0] = r0
    # The recursion itself is sequential: two 3-vector reflections per step.
    a1, a2 = u1.tolist(), u2.tolist()
    x, y, z = r0
    for i in range(len(p) - 1):
        ax, ay, az = a1[i]
        s = 2.0 * (x * ax + y * ay + z * az)
        x, y, z = x - s * ax, y - s * ay, z - s * az
        bx, by, bz = a2[i]
        s = 2.0 * (x * bx + y * by + z * bz)
        x, y, z = x - s * bx, y - s * by, z - s * bz
        r[i + 1] = (x, y, z)

    # Remove accumulated rounding: N exactly perpendicular to T, unit length.
    r -= np.sum(r * t, axis=1, keepdims=True) * t
    r /= np.linalg.norm(r, axis=1, keepdims=True)
    b = np.cross(t, r)
    return np.stack([t, r, b], axis=2)


def twist_frames(frames, angles) -> np.ndarray:
    """Rotate each frame about its own tangent: ``(n, 3, 3)``.

    ``angles`` (scalar or shape (n,)), radians, right-hand rule about T:
    ``N' = cos a N + sin a B``, ``B' = -sin a N + cos a B``; T is unchanged.
    """
    f = np.asarray(frames, dtype=np.float64)
    if f.ndim != 3 or f.shape[1:] != (3, 3):
        raise ValueError(f"frames must have shape (n, 3, 3), got {f.shape}")
    a = np.broadcast_to(np.asarray(angles, dtype=np.float64), (len(f),))
    c, s = np.cos(a)[:, None], np.sin(a)[:, None]
    t, n, b = f[:, :, 0], f[:, :, 1], f[:, :, 2]
    return np.stack([t, c * n + s * b, c * b - s * n], axis=2)


def closing_twist(points, frames) -> float:
    """Angle in (-π, π] by which a framing of a closed curve fails to close.

    Frame ``n-1`` is carried across the closing segment ``p[-1] -> p[0]`` by one
    double-reflection step; the result is frame 0 rotated about ``T[0]`` by the
    returned angle (right-hand rule: positive turns N towards B).  For
    ``discrete_parallel_transport(points, closed=True)`` this is the holonomy,
    ``-∫τ ds`` (mod 2π) for a smooth curve; it is 0 for a planar curve.
    """
    p = as_curve(points, closed=True)
    f = np.asarray(frames, dtype=np.float64)
    if f.shape != (len(p), 3, 3):
        raise ValueError(f"frames must have shape ({len(p)}, 3, 3), got {f.shape}")
    t_last, n_last = f[-1, :, 0], f[-1, :, 1]
    t0, n0, b0 = f[0, :, 0], f[0, :, 1], f[0, :, 2]
    u1 = _unit_or_zero(p[0] - p[-1])
    u2 = _unit_or_zero(t0 - _reflect(t_last, u1))
    carried = _reflect(_reflect(n_last, u1), u2)
    return float(np.arctan2(carried @ b0, carried @ n0))
