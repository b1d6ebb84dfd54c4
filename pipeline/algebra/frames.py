"""Frames along space curves (docs/design.md §4, Part III), numpy only.

A *frame* at a curve sample is a 3x3 rotation matrix whose columns are
``(T, N, B)``: unit tangent, normal, binormal, right-handed (``T x N = B``).
A framing of a sampled curve is an ``(n, 3, 3)`` array, ``frames[i][:, 0]`` the
tangent at ``points[i]``.  Frames are matrices of the docs/design.md §3 convention,
so ``frames[i]`` is the ``R(q_i)`` of the frame's quaternion.

Curves are polylines ``points`` of shape ``(n, 3)``.  ``closed=True`` means the
polyline continues from ``points[-1]`` back to ``points[0]``; the first point is
*not* repeated at the end (a repeated point is reported as a zero-length
segment).

Framings (docs/design.md §4, Part III), each also as quaternions:

* discrete parallel transport (double reflection) of a polyline:
  :func:`discrete_parallel_transport`, :func:`parallel_transport_framing`;
* Frenet frames from derivatives, with an explicit rule at zero curvature:
  :func:`frenet_frames`, :func:`frenet_framing`;
* the frame ODEs as quaternion ODEs, integrated by a 4th-order Magnus method
  (one quaternion exponential per step, so ``|q| = 1`` exactly):
  :func:`frenet_ode` (``q' = (v/2) q (0, tau, 0, kappa)``) and
  :func:`parallel_transport_ode` (``q' = (v/2) q (0, 0, -k2, k1)``), on top of
  the generic :func:`integrate_rates`;
* the geodesic reference frame :func:`geodesic_reference`.

The functions returning a :class:`Framing` give ``Framing(q, frames)``: unit
quaternions ``(n, 4)``, sign-continuous along the curve (``q_i . q_{i-1} >= 0``),
and their matrices ``frames = R(q)`` ``(n, 3, 3)``.

Angular velocities: a moving frame ``R(t)`` has the *body* angular velocity
``omega`` with ``R' = R [omega]x``; its quaternion obeys ``q' = 1/2 q (0, omega)``
(:func:`quaternion_frame_equation_matrix` is that equation as ``q' = A q``).
The *world* angular velocity ``Omega = R omega`` gives ``q' = 1/2 (0, Omega) q``.
Frenet: ``omega = v (tau, 0, kappa)``; parallel transport: ``omega = v (0, -k2, k1)``,
equivalently ``Omega = T x dT/dt = x' x x'' / |x'|^2``.
"""

from __future__ import annotations

import numpy as np

from . import quaternion as quat
from .curves import KAPPA_TOL, Curve
from .integrators import check_times, integrate_rates

