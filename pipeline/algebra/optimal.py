"""Optimal framing of closed curves (docs/design.md §4, Part III; Hanson's "quaternion Gauss map").

The length on S³ of a framing ``q(s) = q_PT(s) (cos phi/2, sin phi/2, 0, 0)`` (parallel
transport twisted by ``phi`` about T) is ``1/2 ∫ sqrt(kappa² + phi'²) v ds`` (``s`` the parameter,
``v`` the speed, ``phi'`` per unit arc length).  Parallel transport
(``phi = 0``, length ``K_tot/2``, ``K(s) = ∫₀ˢ kappa v ds``) is the shortest framing of an open
curve.  A closed curve's parallel transport misses closure by a rotation ``Delta`` about the
tangent, ``Delta ≡ -∫ tau ds (mod 2 pi)``.  Closing twists ``phi(L) = -Delta_n``,
``Delta_n = Delta + 2 pi n``, are shortest when the twist grows with the accumulated curvature:

    phi(s) = -Delta_n K(s) / K_tot,      length = 1/2 sqrt(K_tot² + Delta_n²).

On S³ the transported end is ``q_PT(0) h`` with the holonomy ``h = (cos D/2, sin D/2, 0, 0)``,
``D ≡ Delta (mod 2 pi)`` but known mod 4 pi; the twisted end is ``q_PT(0) (cos (D - Delta_n)/2, ...)``,
so the framing closes at ``+q(0)`` when ``Delta_n ≡ D (mod 4 pi)`` and at ``-q(0)`` when
``Delta_n ≡ D + 2 pi (mod 4 pi)``: the two classes (the two homotopy classes of closed frame
loops, SO(3) = RP³).  The rule needs the lift ``D``, not ``Delta`` mod 2 pi: a circle and
Viviani's curve both have ``Delta = 0``, but ``D = 2 pi`` and ``D = 0``, so with ``Delta_n = 0``
(``n = 0``) the circle closes at ``-q(0)`` and Viviani's curve at ``+q(0)``.  Arc length enters
through the speed ``v``: ``K(s) = ∫ kappa v ds``, ``Delta ≡ -∫ tau v ds``, and ``phi'`` in the
length is ``dphi/ds / v``, the twist per unit arc length.
:func:`optimal_framing` returns the shortest framing of each class; :func:`minimize_closing_twist`
cross-checks the closed form by minimizing the discrete S³ length numerically (scipy).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import quaternion as quat
from .curves import Curve
from .frames import (
    Framing,
    as_curve,
    discrete_parallel_transport,
    framing_from_frames,
    parallel_transport_ode,
    reflect,
    tangents,
    twist_frames,
    unit_or_zero,
)

__all__ = [
    "ClosingClass",
    "OptimalFraming",
    "discrete_s3_length",
    "minimize_closing_twist",
    "optimal_framing",
    "twist_quaternions",
]


class ClosingClass(NamedTuple):
    """The shortest closed framing of one class.

    ``n``: the winding with ``delta = Delta + 2 pi n`` (``Delta`` the principal defect);
    ``sign``: +1 if the sign-continuous quaternions close at ``+q(0)``, -1 at ``-q(0)``;
    ``twist`` (n_samples,): ``phi_i = -delta K_i / K_tot`` about T; ``length``:
    ``1/2 sqrt(K_tot² + delta²)``; ``q`` (n_samples, 4) and ``frames`` (n_samples, 3, 3).
    """

    n: int
    delta: float
    sign: int
    twist: np.ndarray
    length: float
    q: np.ndarray
    frames: np.ndarray


class OptimalFraming(NamedTuple):
    """Result of :func:`optimal_framing`.

    ``points`` (n, 3) and ``t`` (n,) the samples (``t`` is the sample index for a polyline);
    ``parallel`` the parallel-transport :class:`Framing`; ``defect`` ``Delta`` in (-pi, pi],
    the rotation about T from the start frame to the transported end frame (right-hand rule);
    ``holonomy`` (4,) ``q(0)⁻¹ q_end`` on S³ (``(cos D/2, sin D/2, 0, 0)``, ``D`` in (-2 pi, 2 pi]);
    ``K`` (n,) the accumulated curvature at the samples (``K[0] = 0``), ``K_total`` once round;
    ``classes`` the two :class:`ClosingClass` es, shortest first.
    """

    points: np.ndarray
    t: np.ndarray
    parallel: Framing
    defect: float
    holonomy: np.ndarray
    K: np.ndarray
    K_total: float
    classes: tuple

    def closing(self, sign: int) -> ClosingClass:
        """The class that closes at ``sign * q(0)`` (sign = +1 or -1)."""
        for c in self.classes:
            if c.sign == sign:
                return c
        raise ValueError(f"sign must be +1 or -1, got {sign!r}")


def twist_quaternions(q, angles) -> np.ndarray:
    """``q_i (cos phi_i/2, sin phi_i/2, 0, 0)``: frames turned by ``phi_i`` about their T.

    ``q`` (n, 4), ``angles`` (n,) or scalar; the quaternion form of
    :func:`pipeline.algebra.frames.twist_frames`."""
    q = np.asarray(q, dtype=np.float64)
    a = np.broadcast_to(np.asarray(angles, dtype=np.float64), q.shape[:-1])
    e = np.zeros(q.shape)
    e[..., 0] = np.cos(0.5 * a)
    e[..., 1] = np.sin(0.5 * a)
    return quat.multiply(q, e)


def _pair_angles(a, b):
    """S³ geodesic distance ``2 asin(|b - a|/2) = arccos(a.b)`` row-wise (signed: no flip)."""
    return 2.0 * np.arctan2(np.linalg.norm(b - a, axis=-1), np.linalg.norm(b + a, axis=-1))


def discrete_s3_length(qs, closed: bool = False) -> float:
    """Geodesic length on S³ of the polygon through unit quaternions ``qs`` (n, 4).

    Each step contributes ``arccos |q_i . q_{i+1}|`` (computed as ``2 atan2(|b - a|, |b + a|)``
    after flipping ``b`` to ``a.b >= 0``), i.e. half the rotation angle between neighbouring
    frames; for a sign-continuous sequence it is the plain polygon length on S³.  ``closed``
    adds the step from ``q[-1]`` back to ``q[0]`` (with the same flip, so it does not matter
    at which sign the sequence closes).
    """
    q = np.asarray(qs, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != 4 or len(q) < 2:
        raise ValueError(f"qs must have shape (n, 4) with n >= 2, got {q.shape}")
    b = np.concatenate([q[1:], q[:1]]) if closed else q[1:]
    a = q[: len(b)]
    b = np.where(np.sum(a * b, axis=1, keepdims=True) < 0.0, -b, b)
    return float(np.sum(_pair_angles(a, b)))


def _gauss_legendre_cumulative(f, t, period, order=8):
    """``∫_{t_0}^{t_i} f`` at the samples and the total over the period (t_n = t_0 + period)."""
    edges = np.append(t, t[0] + period)
    x, w = np.polynomial.legendre.leggauss(order)
    a, b = edges[:-1], edges[1:]
    mid, half = 0.5 * (a + b), 0.5 * (b - a)
    nodes = mid[:, None] + half[:, None] * x[None, :]
    vals = f(nodes.ravel()).reshape(nodes.shape)
    per = half * (vals @ w)
    cum = np.concatenate([[0.0], np.cumsum(per)])
    return cum[:-1], float(cum[-1])


def _classes(q_pt, frames, D, K, K_tot):
    """The two shortest closing classes for the lifted holonomy angle ``D`` in (-2 pi, 2 pi]."""
    Delta = float(np.angle(np.exp(1j * D)))  # principal value in (-pi, pi]
    j = int(round((D - Delta) / (2 * np.pi)))  # D = Delta + 2 pi j
    out = []
    for sign, m in ((1, 0), (-1, -1 if D > 0 else 1)):
        delta = D + 2 * np.pi * m
        phi = -delta * K / K_tot
        q = twist_quaternions(q_pt, phi)
        out.append(
            ClosingClass(
                n=j + m,
                delta=float(delta),
                sign=sign,
                twist=phi,
                length=0.5 * float(np.hypot(K_tot, delta)),
                q=q,
                frames=twist_frames(frames, phi),
            )
        )
    out.sort(key=lambda c: c.length)
    return tuple(out)


def optimal_framing(curve, n: int | None = None, initial_normal=None, substeps: int = 8) -> OptimalFraming:
    """Parallel transport, its closure defect and the two optimal closing classes of a closed curve.

    ``curve`` is a closed :class:`Curve` (then ``n`` samples over the period, without the end
    point; the frames come from :func:`parallel_transport_ode` and ``K`` from Gauss–Legendre
    quadrature of ``v kappa``, so the results are accurate to ~1e-10), or a closed polyline
    (n, 3) (the first point not repeated; discrete parallel transport by double reflection,
    ``K`` the sum of the turning angles between consecutive central-difference tangents,
    ``Delta`` from one more transport step across the closing segment).
    ``initial_normal`` sets ``N(0)`` (default ``perpendicular(T(0))``).

    The two classes: ``sign = +1`` with ``delta = D`` (``|D| <= 2 pi``, the holonomy angle on
    S³) and ``sign = -1`` with ``delta = D - 2 pi sign(D)`` (for ``D = 0`` exactly, ``+2 pi``:
    the two directions tie).  One of them has ``|delta| <= pi``: the overall optimum.
    """
    if isinstance(curve, Curve):
        if not curve.closed:
            raise ValueError(f"{curve.name} is not a closed curve (no period)")
        if n is None:
            raise ValueError("n (the number of samples) is required for a Curve")
        t = curve.parameters(int(n))
        points = curve(t)
        ext = parallel_transport_ode(curve, np.append(t, t[0] + curve.period), initial_normal, substeps)
        pt = Framing(ext.q[:-1], ext.frames[:-1])
        q_end = ext.q[-1]
        K, K_tot = _gauss_legendre_cumulative(
            lambda s: curve.speed(s) * curve.curvature(s), t, curve.period
        )
    else:
        points = as_curve(curve, closed=True)
        t = np.arange(len(points), dtype=np.float64)
        pt = framing_from_frames(discrete_parallel_transport(points, closed=True, initial_normal=initial_normal))
        # carry the last frame across the closing segment (as in frames.closing_twist)
        f_last = pt.frames[-1]
        u1 = unit_or_zero(points[0] - points[-1])
        u2 = unit_or_zero(pt.frames[0, :, 0] - reflect(f_last[:, 0], u1))
        carried = np.stack([reflect(reflect(f_last[:, k], u1), u2) for k in range(3)], axis=1)
        carried[:, 2] = np.cross(carried[:, 0], carried[:, 1])  # the double reflection keeps handedness
        q_end = quat.from_matrix(carried)
        if q_end @ pt.q[-1] < 0:
            q_end = -q_end
        T = tangents(points, closed=True)
        turn = _pair_angles(T, np.roll(T, -1, axis=0))  # angle between T_i and T_{i+1}
        K = np.concatenate([[0.0], np.cumsum(turn[:-1])])
        K_tot = float(turn.sum())
    if not K_tot > 0:
        raise ValueError("the curve has no curvature (K_total = 0)")
    h = quat.multiply(quat.conjugate(pt.q[0]), q_end)
    D = float(2.0 * np.arctan2(h[1], h[0]))
    Delta = float(np.angle(np.exp(1j * D)))
    return OptimalFraming(points, t, pt, Delta, h, K, K_tot, _classes(pt.q, pt.frames, D, K, K_tot))


def minimize_closing_twist(q, sign: int = 1, phi0=None, **options):
    """Numerically minimize the discrete S³ length over twist angles about T (cross-check).

    ``q`` (n, 4): sign-continuous parallel-transport quaternions of a closed curve's samples.
    Minimizes ``L(phi) = sum_i d(q̃_i, q̃_{i+1})`` with ``q̃_i = q_i (cos phi_i/2, sin phi_i/2, 0, 0)``,
    ``phi_0 = 0`` (fixes the gauge), ``q̃_n = sign * q_0`` (closure at ``±q(0)``: the class), and
    the *signed* S³ distance ``d(a, b) = 2 asin(|b - a|/2)`` (no sign flips, so the loop stays in
    its class), over ``phi_1 .. phi_{n-1}`` (parametrized by their increments, for conditioning)
    with ``scipy.optimize.minimize`` (L-BFGS-B, analytic gradient).  ``phi0`` (n,) is the start
    (default 0).  ``options`` go to ``minimize``'s ``options``.  Returns ``(phi (n,), length, OptimizeResult)``.
    """
    from scipy.optimize import minimize

    q = np.asarray(q, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != 4 or len(q) < 3:
        raise ValueError(f"q must have shape (n, 4) with n >= 3, got {q.shape}")
    if sign not in (1, -1):
        raise ValueError(f"sign must be +1 or -1, got {sign!r}")
    n = len(q)
    target = sign * q[0]
    if phi0 is None:
        phi0 = np.zeros(n)
    phi0 = np.asarray(phi0, dtype=np.float64)
    if phi0.shape != (n,):
        raise ValueError(f"phi0 must have shape ({n},), got {phi0.shape}")
    # Variables: the increments psi_i = phi_i - phi_{i-1} (i = 1..n-1).  Each step length depends
    # only on its own increment (q̃_i . q̃_{i+1} = Re(q̄_i q_{i+1} e(psi_{i+1}))), the closing one on
    # -sum(psi): the Hessian is diagonal plus rank one, which L-BFGS handles in few iterations
    # (in the phi_i themselves it is a cyclic chain Laplacian, condition number ~ n²).
    x0 = np.diff(phi0 - phi0[0])
    ix = np.array([0.0, 1.0, 0.0, 0.0])

    def fun(x):
        phi = np.concatenate([[0.0], np.cumsum(x)])
        qt = twist_quaternions(q, phi)
        a = qt
        b = np.concatenate([qt[1:], target[None]])
        u = b - a
        r = np.linalg.norm(u, axis=1)
        length = float(np.sum(2.0 * np.arcsin(np.clip(0.5 * r, 0.0, 1.0))))
        dl_dr = 1.0 / np.sqrt(np.maximum(1.0 - 0.25 * r * r, 1e-300))
        dq = 0.5 * quat.multiply(qt, ix)  # d q̃_i / d phi_i
        rs = np.where(r > 0, r, 1.0)
        g_a = -dl_dr * np.sum(u * dq, axis=1) / rs  # pair i w.r.t. phi_i
        g_b = dl_dr[:-1] * np.sum(u[:-1] * dq[1:], axis=1) / rs[:-1]  # pair i w.r.t. phi_{i+1}
        grad_phi = g_a[1:] + g_b  # d L / d phi_1 .. phi_{n-1}
        return length, np.cumsum(grad_phi[::-1])[::-1]  # d L / d psi_j = sum_{i >= j} d L / d phi_i

    opts = {"maxiter": 5000, "gtol": 1e-10, "ftol": 1e-15}
    opts.update(options)
    res = minimize(fun, x0, jac=True, method="L-BFGS-B", options=opts)
    phi = np.concatenate([[0.0], np.cumsum(res.x)])
    return phi, float(res.fun), res
