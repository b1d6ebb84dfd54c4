"""Optimal frames on a surface patch: the tangent rotation field of least Dirichlet energy
(docs/design.md §4, Part III; the tutorial's "Quaternion Curve and Surface Optimization").

With the third column fixed to the surface normal, the frames at a point form a circle (the
sliding ring): ``q = q_ref e^{theta k/2}``, ``e^{theta k/2} = (cos theta/2, 0, 0, sin theta/2)``,
turns ``e1, e2`` by ``theta`` about ``N`` and leaves ``R(q) ẑ = N`` untouched.  A frame field is
a choice of ``theta`` at every point; its quaternion map ``q: patch -> S³`` has the Dirichlet
energy ``E = ∫ |∇q|² dA`` (the surface's own gradient and area, so the parametrization does not
matter).  Since ``|∇q|² = 1/4 |omega|²`` (``omega`` the body angular velocity) and twisting by
``theta`` adds ``∇theta`` to the normal component of ``omega`` (the connection form ``A``),

    E(theta) = 1/4 ∫ (kappa_1² + kappa_2²) dA + 1/4 ∫ |A + ∇theta|² dA,

so the first term is fixed by the surface and the optimum is the Coulomb gauge
``div (A + ∇theta) = 0`` with ``(A + ∇theta)·n = 0`` on the boundary.

Discretisation: the patch is the triangulated grid of ``grid_surface`` (cells split along
``(i, j)–(i+1, j+1)``), ``q`` piecewise linear on it, whose exact Dirichlet energy is the
cotangent formula ``E = 1/2 Σ_edges (cot alpha + cot beta) |q_a - q_b|²``.  The quaternions must
be one continuous lift (sign-continuous across every edge), or ``|q_a - q_b|`` measures the
jump to ``-q``; the reference lift below is continuous and ``e^{theta k/2}`` keeps it so.  For
an edge with ``p = q̄_a q_b``, ``|q_a e_a - q_b e_b|² = 2 - 2 (p0 cos(d/2) - p3 sin(d/2))``,
``d = theta_b - theta_a``, which :func:`energy_and_gradient` uses (an XY-model energy).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import quaternion as quat
from .frames import geodesic_reference

__all__ = [
    "FramedPatch",
    "OptimalSurfaceFraming",
    "cotangent_edges",
    "dirichlet_energy",
    "energy_and_gradient",
    "grid_triangles",
    "optimize_surface_framing",
    "saddle",
    "sphere_cap",
    "twist_about_normal",
]


class FramedPatch(NamedTuple):
    """A surface patch on a parameter grid: ``points`` (nu, nv, 3), unit ``normals`` (nu, nv, 3)
    (from closed forms), and the geodesic-reference quaternions ``q_ref`` (nu, nv, 4):
    ``R(q_ref) ẑ = N``, one continuous lift (``q0 > 0``)."""

    points: np.ndarray
    normals: np.ndarray
    q_ref: np.ndarray


class OptimalSurfaceFraming(NamedTuple):
    """Result of :func:`optimize_surface_framing`: the patch, the twist ``theta`` (nu, nv) about
    N (mean zero: the energy does not change under ``theta + c``), the optimal quaternions ``q``
    and ``frames`` (nu, nv, 4) / (nu, nv, 3, 3), the energies ``energy`` (optimum) and
    ``reference_energy`` (``theta = 0``), and scipy's ``OptimizeResult``."""

    patch: FramedPatch
    theta: np.ndarray
    q: np.ndarray
    frames: np.ndarray
    energy: float
    reference_energy: float
    result: object


def _square(n: int, name: str = "n") -> np.ndarray:
    n = int(n)
    if n < 3:
        raise ValueError(f"{name} must be at least 3, got {n}")
    return np.linspace(-1.0, 1.0, n)


def _patch(points, normals) -> FramedPatch:
    q = geodesic_reference(normals, column=2).q  # q0 = |ẑ + N|/2 > 0: continuous away from N = -ẑ
    return FramedPatch(points, normals, q)


