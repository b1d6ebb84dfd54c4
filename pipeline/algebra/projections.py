"""Projections of S³ (unit quaternions) into 3D, and their lower-dimensional analogues (docs/design.md §4, Part II).

All functions take scalar-first quaternions of shape ``(..., 4)`` and broadcast over the leading axes.

Conventions chosen here:

* **Unit input is required.**  A quaternion (or a point of S¹, S²) whose norm differs from 1 by more than
  :data:`UNIT_ATOL` raises ValueError; within the tolerance it is renormalized exactly before projecting
  (so quaternions that drifted by ~1e-12 through long products are fine).  Non-finite entries raise.
* **Spherical projection trick** (:func:`ball`): drop ``q0`` and keep its sign.  The rotation by ``theta``
  about ``n`` lands at ``sin(theta/2) n``; the identity at the centre; half turns on the unit sphere.
  Hemisphere sign: ``+1`` for ``q0 >= 0`` (northern ball, includes ``q0 = +-0``), ``-1`` for ``q0 < 0``.
* **Stereographic projection from -1** (:func:`stereographic`): ``x = q_vec / (1 + q0)``; rotation by
  ``theta`` about ``n`` -> ``tan(theta/4) n``.  Rule at the pole: ``q0 < 0`` with ``|q_vec|² == 0`` in
  float64 (``q = -1`` exactly, or within ~1e-154 of it, where ``|q_vec|²`` underflows) raises ValueError;
  every other point, however close to -1, maps to a finite point, computed as ``q_vec (1 - q0) / |q_vec|²``
  when ``q0 < 0`` (the same value on S³, without the cancellation in ``1 + q0``).
* **Gnomonic (central) projection** (:func:`gnomonic`): ``x = q_vec / q0 = tan(theta/2) n``; ``q`` and ``-q``
  give the same point (it is a chart of RP³ = SO(3)).  ``q0 = 0`` exactly (half turns: the plane at
  infinity) raises ValueError; small nonzero ``q0`` gives large finite points.
* **Log map** (:func:`log_ball`): ``log q = (theta/2) n`` with ``theta in [0, 2 pi]``: S³ fills the ball of
  radius pi (whose boundary sphere is the single point -1), the hemisphere ``q0 >= 0`` the ball of radius
  pi/2.  ``quaternion.to_rotvec``: ``theta n`` with ``theta in [0, pi]`` (``q`` flipped to ``q0 >= 0``): SO(3)
  as the ball of radius pi with antipodal boundary points glued (:func:`antipode_on_boundary`).
"""

from __future__ import annotations

import numpy as np

from pipeline.algebra import quaternion
from pipeline.checks import UNIT_ATOL, as_array, as_unit

__all__ = [
    "UNIT_ATOL",
    "ball",
    "unball",
    "circle_to_interval",
    "interval_to_circle",
    "sphere_to_discs",
    "discs_to_sphere",
    "stereographic",
    "inverse_stereographic",
    "gnomonic",
    "inverse_gnomonic",
    "log_ball",
    "exp_ball",
    "antipode_on_boundary",
]

#: Tolerance on ``| |q| - 1 |`` for inputs that must be unit (quaternions, points of S¹ and S²), and on
#: ``|x| - 1`` for points handed back to :func:`unball` and friends.


# ----------------------------------------------------------------------------------------------
# validation helpers (shared with hopf.py and splines.py)


def _hemisphere_sign(c: np.ndarray) -> np.ndarray:
    """``+1.0`` where ``c >= 0`` (``-0.0`` included), ``-1.0`` where ``c < 0``."""
    return np.where(c >= 0.0, 1.0, -1.0)


def _check_sign(sign) -> np.ndarray:
    s = np.asarray(sign, dtype=np.float64)
    if not np.all(np.abs(s) == 1.0):
        raise ValueError("sign must be +1 or -1 (the sign of the dropped coordinate)")
    return s


def _lift(x, sign, dim: int, name: str, first: bool) -> np.ndarray:
    """Inverse of dropping a coordinate: ``(..., dim-1)`` points in the closed unit ball -> S^(dim-1).

    The dropped coordinate is ``sign * sqrt(1 - |x|²)``, inserted first (``first``) or last.
    """
    x = as_array(x, name, dim - 1)
    s = _check_sign(sign)
    r2 = np.einsum("...i,...i->...", x, x)
    outside = r2 > (1.0 + UNIT_ATOL) ** 2
    if np.any(outside):
        idx = tuple(int(i) for i in np.argwhere(outside)[0])
        raise ValueError(
            f"{name} lies outside the unit ball: |{name}| = {float(np.sqrt(r2[idx])):.6g} > 1 at index {idx}"
        )
    c = s * np.sqrt(np.clip(1.0 - r2, 0.0, None))
    lead = np.broadcast_shapes(x.shape[:-1], s.shape)
    out = np.empty(lead + (dim,))
    if first:
        out[..., 0] = c
        out[..., 1:] = x
    else:
        out[..., :-1] = x
        out[..., -1] = c
    return out


