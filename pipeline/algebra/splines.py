"""Interpolating and approximating curves on S³ through key quaternions (docs/design.md §4, Part II, "Splines").

Every spline takes ``keys`` of shape ``(k, 4)``, ``k >= 2``, **unit** quaternions (norm within
``projections.UNIT_ATOL`` of 1, else ValueError; they are renormalized exactly), first made sign-continuous
with ``quaternion.make_continuous`` (each key keeps its rotation; the first keeps its sign).  Every spline
returns a :class:`Spline` ``(q, t, key_index)``:

* ``q``: ``(m, 4)`` unit quaternions, sign-continuous, ``m = (k - 1) * samples_per_segment + 1``;
* ``t``: ``(m,)`` global parameter; segment ``i`` (from key ``i`` to key ``i + 1``) is ``t in [i, i + 1]``,
  sampled uniformly, so ``t = arange(m) / samples_per_segment``;
* ``key_index``: ``(k,)`` ints, ``key_index[i] = i * samples_per_segment`` is the sample at ``t = i``.
  For the interpolating schemes ``q[key_index] == keys`` (the sign-continuous keys).

Schemes: :func:`piecewise_slerp` (C⁰, a chain of great-circle arcs), :func:`squad` (Shoemake, C¹),
:func:`bezier_spline` (cubic Bézier segments evaluated by :func:`bezier_slerp`, De Casteljau with slerp, C¹),
:func:`kim_kim_shin` (cumulative cubic B-spline, C², approximating) and :func:`lerp_normalize` (the naive
contrast: interpolating but not constant speed).  Quaternion products, slerp, exp and log are those of
:mod:`pipeline.algebra.quaternion` (``exp(v) = (cos|v|, v̂ sin|v|)``, ``log`` its inverse).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from pipeline.algebra import quaternion
from pipeline.checks import as_unit

__all__ = [
    "Spline",
    "piecewise_slerp",
    "squad_tangents",
    "squad_segment",
    "squad",
    "bezier_slerp",
    "bezier_controls",
    "bezier_spline",
    "kim_kim_shin",
    "lerp_normalize",
]


class Spline(NamedTuple):
    """Samples of a curve on S³: ``q`` (m, 4), parameter ``t`` (m,), ``key_index`` (k,) (sample at ``t = i``)."""

    q: np.ndarray
    t: np.ndarray
    key_index: np.ndarray


# ----------------------------------------------------------------------------------------------
# helpers


def _keys(keys) -> np.ndarray:
    k = np.asarray(keys, dtype=np.float64)
    if k.ndim != 2 or k.shape[1] != 4:
        raise ValueError(f"keys must have shape (k, 4); got shape {k.shape}")
    if k.shape[0] < 2:
        raise ValueError(f"need at least 2 keys to interpolate; got {k.shape[0]}")
    return quaternion.make_continuous(as_unit(k, "keys", 4))


def _sampling(k: int, samples_per_segment):
    """Global parameter ``t`` (m,), segment index ``seg`` (m,), local ``u in [0, 1]`` (m,), key indices (k,)."""
    s = samples_per_segment
    if isinstance(s, (bool, np.bool_)) or not isinstance(s, (int, np.integer)) or s < 1:
        raise ValueError(f"samples_per_segment must be an int >= 1; got {samples_per_segment!r}")
    s = int(s)
    m = (k - 1) * s + 1
    idx = np.arange(m)
    seg = np.minimum(idx // s, k - 2)
    u = (idx - seg * s) / s  # the last sample is u = 1 of the last segment, exactly
    return idx / s, seg, u, np.arange(k) * s


def _result(q: np.ndarray, t: np.ndarray, key_index: np.ndarray) -> Spline:
    return Spline(quaternion.make_continuous(q), t, key_index)


def _dot(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", p, q)


def _double(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Shoemake's Double(p, q) = 2 (p·q) q - p = q p⁻¹ q: ``p`` reflected through ``q`` along their great circle."""
    return 2.0 * _dot(p, q)[..., None] * q - p