def sphere_cap(center=(0.0, 0.0, 1.0), angle: float = 0.8, n: int = 17, disc: bool = False) -> FramedPatch:
    """A patch of the unit sphere around the unit direction ``center``, normals = the points.

    The square grid ``(x, y)`` in ``[-1, 1]²`` (n x n) goes to ``x e1 + y e2`` in the tangent
    plane at ``center`` (``e1`` horizontal, ``e2 = center × e1``), scaled so the square's half
    side spans the polar angle ``angle``, and up to the sphere along the geodesic
    (``cos r · center + sin r · direction``, ``r = angle · |(x, y)|``).  ``disc=True`` first maps
    the square to the unit disc (``(x sqrt(1 - y²/2), y sqrt(1 - x²/2))``), so the patch is the
    cap of polar radius ``angle``.  The reference frame is the geodesic reference from ẑ; the
    cap must not contain ``-ẑ``.
    """
    c = np.asarray(center, dtype=np.float64)
    if c.shape != (3,) or not np.linalg.norm(c) > 0:
        raise ValueError(f"center must be a nonzero 3-vector, got {center!r}")
    if not 0 < angle < np.pi / 2:
        raise ValueError(f"angle must be in (0, pi/2), got {angle!r}")
    c = c / np.linalg.norm(c)
    e1 = np.cross((0.0, 0.0, 1.0), c)
    e1 = np.array([1.0, 0.0, 0.0]) if np.linalg.norm(e1) < 1e-12 else e1 / np.linalg.norm(e1)
    e2 = np.cross(c, e1)
    s = _square(n)
    X, Y = np.meshgrid(s, s, indexing="ij")
    if disc:
        X, Y = X * np.sqrt(1 - 0.5 * Y * Y), Y * np.sqrt(1 - 0.5 * X * X)
    rad = np.hypot(X, Y)
    r = angle * rad
    safe = np.where(rad > 0, rad, 1.0)
    d = (X / safe)[..., None] * e1 + (Y / safe)[..., None] * e2
    p = np.cos(r)[..., None] * c + np.sin(r)[..., None] * d
    p /= np.linalg.norm(p, axis=-1, keepdims=True)
    return _patch(p, p.copy())


def saddle(curvature: float = 1.0, half_width: float = 0.8, n: int = 17) -> FramedPatch:
    """The saddle ``z = c (x² - y²)/2`` over ``[-w, w]²`` (n x n), ``c`` = ``curvature`` (the
    principal curvatures at the origin are ``±c``), with its upward unit normal
    ``(-c x, c y, 1)/sqrt(1 + c² (x² + y²))``."""
    if not (np.isfinite(curvature) and np.isfinite(half_width) and half_width > 0):
        raise ValueError(f"need finite curvature and half_width > 0, got {curvature!r}, {half_width!r}")
    s = half_width * _square(n)
    X, Y = np.meshgrid(s, s, indexing="ij")
    k = float(curvature)
    p = np.stack([X, Y, 0.5 * k * (X * X - Y * Y)], axis=-1)
    nrm = np.stack([-k * X, k * Y, np.ones_like(X)], axis=-1)
    return _patch(p, nrm / np.linalg.norm(nrm, axis=-1, keepdims=True))


def grid_triangles(nu: int, nv: int) -> np.ndarray:
    """Vertex indices (2 (nu-1)(nv-1), 3) of the grid's triangles, flat index ``i nv + j``:
    ``(i,j), (i+1,j), (i+1,j+1)`` and ``(i,j), (i+1,j+1), (i,j+1)`` (as ``grid_surface``)."""
    if nu < 2 or nv < 2:
        raise ValueError(f"need nu, nv >= 2, got {nu}, {nv}")
    idx = np.arange(nu * nv).reshape(nu, nv)
    a, b = idx[:-1, :-1], idx[1:, :-1]
    c, d = idx[1:, 1:], idx[:-1, 1:]
    return np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])


def cotangent_edges(points):
    """The cotangent weights of the triangulated grid ``points`` (nu, nv, 3).

    Returns ``(edges (m, 2), weights (m,))`` over the unique edges, ``weights = 1/2 Σ cot`` of the
    angles opposite the edge (one triangle on the boundary, two inside), so that the Dirichlet
    energy of the piecewise-linear interpolant of ``f`` is ``Σ w |f_a - f_b|²``.  Raises on a
    degenerate triangle.
    """
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 3 or p.shape[2] != 3:
        raise ValueError(f"points must have shape (nu, nv, 3), got {p.shape}")
    tri = grid_triangles(*p.shape[:2])
    x = p.reshape(-1, 3)
    keys, cots = [], []
    for k in range(3):  # the angle at corner k is opposite the edge (k+1, k+2)
        o, a, b = tri[:, k], tri[:, (k + 1) % 3], tri[:, (k + 2) % 3]
        u, v = x[a] - x[o], x[b] - x[o]
        cr = np.linalg.norm(np.cross(u, v), axis=1)
        if np.any(cr <= 1e-14 * np.maximum(np.sum(u * u, 1) + np.sum(v * v, 1), 1e-300)):
            raise ValueError("points contain a degenerate triangle (zero area)")
        cots.append(np.sum(u * v, axis=1) / cr)
        keys.append(np.sort(np.stack([a, b], axis=1), axis=1))
    keys = np.concatenate(keys)
    uniq, inv = np.unique(keys, axis=0, return_inverse=True)
    w = 0.5 * np.bincount(inv.ravel(), weights=np.concatenate(cots), minlength=len(uniq))
    return uniq, w


def dirichlet_energy(q, points) -> float:
    """``Σ_edges w |q_a - q_b|²``: the Dirichlet energy of the piecewise-linear map ``q``
    (nu, nv, k) (any k: quaternions, or a vector field) on the triangulated patch ``points``.
    Signs are taken as given: pass one continuous lift."""
    q = np.asarray(q, dtype=np.float64)
    p = np.asarray(points, dtype=np.float64)
    if q.ndim != 3 or q.shape[:2] != p.shape[:2]:
        raise ValueError(f"q must have shape (nu, nv, k) matching points {p.shape[:2]}, got {q.shape}")
    e, w = cotangent_edges(p)
    f = q.reshape(-1, q.shape[-1])
    return float(np.sum(w * np.sum((f[e[:, 0]] - f[e[:, 1]]) ** 2, axis=1)))