# ----------------------------------------------------------------------------------------------
# the spherical projection trick: S¹ -> interval, S² -> two discs, S³ -> two balls


def ball(q):
    """Spherical projection of S³ onto the solid unit ball: ``q -> (q_vec, sign(q0))``.

    ``q``: unit quaternions ``(..., 4)``.  Returns ``(x, sign)``: ``x = (q1, q2, q3)`` of shape ``(..., 3)``
    with ``|x| <= 1`` and ``sign`` of shape ``(...)``, ``+1.0`` for ``q0 >= 0`` (northern ball), ``-1.0``
    for ``q0 < 0`` (southern).  The rotation by ``theta`` about ``n`` maps to ``sin(theta/2) n``: identity
    -> centre, half turns -> boundary sphere; ``q`` and ``-q`` map to antipodal points of opposite balls.
    """
    q = as_unit(q, "q", 4)
    return q[..., 1:].copy(), _hemisphere_sign(q[..., 0])


def unball(x, sign=1.0) -> np.ndarray:
    """Inverse of :func:`ball`: ``q = (sign * sqrt(1 - |x|²), x)``, shape ``(..., 4)``.

    ``x``: ``(..., 3)`` with ``|x| <= 1`` (up to :data:`UNIT_ATOL`, else ValueError); ``sign``: ``+-1``,
    shape broadcasting with ``x``'s leading axes.  Near the boundary sphere ``q0`` is ill-conditioned
    (``dq0 ~ eps / q0``), as for any chart that drops a coordinate.
    """
    return _lift(x, sign, 4, "x", first=True)


def circle_to_interval(p):
    """S¹ as the interval ``[-1, 1]``: ``(x, y) -> (x, sign(y))``.

    ``p``: unit vectors ``(..., 2)``.  Returns ``x`` (shape ``(...)``) and the sign of the dropped ``y``
    (``+1.0`` for ``y >= 0``, ``-1.0`` for ``y < 0``), shape ``(...)``.
    """
    p = as_unit(p, "p", 2)
    return p[..., 0].copy(), _hemisphere_sign(p[..., 1])


def interval_to_circle(x, sign=1.0) -> np.ndarray:
    """Inverse of :func:`circle_to_interval`: ``(x, sign sqrt(1 - x²))``, shape ``(..., 2)``."""
    x = np.asarray(x, dtype=np.float64)
    return _lift(x[..., None], sign, 2, "x", first=False)


def sphere_to_discs(p):
    """S² as two discs: ``(x, y, z) -> ((x, y), sign(z))``.

    ``p``: unit vectors ``(..., 3)``.  Returns the disc coordinates ``(..., 2)`` and the sign of ``z``
    (``+1.0`` upper disc for ``z >= 0``, ``-1.0`` lower), shape ``(...)``.
    """
    p = as_unit(p, "p", 3)
    return p[..., :2].copy(), _hemisphere_sign(p[..., 2])


def discs_to_sphere(xy, sign=1.0) -> np.ndarray:
    """Inverse of :func:`sphere_to_discs`: ``(x, y, sign sqrt(1 - x² - y²))``, shape ``(..., 3)``."""
    return _lift(xy, sign, 3, "xy", first=False)


# ----------------------------------------------------------------------------------------------
# stereographic and gnomonic projections


def stereographic(q) -> np.ndarray:
    """Stereographic projection from ``-1``: ``x = q_vec / (1 + q0)``, shape ``(..., 3)``.

    Rotation by ``theta`` about ``n`` -> ``tan(theta/4) n``: the identity at the origin, half turns on the
    unit sphere, ``-1`` at infinity.  Conformal; circles on S³ map to circles (or lines, for circles
    through ``-1``).  Points near ``-1`` give large finite points, accurate to rounding: for ``q0 < 0``
    the value is computed as ``q̂_vec (1 - q0) / |q_vec|`` (on S³, ``1 + q0 = |q_vec|² / (1 - q0)``),
    which neither cancels nor squares a tiny ``|q_vec|``.  ``q = -1`` raises ValueError -- precisely,
    ``q0 < 0`` with an image too far out for float64 (``|q_vec| = 0``, or below about ``1e-308``).
    """
    q = as_unit(q, "q", 4)
    w = q[..., 0]
    v = q[..., 1:]
    nv = quaternion._norm3(v)  # no squares: no underflow for tiny |q_vec|
    south = w < 0.0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        length = (1.0 - w) / nv  # |x| on the south side
        pole = south & ~np.isfinite(length)
        if np.any(pole):
            idx = tuple(int(i) for i in np.argwhere(pole)[0])
            raise ValueError(
                f"q = -1 (at index {idx}) is the projection centre: its stereographic image is at infinity"
            )
        far_side = v / nv[..., None] * length[..., None]
        near_side = v / (1.0 + w)[..., None]
    return np.where(south[..., None], far_side, near_side)