def _bisect(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Shoemake's Bisect(p, q) = (p + q) / |p + q|: the midpoint of the arc."""
    return quaternion.normalize(p + q)


# ----------------------------------------------------------------------------------------------
# piecewise slerp


def piecewise_slerp(keys, samples_per_segment: int = 32) -> Spline:
    """Great-circle arcs between consecutive keys, constant angular speed on each: C⁰ at the keys.

    ``keys``: (k, 4) unit, k >= 2.  Returns a :class:`Spline` with ``q`` of shape ``((k-1)*s + 1, 4)``.
    """
    keys = _keys(keys)
    t, seg, u, key_index = _sampling(keys.shape[0], samples_per_segment)
    return _result(quaternion.slerp(keys[seg], keys[seg + 1], u), t, key_index)


# ----------------------------------------------------------------------------------------------
# squad


def squad_tangents(keys) -> np.ndarray:
    """Shoemake's inner quadrangle points ``s_i = q_i exp(-[log(q_i⁻¹ q_{i+1}) + log(q_i⁻¹ q_{i-1})] / 4)``.

    ``keys``: (k, 4) unit, k >= 2 (made sign-continuous).  Ends: ``s_0 = q_0``, ``s_{k-1} = q_{k-1}``.
    Returns (k, 4).
    """
    q = _keys(keys)
    s = q.copy()
    if q.shape[0] > 2:
        inv = quaternion.conjugate(q[1:-1])
        lp = quaternion.log(quaternion.multiply(inv, q[2:]))
        lm = quaternion.log(quaternion.multiply(inv, q[:-2]))
        s[1:-1] = quaternion.multiply(q[1:-1], quaternion.exp(-0.25 * (lp + lm)))
    return s


def squad_segment(q_i, q_next, s_i, s_next, t) -> np.ndarray:
    """One squad segment ``slerp(slerp(q_i, q_next, t), slerp(s_i, s_next, t), 2t(1-t))``, shape ``(..., 4)``.

    ``q_i``, ``q_next``, ``s_i``, ``s_next``: unit ``(..., 4)``; ``t``: ``(...)``, in [0, 1]; all broadcast.
    Equals ``q_i`` at ``t = 0`` and ``q_next`` at ``t = 1`` (exactly).  Each slerp takes the short way, so
    ``q_i·q_next >= 0`` and ``s_i·s_next >= 0`` are expected (true for sign-continuous keys that are not
    too far apart).
    """
    a = as_unit(q_i, "q_i", 4)
    b = as_unit(q_next, "q_next", 4)
    sa = as_unit(s_i, "s_i", 4)
    sb = as_unit(s_next, "s_next", 4)
    t = np.asarray(t, dtype=np.float64)
    return quaternion.slerp(quaternion.slerp(a, b, t), quaternion.slerp(sa, sb, t), 2.0 * t * (1.0 - t))


def squad(keys, samples_per_segment: int = 32) -> Spline:
    """Shoemake's spherical quadrangle interpolation through the keys: C¹, passes through every key.

    ``keys``: (k, 4) unit, k >= 2; tangents from :func:`squad_tangents` (ends ``s = q``).
    Returns a :class:`Spline` with ``q`` of shape ``((k-1)*s + 1, 4)``.
    """
    keys = _keys(keys)
    s = squad_tangents(keys)
    t, seg, u, key_index = _sampling(keys.shape[0], samples_per_segment)
    return _result(squad_segment(keys[seg], keys[seg + 1], s[seg], s[seg + 1], u), t, key_index)


# ----------------------------------------------------------------------------------------------
# Bézier curves by De Casteljau with slerp


def bezier_slerp(control, t) -> np.ndarray:
    """Spherical Bézier curve (Shoemake 1985): De Casteljau's algorithm with slerp in place of lerp.

    ``control``: unit ``(n+1, 4)`` control polygon, ``n >= 1`` (or a stack ``(..., n+1, 4)``), made
    sign-continuous along its polygon axis; ``t``: ``(...)`` broadcasting with the stack's leading axes.
    Returns ``(..., 4)``.  Passes through the first (``t = 0``) and last (``t = 1``) control points exactly;
    the velocity at ``t = 0`` points along the arc to the second control point, with ``n`` times its length;
    reversing the polygon gives ``q(1 - t)``.  With two control points it is ``slerp``.
    """
    c = np.asarray(control, dtype=np.float64)
    if c.ndim < 2 or c.shape[-1] != 4:
        raise ValueError(f"control must have shape (n+1, 4) or (..., n+1, 4); got shape {c.shape}")
    if c.shape[-2] < 2:
        raise ValueError(f"a Bézier control polygon needs at least 2 points; got {c.shape[-2]}")
    c = quaternion.make_continuous(as_unit(c, "control", 4), axis=-2)
    t = np.asarray(t, dtype=np.float64)
    if not np.all(np.isfinite(t)):
        raise ValueError("t has non-finite entries")
    lead = np.broadcast_shapes(c.shape[:-2], t.shape)
    p = np.broadcast_to(c, lead + c.shape[-2:])
    tt = np.broadcast_to(t, lead)[..., None]
    while p.shape[-2] > 1:
        p = quaternion.slerp(p[..., :-1, :], p[..., 1:, :], tt)
    return p[..., 0, :]


def bezier_controls(keys) -> np.ndarray:
    """Cubic Bézier control polygons ``[q_i, a_i, b_{i+1}, q_{i+1}]`` of a C¹ spline through the keys, (k-1, 4, 4).

    Shoemake's construction with the Catmull-Rom scale: ``a_i = slerp(q_i, Bisect(Double(q_{i-1}, q_i),
    q_{i+1}), 1/3)``, ``b_i = Double(a_i, q_i)`` (``a_i`` reflected through ``q_i``, so the arcs
    ``b_i -> q_i -> a_i`` form one great circle with equal steps: C¹ at ``q_i``).  In R⁴ this is
    ``q_i ± (q_{i+1} - q_{i-1}) / 6``, the Bézier points of the uniform Catmull-Rom spline.  Ends: the
    missing neighbour is the reflection of the inner one (``q_{-1} = Double(q_1, q_0)``), which gives
    ``a_0 = slerp(q_0, q_1, 1/3)`` and ``b_{k-1} = Double(slerp(q_{k-1}, Double(q_{k-2}, q_{k-1}), 1/3), q_{k-1})``.
    """
    q = _keys(keys)
    prev = np.concatenate([_double(q[1], q[0])[None], q[:-1]])
    nxt = np.concatenate([q[1:], _double(q[-2], q[-1])[None]])
    a = quaternion.slerp(q, _bisect(_double(prev, q), nxt), 1.0 / 3.0)
    b = _double(a, q)
    return np.stack([q[:-1], a[:-1], b[1:], q[1:]], axis=1)


def bezier_spline(keys, samples_per_segment: int = 32) -> Spline:
    """C¹ piecewise cubic spherical Bézier curve through the keys (controls from :func:`bezier_controls`).

    ``keys``: (k, 4) unit, k >= 2.  Returns a :class:`Spline` with ``q`` of shape ``((k-1)*s + 1, 4)``.
    """
    keys = _keys(keys)
    ctrl = bezier_controls(keys)
    t, seg, u, key_index = _sampling(keys.shape[0], samples_per_segment)
    return _result(bezier_slerp(ctrl[seg], u), t, key_index)


# ----------------------------------------------------------------------------------------------
# Kim-Kim-Shin cumulative B-spline


def _cumulative_basis(u: np.ndarray):
    u2 = u * u
    u3 = u2 * u
    return (5.0 + 3.0 * u - 3.0 * u2 + u3) / 6.0, (1.0 + 3.0 * u + 3.0 * u2 - 2.0 * u3) / 6.0, u3 / 6.0


def kim_kim_shin(keys, samples_per_segment: int = 32) -> Spline:
    """Kim-Kim-Shin (1995) cumulative uniform cubic B-spline on S³, with the keys as control points: C².

    On segment ``i`` (``t = i + u``) with control points ``c_0..c_3 = q_{i-1}, q_i, q_{i+1}, q_{i+2}``:
    ``q(t) = c_0 exp(w_1 B̃1(u)) exp(w_2 B̃2(u)) exp(w_3 B̃3(u))``, ``w_j = log(c_{j-1}⁻¹ c_j)``, with
    ``B̃1 = (5+3u-3u²+u³)/6``, ``B̃2 = (1+3u+3u²-2u³)/6``, ``B̃3 = u³/6`` (the global product
    ``q_0 Π exp(w_i B̃_i(t))`` restricted to the segment, where the earlier factors are complete).
    It approximates the interior keys (it does not pass through them) and stays on S³.
    Ends: phantom control points ``q_{-1} = q_0 q_1⁻¹ q_0`` and ``q_k = q_{k-1} q_{k-2}⁻¹ q_{k-1}`` (the
    neighbour reflected through the end key), which makes the curve start exactly at ``q_0`` and end
    exactly at ``q_{k-1}``, with ``k - 1`` segments like the other schemes.
    """
    keys = _keys(keys)
    ext = np.concatenate([_double(keys[1], keys[0])[None], keys, _double(keys[-2], keys[-1])[None]])
    w = quaternion.log(quaternion.multiply(quaternion.conjugate(ext[:-1]), ext[1:]))  # (k+1, 3)
    t, seg, u, key_index = _sampling(keys.shape[0], samples_per_segment)
    b1, b2, b3 = _cumulative_basis(u)
    q = ext[seg]
    for j, b in enumerate((b1, b2, b3)):
        q = quaternion.multiply(q, quaternion.exp(w[seg + j] * b[:, None]))
    return _result(q, t, key_index)


# ----------------------------------------------------------------------------------------------
# naive contrast


def lerp_normalize(keys, samples_per_segment: int = 32) -> Spline:
    """Linear interpolation in R⁴ then normalization, per segment: interpolating, but not constant speed.

    ``keys``: (k, 4) unit, k >= 2.  The path is the same great-circle arc as slerp, traversed faster in the
    middle of each segment (the speed ratio grows with the segment's angle).
    """
    keys = _keys(keys)
    t, seg, u, key_index = _sampling(keys.shape[0], samples_per_segment)
    q = (1.0 - u)[:, None] * keys[seg] + u[:, None] * keys[seg + 1]
    return _result(quaternion.normalize(q), t, key_index)