__all__ = [
    "Framing",
    "as_curve",
    "bishop_curvatures",
    "closing_twist",
    "discrete_parallel_transport",
    "framing_from_frames",
    "frenet_frames",
    "frenet_framing",
    "frenet_ode",
    "geodesic_reference",
    "parallel_transport_framing",
    "parallel_transport_ode",
    "perpendicular",
    "tangent_fibre",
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


def reflect(v, u):
    """Reflect rows of v in the planes with unit normals u (rows; u = 0 is identity)."""
    return v - 2.0 * np.sum(v * u, axis=-1, keepdims=True) * u


def unit_or_zero(v, eps=1e-15):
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
    u1 = unit_or_zero(p[1:] - p[:-1])  # segment directions (never zero: validated)
    t_left = reflect(t[:-1], u1)
    u2 = unit_or_zero(t[1:] - t_left)  # zero when the reflection already matches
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
    u1 = unit_or_zero(p[0] - p[-1])
    u2 = unit_or_zero(t0 - reflect(t_last, u1))
    carried = reflect(reflect(n_last, u1), u2)
    return float(np.arctan2(carried @ b0, carried @ n0))


# ----------------------------------------------------------------------------------------------
# framings as quaternions


class Framing(tuple):
    """A framing as sign-continuous unit quaternions ``q`` (n, 4) and matrices ``frames`` (n, 3, 3).

    ``frames[i] == quaternion.to_matrix(q[i])``; columns T, N, B.  A named pair (unpacks as
    ``q, frames = framing``), written by hand because this module imports numpy only.
    """

    __slots__ = ()
    _fields = ("q", "frames")

    def __new__(cls, q, frames):
        return tuple.__new__(cls, (q, frames))

    @property
    def q(self) -> np.ndarray:
        return self[0]

    @property
    def frames(self) -> np.ndarray:
        return self[1]

    def __repr__(self) -> str:
        return f"Framing(q=<{np.shape(self[0])}>, frames=<{np.shape(self[1])}>)"


def _check_frames(frames) -> np.ndarray:
    f = np.asarray(frames, dtype=np.float64)
    if f.ndim != 3 or f.shape[1:] != (3, 3):
        raise ValueError(f"frames must have shape (n, 3, 3), got {f.shape}")
    return f


def framing_from_frames(frames) -> Framing:
    """``Framing`` of rotation matrices ``frames`` (n, 3, 3): Shepperd quaternions made
    sign-continuous (the first keeps ``q0 >= 0``).  Raises ValueError for non-rotations."""
    f = _check_frames(frames)
    q = quat.make_continuous(quat.from_matrix(f))
    return Framing(q, f)


def _framing_from_q(q) -> Framing:
    q = quat.make_continuous(quat.normalize(q))
    return Framing(q, quat.to_matrix(q))


def parallel_transport_framing(points, closed: bool = False, initial_normal=None) -> Framing:
    """:func:`discrete_parallel_transport` as a :class:`Framing` (quaternions and frames)."""
    return framing_from_frames(discrete_parallel_transport(points, closed, initial_normal))


def tangent_fibre(q, angles) -> np.ndarray:
    """All frames with the same tangent: ``q (cos a/2, sin a/2, 0, 0)`` for each angle ``a``.

    ``q`` (..., 4), ``angles`` (m,) -> (..., m, 4).  Right multiplication by a rotation about
    the body x axis turns N and B about T, so every element has ``R(q) x̂ = T``: the great
    circle of admissible frames over ``T`` (the Hopf fibre; a "sliding ring").
    """
    q = np.asarray(q, dtype=np.float64)
    a = np.asarray(angles, dtype=np.float64)
    if a.ndim != 1:
        raise ValueError(f"angles must have shape (m,), got {a.shape}")
    e = np.zeros((len(a), 4))
    e[:, 0] = np.cos(0.5 * a)
    e[:, 1] = np.sin(0.5 * a)
    return quat.multiply(q[..., None, :], e)


# ----------------------------------------------------------------------------------------------
# Frenet frames


def _curve_derivs(curve, t):
    if not isinstance(curve, Curve):
        raise ValueError(f"need a Curve (pipeline.algebra.curves), got {type(curve).__name__}")
    return curve.derivatives(check_times(t))


def frenet_frames(d1, d2, *, t=None, on_zero_curvature: str = "raise", kappa_tol: float = KAPPA_TOL) -> np.ndarray:
    """Frenet frames ``(n, 3, 3)`` (columns T, N, B) from derivatives ``d1 = x'``, ``d2 = x''`` (n, 3).

    ``T = x'/|x'|``, ``B = x' × x'' / |x' × x''|``, ``N = B × T`` (N points to the centre of
    curvature).  Also callable as ``frenet_frames(curve, t)`` with a :class:`Curve`.  ``t`` (n,)
    only names parameter values in error messages (default: the sample index).

    Where the curvature vanishes (``kappa <= kappa_tol``, an inflection or a straight piece) the
    Frenet normal is undefined:

    * ``on_zero_curvature="raise"`` (default): ValueError naming the parameter value;
    * ``"hold"``: such a sample keeps the normal of the nearest preceding defined sample
      (leading ones the first defined), re-orthogonalized against its own tangent, and
      ``B = T × N``.  Elsewhere the frame is the true Frenet frame, so across an inflection
      the rule *exhibits* the Frenet flip: N changes sign (for a planar curve N is the signed
      normal times the sign of the signed curvature, and B = ±(plane normal) flips with it).
      A curve with no defined sample at all still raises.

    Never returns NaN.  Zero speed (``x' = 0``) always raises.
    """
    if isinstance(d1, Curve):
        t = check_times(d2)
        _, d1, d2, _ = d1.derivatives(t)
    if on_zero_curvature not in ("raise", "hold"):
        raise ValueError(f"on_zero_curvature must be 'raise' or 'hold', got {on_zero_curvature!r}")
    d1 = np.asarray(d1, dtype=np.float64)
    d2 = np.asarray(d2, dtype=np.float64)
    if d1.ndim != 2 or d1.shape[1] != 3 or d2.shape != d1.shape:
        raise ValueError(f"d1 and d2 must both have shape (n, 3), got {d1.shape} and {d2.shape}")
    if not (np.isfinite(d1).all() and np.isfinite(d2).all()):
        raise ValueError("derivatives must be finite")
    n = len(d1)
    label = np.arange(n, dtype=np.float64) if t is None else np.asarray(t, dtype=np.float64)
    if label.shape != (n,):
        raise ValueError(f"t must have shape ({n},), got {label.shape}")
    what = "sample" if t is None else "t ="

    v = np.linalg.norm(d1, axis=1)
    if np.any(v == 0.0):
        i = int(np.argmax(v == 0.0))
        raise ValueError(f"Frenet frame undefined at {what} {label[i]:.12g} (sample {i}): zero speed")
    T = d1 / v[:, None]
    c = np.cross(d1, d2)
    cn = np.linalg.norm(c, axis=1)
    zero = cn / v**3 <= kappa_tol
    if zero.any():
        i = int(np.argmax(zero))
        if on_zero_curvature == "raise" or zero.all():
            raise ValueError(
                f"Frenet frame undefined at {what} {label[i]:.12g} (sample {i}): zero curvature "
                f"(kappa = {cn[i] / v[i] ** 3:.3g} <= {kappa_tol:g}); use on_zero_curvature='hold' "
                "or a parallel-transport framing"
            )
    B = np.zeros_like(T)
    B[~zero] = c[~zero] / cn[~zero, None]
    N = np.cross(B, T)
    if zero.any():
        idx = np.arange(n)
        last = np.maximum.accumulate(np.where(~zero, idx, -1))
        first = int(np.argmax(~zero))
        src = np.where(last < 0, first, last)[zero]
        held = N[src]
        tz = T[zero]
        held = held - np.sum(held * tz, axis=1, keepdims=True) * tz
        hn = np.linalg.norm(held, axis=1)
        if np.any(hn < 1e-9):
            j = int(np.flatnonzero(zero)[np.argmax(hn < 1e-9)])
            raise ValueError(f"cannot hold the normal at {what} {label[j]:.12g}: the tangent turned onto it")
        N[zero] = held / hn[:, None]
        B[zero] = np.cross(tz, N[zero])
    return np.stack([T, N, B], axis=2)


def frenet_framing(curve, t, on_zero_curvature: str = "raise", kappa_tol: float = KAPPA_TOL) -> Framing:
    """Analytic Frenet frames of a :class:`Curve` at ``t`` (n,) as a :class:`Framing`.

    At a Frenet flip (``"hold"`` across an inflection) consecutive quaternions differ by a half
    turn about T, which no sign choice removes: ``q_i . q_{i+1} ≈ 0`` there.
    """
    f = frenet_frames(curve, t, on_zero_curvature=on_zero_curvature, kappa_tol=kappa_tol)
    return framing_from_frames(f)


def bishop_curvatures(frames, d1, d2):
    """Bishop curvatures ``(k1, k2)`` (each (n,)) of a framing ``frames`` (n, 3, 3) of a curve
    with derivatives ``d1, d2`` (n, 3): ``k_i = x'' · N_i / |x'|²``, so that
    ``T' = v (k1 N1 + k2 N2)``.  For a parallel-transport framing ``k1 = kappa cos theta``,
    ``k2 = kappa sin theta`` with the Frenet normal ``N = cos theta N1 + sin theta N2``."""
    f = _check_frames(frames)
    d1 = np.asarray(d1, dtype=np.float64)
    d2 = np.asarray(d2, dtype=np.float64)
    v2 = np.sum(d1 * d1, axis=1)
    return np.sum(d2 * f[:, :, 1], axis=1) / v2, np.sum(d2 * f[:, :, 2], axis=1) / v2


def _initial_frame(T0, initial_normal) -> np.ndarray:
    if initial_normal is None:
        r0 = perpendicular(T0)
    else:
        r0 = np.asarray(initial_normal, dtype=np.float64)
        if r0.shape != (3,) or not np.isfinite(r0).all():
            raise ValueError(f"initial_normal must be a finite 3-vector, got {initial_normal!r}")
        r0 = r0 - (r0 @ T0) * T0
        nr = np.linalg.norm(r0)
        if nr < 1e-9 * max(1.0, float(np.linalg.norm(initial_normal))):
            raise ValueError("initial_normal is parallel to the first tangent")
        r0 = r0 / nr
    return np.stack([T0, r0, np.cross(T0, r0)], axis=1)


def frenet_ode(curve, t, q0=None, substeps: int = 8) -> Framing:
    """Frenet frames of a :class:`Curve` by integrating ``q' = (v/2) q (0, tau, 0, kappa)``.

    ``t`` (n,) strictly increasing; ``q0`` (4,) the start frame (default: the analytic Frenet
    frame at ``t[0]``).  :func:`integrate_rates` (body frame, ``omega = v (tau, 0, kappa)``,
    ``|q'| = (v/2) sqrt(kappa² + tau²)``) with ``substeps`` Magnus steps per interval.  The
    torsion must be defined on the way (nonzero curvature), else ValueError.
    """
    t = check_times(t)
    _curve_derivs(curve, t[:1])

    def rate(s):
        _, d1, d2, d3 = curve.derivatives(s)
        v = np.linalg.norm(d1, axis=1)
        kappa = np.linalg.norm(np.cross(d1, d2), axis=1) / v**3
        if np.any(kappa <= KAPPA_TOL):
            i = int(np.argmax(kappa <= KAPPA_TOL))
            raise ValueError(f"Frenet ODE undefined at t = {s[i]:.12g}: zero curvature (torsion undefined)")
        c = np.cross(d1, d2)
        tau = np.sum(c * d3, axis=1) / np.sum(c * c, axis=1)
        return v[:, None] * np.stack([tau, np.zeros_like(tau), kappa], axis=1)

    if q0 is None:
        q0 = quat.from_matrix(frenet_frames(curve, t[:1])[0])
    return _framing_from_q(integrate_rates(rate, t, q0, substeps, frame="body"))


def parallel_transport_ode(curve, t, initial_normal=None, substeps: int = 8) -> Framing:
    """Parallel-transport (Bishop) frames of a :class:`Curve` from its quaternion ODE.

    The Bishop equation ``q' = (v/2) q (0, 0, -k2, k1)`` (body angular velocity
    ``v (0, -k2, k1)``, ``k1 = kappa cos theta``, ``k2 = kappa sin theta``, ``theta' = v tau``)
    is the same ODE as ``q' = 1/2 (0, Omega) q`` with the world angular velocity
    ``Omega = T × dT/dt = x' × x'' / |x'|²`` (``R(q) (0, -k2, k1) v = Omega``), which needs
    no torsion and is smooth through inflections; that form is integrated
    (:func:`integrate_rates`, 4th-order Magnus, ``substeps`` steps per interval of ``t``).
    ``|q'| = v kappa / 2``.  Start frame ``(T(t0), N0, T × N0)`` with ``N0`` from
    ``initial_normal`` (projected perpendicular to T) or ``perpendicular(T(t0))``.
    """
    t = check_times(t)
    _, d1, _, _ = _curve_derivs(curve, t[:1])
    T0 = d1[0] / np.linalg.norm(d1[0])
    q0 = quat.from_matrix(_initial_frame(T0, initial_normal))

    def rate(s):
        d1 = curve.derivative(s, 1)
        d2 = curve.derivative(s, 2)
        return np.cross(d1, d2) / np.sum(d1 * d1, axis=1)[:, None]

    return _framing_from_q(integrate_rates(rate, t, q0, substeps, frame="world"))


# ----------------------------------------------------------------------------------------------
# geodesic reference frame

#: Fixed quaternions taking the body axis ``e_column`` onto ẑ: column 0 (x -> z, y -> x, z -> y),
#: column 1 (x -> y, y -> z, z -> x), column 2 (identity).
_COLUMN_TO_Z = {
    0: np.array([0.5, -0.5, -0.5, -0.5]),
    1: np.array([0.5, 0.5, 0.5, 0.5]),
    2: np.array([1.0, 0.0, 0.0, 0.0]),
}


def _min_rotation(r: np.ndarray, d: np.ndarray) -> np.ndarray:
    """``normalize(1 + r.d, r × d)`` for unit r, d, with ``1 + r.d`` as ``|r + d|²/2`` (accurate
    near the antipode); caller ensures ``d != -r``."""
    q = np.empty(d.shape[:-1] + (4,))
    s = r + d
    q[..., 0] = 0.5 * np.einsum("...i,...i->...", s, s)
    q[..., 1:] = np.cross(r, d)
    return quat.normalize(q)


def geodesic_reference(directions, ref=(0.0, 0.0, 1.0), column: int = 0, atol: float = 1e-9) -> Framing:
    """Geodesic reference frames: the minimal rotation from ``ref`` to each direction.

    ``directions`` (..., 3) (any nonzero lengths; for a curve its tangents (n, 3)), ``ref`` (3,),
    ``column`` the column of ``R(q)`` that must equal the direction: 0 for curves (T is the first
    column), 2 for surfaces (the normal of ``[e1, e2, N]``).  Returns ``Framing(q, frames)`` with
    ``q`` (..., 4), ``frames`` (..., 3, 3) and ``frames[..., :, column] == direction``::

        q(d) = normalize(1 + ref·d, ref × d) * q_fix,

    ``q_fix`` a fixed rotation taking ``e_column`` to ``ref``.  For the default ``ref = ẑ``:
    ``column=2``: ``q_fix = 1``, so ``q = normalize(1 + ẑ·d, ẑ × d)`` exactly as in docs/design.md §4
    (``q3 ≡ 0``); ``column=0``: ``q_fix = 1/2 (1, -1, -1, -1)`` (x̂ -> ẑ, ŷ -> x̂, ẑ -> ŷ), so
    ``(T, N, B) = R_min (ẑ, x̂, ŷ)``: the curve frame at ``T = ẑ`` is ``(ẑ, x̂, ŷ)``.  (For
    another ``ref``, ``q_fix = q_min(ẑ -> ref) * [that fixed quaternion]``, with a half turn
    about x̂ when ``ref = -ẑ``.)

    The first factor has ``q0 = |ref + d|/2 >= 0`` and is continuous in ``d``, so no sign flips
    are needed away from the singular direction ``d = -ref``, where every frame is equally
    minimal: a direction within ``atol`` (in ``|ref + d|``) of it raises ValueError naming its
    index.
    """
    if column not in _COLUMN_TO_Z:
        raise ValueError(f"column must be 0, 1 or 2, got {column!r}")
    d = np.asarray(directions, dtype=np.float64)
    if d.ndim == 0 or d.shape[-1] != 3:
        raise ValueError(f"directions must have shape (..., 3), got {d.shape}")
    dn = np.linalg.norm(d, axis=-1)
    bad = ~np.isfinite(dn) | (dn == 0.0)
    if bad.any():
        raise ValueError(f"directions must be finite and nonzero; index {np.unravel_index(np.argmax(bad), bad.shape)}")
    d = d / dn[..., None]
    r = np.asarray(ref, dtype=np.float64)
    if r.shape != (3,) or not np.isfinite(r).all() or not np.linalg.norm(r) > 0:
        raise ValueError(f"ref must be a finite nonzero 3-vector, got {ref!r}")
    r = r / np.linalg.norm(r)
    gap = np.linalg.norm(d + r, axis=-1)
    sing = gap <= atol
    if sing.any():
        idx = np.unravel_index(np.argmax(sing), sing.shape)
        raise ValueError(
            f"geodesic reference frame singular at index {tuple(int(i) for i in idx)}: the direction "
            f"is -ref = {-r} (|d + ref| = {gap[idx]:.3g} <= {atol:g})"
        )
    z = np.array([0.0, 0.0, 1.0])
    if np.linalg.norm(r + z) <= 1e-12:
        q_ref = np.array([0.0, 1.0, 0.0, 0.0])
    else:
        q_ref = _min_rotation(z, r)
    q_fix = quat.multiply(q_ref, _COLUMN_TO_Z[column])
    q = quat.multiply(_min_rotation(r, d), q_fix)
    return Framing(q, quat.to_matrix(q))