def twist_about_normal(q, theta) -> np.ndarray:
    """``q e^{theta k/2}`` (..., 4): the frames turned by ``theta`` about their third column N."""
    q = np.asarray(q, dtype=np.float64)
    t = np.broadcast_to(np.asarray(theta, dtype=np.float64), q.shape[:-1])
    e = np.zeros(q.shape)
    e[..., 0] = np.cos(0.5 * t)
    e[..., 3] = np.sin(0.5 * t)
    return quat.multiply(q, e)


def _edge_terms(q_ref, points):
    e, w = cotangent_edges(points)
    f = np.asarray(q_ref, dtype=np.float64).reshape(-1, 4)
    pr = quat.multiply(quat.conjugate(f[e[:, 0]]), f[e[:, 1]])
    return e, w, pr[:, 0], pr[:, 3]


def energy_and_gradient(theta, q_ref, points, _terms=None):
    """``(E, dE/dtheta)`` of the twisted field ``q_ref e^{theta k/2}`` (``theta`` (nu, nv) or
    flat) on the patch ``points``; the gradient has the shape of ``theta`` and zero sum."""
    e, w, p0, p3 = _terms if _terms is not None else _edge_terms(q_ref, points)
    th = np.asarray(theta, dtype=np.float64)
    t = th.ravel()
    d = 0.5 * (t[e[:, 1]] - t[e[:, 0]])
    c, s = np.cos(d), np.sin(d)
    energy = float(np.sum(w * (2.0 - 2.0 * (p0 * c - p3 * s))))
    g_edge = w * (p0 * s + p3 * c)  # dE/dd * dd/dtheta_b
    grad = np.bincount(e[:, 1], g_edge, minlength=t.size) - np.bincount(e[:, 0], g_edge, minlength=t.size)
    return energy, grad.reshape(th.shape)


def _hessp(theta, x, terms):
    """Hessian-vector product: a weighted graph Laplacian, ``h_e = w/2 (p0 cos d - p3 sin d)``."""
    e, w, p0, p3 = terms
    d = 0.5 * (theta[e[:, 1]] - theta[e[:, 0]])
    h = 0.5 * w * (p0 * np.cos(d) - p3 * np.sin(d)) * (x[e[:, 1]] - x[e[:, 0]])
    return np.bincount(e[:, 1], h, minlength=x.size) - np.bincount(e[:, 0], h, minlength=x.size)


def optimize_surface_framing(patch: FramedPatch, theta0=None, **options) -> OptimalSurfaceFraming:
    """The twist field of least Dirichlet energy about the normals of ``patch``.

    Minimizes :func:`energy_and_gradient` over ``theta`` (nu, nv) with scipy's trust-region
    Newton-CG method (``trust-ncg``: analytic gradient, the Hessian a weighted graph
    Laplacian applied as a product; quasi-Newton stalls on its condition number ~ n²) from
    ``theta0`` (default 0: the geodesic reference).  ``options`` go to
    ``minimize``.  The frames' third columns are ``R(q_ref) ẑ`` untouched (the twist is about
    ẑ in the body), so they equal the normals to rounding.
    """
    from scipy.optimize import minimize

    shape = patch.q_ref.shape[:2]
    x0 = np.zeros(shape) if theta0 is None else np.asarray(theta0, dtype=np.float64)
    if x0.shape != shape:
        raise ValueError(f"theta0 must have shape {shape}, got {x0.shape}")
    terms = _edge_terms(patch.q_ref, patch.points)
    ref_energy, _ = energy_and_gradient(np.zeros(shape), patch.q_ref, patch.points, terms)

    m = x0.size
    # + (sum theta)² / 2m fixes the gauge theta -> theta + c (the energy's null direction), so the
    # Hessian is positive definite; it vanishes at the optimum, whose mean is then zero.
    def fun(x):
        E, g = energy_and_gradient(x, patch.q_ref, patch.points, terms)
        return E + 0.5 * x.sum() ** 2 / m, g.ravel() + x.sum() / m

    opts = {"maxiter": 200, "gtol": 1e-8}
    opts.update(options)
    res = minimize(fun, x0.ravel(), jac=True, hessp=lambda x, p: _hessp(x, p, terms) + p.sum() / m, method="trust-ncg",
                   options=opts)
    theta = res.x.reshape(shape)
    theta = theta - theta.mean()
    q = twist_about_normal(patch.q_ref, theta)
    energy, _ = energy_and_gradient(theta, patch.q_ref, patch.points, terms)
    return OptimalSurfaceFraming(patch, theta, q, quat.to_matrix(q), energy, ref_energy, res)
