"""Surface frames and their quaternion maps (docs/design.md §4, Part III).

A surface frame is the rotation ``[e1, e2, N]`` (columns): two unit tangents and the unit normal,
right-handed (``e1 × e2 = N``).  A frame field over a parameter grid ``(u, v)`` is a map into
SO(3); its sign-continuous quaternions ``q(u, v)`` are a map into S³ (the "quaternion map" drawn
in the figures, shapes ``(nu, nv, 4)``).  It obeys

    q_u = 1/2 q (0, omega_u),     q_v = 1/2 q (0, omega_v),

with the body angular velocities ``omega_u``, ``omega_v`` (``R_u = R [omega_u]x``).
:func:`body_rates` computes them from a quaternion grid by finite differences.

Two examples with closed forms:

* :func:`sphere_geodesic_reference`: the unit sphere, ``N`` = the point, framed by the geodesic
  reference frame ``q = normalize(1 + ẑ·N, ẑ × N)`` (R(q) ẑ = N, the *third* column; see
  :func:`pipeline.algebra.frames.geodesic_reference` with ``column=2``).  In polar angle ``theta``
  and azimuth ``phi``: ``q = (cos theta/2, -sin theta/2 sin phi, sin theta/2 cos phi, 0)``, so
  ``q3 ≡ 0`` and the vector part ``(q1, q2)`` fills the unit disc of the (q1, q2) plane
  (radius ``sin theta/2``).  The north pole maps to the centre ``q = 1``; the whole rim circle
  (``q0 = 0``) is the south pole, where the frame is singular (it depends on ``phi``).
  ``omega_theta = (-sin phi, cos phi, 0)``, ``omega_phi = (-sin theta cos phi, -sin theta sin phi,
  cos theta - 1)``: the third component is the connection, whose integral round a latitude,
  ``-2 pi (1 - cos theta)``, is minus the enclosed area (the holonomy).
* :func:`torus_coordinate_frames`: the torus ``((R + r cos v) cos u, (R + r cos v) sin u, r sin v)``
  with ``e1 = x_u/|x_u|``, ``N`` outward, ``e2 = N × e1 = x_v/|x_v|``.  Its frame is
  ``R_z(u) R_y(-v) C`` with ``C = [ŷ, ẑ, x̂]``, so ``q = e^{u k/2} e^{-v j/2} c``,
  ``c = 1/2 (1, 1, 1, 1)``, ``omega_u = (0, cos v, sin v)``, ``omega_v = (-1, 0, 0)``.  The image is
  the Clifford torus ``{q : q1 q3 = q0 q2}`` = ``{|z1| = |z2| = 1/sqrt 2}`` with
  ``z1 = (q0 - q2 + i (q1 + q3))/sqrt 2``, ``z2 = (q0 + q2 + i (q1 - q3))/sqrt 2``
  (:func:`clifford_coordinates`), with angles ``arg z1 = pi/2 + (u - v)/2``, ``arg z2 = -(u + v)/2``;
  equivalently the Hopf preimage of the equator, since
  ``R(q) x̂ = e1`` is horizontal.  ``q(u + 2 pi, v) = -q(u, v) = q(u, v + 2 pi)``: one turn in u
  covers half the torus (the other half is ``-q``); ``full=True`` runs u over ``[0, 4 pi]``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import quaternion as quat

__all__ = [
    "SurfaceFraming",
    "body_rates",
    "clifford_coordinates",
    "coordinate_frames",
    "quaternion_grid",
    "sphere_geodesic_reference",
    "sphere_rates",
    "torus_coordinate_frames",
    "torus_rates",
]


class SurfaceFraming(NamedTuple):
    """A framed surface on a parameter grid: ``u`` (nu,), ``v`` (nv,), ``points`` (nu, nv, 3),
    ``frames`` (nu, nv, 3, 3) with columns ``[e1, e2, N]``, and the quaternion map ``q``
    (nu, nv, 4), smooth in both directions, ``frames = R(q)``."""

    u: np.ndarray
    v: np.ndarray
    points: np.ndarray
    frames: np.ndarray
    q: np.ndarray


def coordinate_frames(xu, xv) -> np.ndarray:
    """Frames ``[e1, e2, N]`` (..., 3, 3) from the coordinate tangents ``x_u``, ``x_v`` (..., 3).

    ``e1 = x_u/|x_u|``, ``N = x_u × x_v / |x_u × x_v|``, ``e2 = N × e1``.  Raises ValueError where
    the tangents are parallel or zero (a singular point of the parametrization)."""
    xu = np.asarray(xu, dtype=np.float64)
    xv = np.asarray(xv, dtype=np.float64)
    if xu.ndim == 0 or xu.shape[-1] != 3 or xu.shape != xv.shape:
        raise ValueError(f"x_u and x_v must have the same shape (..., 3), got {xu.shape} and {xv.shape}")
    nrm = np.cross(xu, xv)
    nn = np.linalg.norm(nrm, axis=-1)
    un = np.linalg.norm(xu, axis=-1)
    bad = ~(nn > 1e-12 * np.maximum(un * np.linalg.norm(xv, axis=-1), 1e-300))
    if bad.any():
        idx = tuple(int(i) for i in np.unravel_index(np.argmax(bad), bad.shape))
        raise ValueError(f"singular parametrization at index {idx}: x_u and x_v are parallel or zero")
    e1 = xu / un[..., None]
    n = nrm / nn[..., None]
    return np.stack([e1, np.cross(n, e1), n], axis=-1)


def quaternion_grid(frames) -> np.ndarray:
    """Quaternions (nu, nv, 4) of a frame grid (nu, nv, 3, 3), sign-continuous along the first
    column and then along every row (so smooth wherever the frame field is and the grid does
    not wind round a sign-reversing loop)."""
    f = np.asarray(frames, dtype=np.float64)
    if f.ndim != 4 or f.shape[2:] != (3, 3):
        raise ValueError(f"frames must have shape (nu, nv, 3, 3), got {f.shape}")
    q = quat.from_matrix(f)
    q[:, 0] = quat.make_continuous(q[:, 0])
    return quat.make_continuous(q, axis=1)


def body_rates(q, u, v):
    """Body angular velocities ``(omega_u, omega_v)``, each (nu, nv, 3), of a quaternion grid.

    ``q`` (nu, nv, 4) smooth (sign-continuous) unit quaternions on the grid ``u`` (nu,) x ``v``
    (nv,) (strictly increasing, at least 3 each; non-uniform allowed).  ``omega = 2 vec(q̄ dq)``
    with ``dq`` from second-order finite differences (``numpy.gradient``, second-order at the
    edges), so that ``q_u ≈ 1/2 q (0, omega_u)`` and ``q_v ≈ 1/2 q (0, omega_v)``.
    """
    q = np.asarray(q, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    if q.ndim != 3 or q.shape != (len(u), len(v), 4) or u.ndim != 1 or v.ndim != 1:
        raise ValueError(f"q must have shape (len(u), len(v), 4), got {q.shape} for u {u.shape}, v {v.shape}")
    if len(u) < 3 or len(v) < 3:
        raise ValueError("need at least 3 samples in u and in v")
    if np.any(np.diff(u) <= 0) or np.any(np.diff(v) <= 0):
        raise ValueError("u and v must be strictly increasing")
    qb = quat.conjugate(q)
    du = np.gradient(q, u, axis=0, edge_order=2)
    dv = np.gradient(q, v, axis=1, edge_order=2)
    return 2.0 * quat.multiply(qb, du)[..., 1:], 2.0 * quat.multiply(qb, dv)[..., 1:]


def _grid(a0, a1, n, name):
    n = int(n)
    if n < 2:
        raise ValueError(f"{name} needs at least 2 samples, got {n}")
    return np.linspace(a0, a1, n)


def sphere_geodesic_reference(n_theta: int = 33, n_phi: int = 65, theta_max: float = np.pi) -> SurfaceFraming:
    """The unit sphere with its geodesic-reference frame, on the grid ``theta`` in
    ``[0, theta_max]`` (u, polar angle from the north pole ẑ) x ``phi`` in ``[0, 2 pi]`` (v).

    ``q = (cos theta/2, -sin theta/2 sin phi, sin theta/2 cos phi, 0)`` (nu, nv, 4): ``R(q) ẑ = N``
    equals the point, ``q3 ≡ 0``, ``|(q1, q2)| = sin theta/2``: the unit disc in the (q1, q2)
    plane.  ``theta_max = pi`` (default) includes the rim ``q0 = 0``: the south-pole singularity,
    where the frames of different ``phi`` differ though the point and normal are the same
    (``-ẑ``).  The formula is the continuous extension of
    ``frames.geodesic_reference(N, column=2)``, which raises there.
    """
    if not 0 < theta_max <= np.pi:
        raise ValueError(f"theta_max must be in (0, pi], got {theta_max!r}")
    th = _grid(0.0, theta_max, n_theta, "theta")
    ph = _grid(0.0, 2 * np.pi, n_phi, "phi")
    T, P = np.meshgrid(th, ph, indexing="ij")
    c, s = np.cos(0.5 * T), np.sin(0.5 * T)
    q = np.stack([c, -s * np.sin(P), s * np.cos(P), np.zeros_like(T)], axis=-1)
    pts = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], axis=-1)
    return SurfaceFraming(th, ph, pts, quat.to_matrix(q), q)


def sphere_rates(theta, phi):
    """Analytic ``(omega_theta, omega_phi)`` (..., 3) of :func:`sphere_geodesic_reference`:
    ``(-sin phi, cos phi, 0)`` and ``(-sin theta cos phi, -sin theta sin phi, cos theta - 1)``."""
    th, ph = np.broadcast_arrays(np.asarray(theta, dtype=np.float64), np.asarray(phi, dtype=np.float64))
    z = np.zeros_like(th)
    w_t = np.stack([-np.sin(ph), np.cos(ph), z], axis=-1)
    w_p = np.stack([-np.sin(th) * np.cos(ph), -np.sin(th) * np.sin(ph), np.cos(th) - 1.0], axis=-1)
    return w_t, w_p


_C_TORUS = np.array([0.5, 0.5, 0.5, 0.5])  # x̂ -> ŷ, ŷ -> ẑ, ẑ -> x̂


def torus_coordinate_frames(
    R: float = 1.0, r: float = 0.4, n_u: int = 65, n_v: int = 33, full: bool = False
) -> SurfaceFraming:
    """The torus ``((R + r cos v) cos u, (R + r cos v) sin u, r sin v)`` with its coordinate
    frame ``[e1, e2, N] = [x_u/|x_u|, x_v/|x_v|, outward normal]``, on ``u`` in ``[0, 2 pi]``
    (``[0, 4 pi]`` with ``full=True``, which sweeps the whole image torus in S³) x ``v`` in
    ``[0, 2 pi]``.

    ``q = e^{u k/2} e^{-v j/2} (1/2)(1, 1, 1, 1)`` (smooth on the grid, not periodic: one turn in
    u or in v changes its sign); its image lies on the Clifford torus ``q1 q3 = q0 q2`` (see the
    module docstring and :func:`clifford_coordinates`).
    """
    if not (np.isfinite(R) and np.isfinite(r) and 0 < r < R):
        raise ValueError(f"need 0 < r < R, got R={R!r}, r={r!r}")
    u = _grid(0.0, (4 if full else 2) * np.pi, n_u, "u")
    v = _grid(0.0, 2 * np.pi, n_v, "v")
    U, V = np.meshgrid(u, v, indexing="ij")
    a = np.stack([np.cos(0.5 * U), np.zeros_like(U), np.zeros_like(U), np.sin(0.5 * U)], axis=-1)
    b = np.stack([np.cos(0.5 * V), np.zeros_like(V), -np.sin(0.5 * V), np.zeros_like(V)], axis=-1)
    q = quat.multiply(quat.multiply(a, b), _C_TORUS)
    rho = R + r * np.cos(V)
    pts = np.stack([rho * np.cos(U), rho * np.sin(U), r * np.sin(V)], axis=-1)
    return SurfaceFraming(u, v, pts, quat.to_matrix(q), q)


def torus_rates(u, v):
    """Analytic ``(omega_u, omega_v)`` (..., 3) of :func:`torus_coordinate_frames`:
    ``(0, cos v, sin v)`` and ``(-1, 0, 0)``."""
    u, v = np.broadcast_arrays(np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64))
    z = np.zeros_like(v)
    return np.stack([z, np.cos(v), np.sin(v)], axis=-1), np.stack([-np.ones_like(v), z, z], axis=-1)


def clifford_coordinates(q):
    """``(z1, z2)`` complex (...,): ``z1 = (q0 - q2 + i (q1 + q3))/sqrt 2``,
    ``z2 = (q0 + q2 + i (q1 - q3))/sqrt 2``.  An orthogonal change of coordinates of R⁴, so
    ``|z1|² + |z2|² = |q|²``; ``|z1|² - |z2|² = 2 (q1 q3 - q0 q2)`` (the z component of
    ``R(q) x̂``), and the torus map of :func:`torus_coordinate_frames` has ``|z1| = |z2| = 1/sqrt 2``."""
    q = np.asarray(q, dtype=np.float64)
    if q.ndim == 0 or q.shape[-1] != 4:
        raise ValueError(f"q must have shape (..., 4), got {q.shape}")
    q0, q1, q2, q3 = np.moveaxis(q, -1, 0)
    k = 1.0 / np.sqrt(2.0)
    return k * ((q0 - q2) + 1j * (q1 + q3)), k * ((q0 + q2) + 1j * (q1 - q3))