def inverse_stereographic(x) -> np.ndarray:
    """Inverse of :func:`stereographic`: ``q = ((1 - |x|²), 2 x) / (1 + |x|²)``, shape ``(..., 4)``.

    ``x``: finite points ``(..., 3)`` (non-finite entries raise ValueError; infinity is not representable).
    Outside the unit ball the same values are computed from ``t = 1/|x|`` (``q0 = (t² - 1)/(t² + 1)``,
    ``q_vec = x̂ 2t/(1 + t²)``), so points far out (``|x|`` up to the float64 maximum) come back near
    ``-1`` instead of overflowing ``|x|²``.
    """
    x = as_array(x, "x", 3)
    r = quaternion._norm3(x)
    far = r > 1.0
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        r2 = r * r
        t = 1.0 / r
        t2 = t * t
        out = np.empty(x.shape[:-1] + (4,))
        out[..., 0] = np.where(far, (t2 - 1.0) / (t2 + 1.0), (1.0 - r2) / (1.0 + r2))
        scale = np.where(far, 2.0 * t / (1.0 + t2), 2.0 / (1.0 + r2))
    out[..., 1:] = (x / np.where(far, r, 1.0)[..., None]) * scale[..., None]
    return out


def gnomonic(q) -> np.ndarray:
    """Gnomonic (central) projection ``x = q_vec / q0 = tan(theta/2) n``, shape ``(..., 3)``.

    Great circles of S³ map to straight lines; ``q`` and ``-q`` give the same point.  A half turn
    (``q0 = 0``, on the plane at infinity) raises ValueError -- precisely, any ``q0`` so small that
    ``q_vec / q0`` is beyond the largest float64.
    """
    q = as_unit(q, "q", 4)
    w = q[..., 0]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        x = q[..., 1:] / w[..., None]
    bad = ~np.isfinite(x).all(axis=-1)
    if np.any(bad):
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(
            f"q0 = {w[idx]:.3g} at index {idx}: a half turn maps to the plane at infinity under gnomonic projection"
        )
    return x


def inverse_gnomonic(x) -> np.ndarray:
    """Inverse of :func:`gnomonic` with the representative ``q0 > 0``: ``(1, x) / sqrt(1 + |x|²)``.

    Outside the unit ball it is evaluated as ``(t, x̂) / sqrt(1 + t²)`` with ``t = 1/|x|``, so
    ``|x|`` up to the float64 maximum does not overflow.
    """
    x = as_array(x, "x", 3)
    r = quaternion._norm3(x)
    far = r > 1.0
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        t = np.where(far, 1.0 / r, r)  # min(|x|, 1/|x|)
        root = np.sqrt(1.0 + t * t)
    out = np.empty(x.shape[:-1] + (4,))
    out[..., 0] = np.where(far, t, 1.0) / root
    out[..., 1:] = x / (np.where(far, r, 1.0) * root)[..., None]
    return out


# ----------------------------------------------------------------------------------------------
# log map and rotation vectors


def log_ball(q) -> np.ndarray:
    """Log map ``log q = (theta/2) n`` (``quaternion.log``), shape ``(..., 3)``, ``|x| <= pi``.

    ``theta in [0, 2 pi]`` is the angle of ``q`` taken the way ``q`` points, so the northern hemisphere
    ``q0 >= 0`` fills the ball of radius pi/2 and the southern one the shell out to radius pi; the whole
    boundary sphere ``|x| = pi`` is the single point ``-1`` (returned as ``(pi, 0, 0)``).
    """
    return quaternion.log(as_unit(q, "q", 4))


def exp_ball(x) -> np.ndarray:
    """Inverse of :func:`log_ball`: ``exp(x) = (cos|x|, x/|x| sin|x|)`` for ``|x| <= pi``, shape ``(..., 4)``.

    Points with ``|x| > pi`` (beyond :data:`UNIT_ATOL`) raise ValueError: they are outside the chart.
    """
    x = as_array(x, "x", 3)
    r = np.sqrt(np.einsum("...i,...i->...", x, x))
    if np.any(r > np.pi + UNIT_ATOL):
        raise ValueError(f"x lies outside the log ball of radius pi: max |x| = {float(r.max()):.6g}")
    return quaternion.exp(x)


def antipode_on_boundary(x, atol: float = 1e-9) -> np.ndarray:
    """The other representative of the same rotation in the rotation-vector ball, shape ``(..., 3)``.

    On the boundary sphere (``|x| >= pi - atol``) the antipode ``-x`` is the same rotation (a half turn
    about ``n`` equals one about ``-n``): the ball with glued antipodes is RP³.  Interior points have a
    unique representative and are returned unchanged.  ``|x| > pi + atol`` raises ValueError.
    """
    x = as_array(x, "x", 3)
    r = np.sqrt(np.einsum("...i,...i->...", x, x))
    if np.any(r > np.pi + atol):
        raise ValueError(f"rotation vector longer than pi: max |x| = {float(r.max()):.6g}")
    return np.where((r >= np.pi - atol)[..., None], -x, x)
