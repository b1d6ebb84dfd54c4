"""Test curves with analytic derivatives, and derivatives of sampled curves (docs/design.md §4, Part III).

A :class:`Curve` is a parametrised space curve ``x(t)`` that knows its first three derivatives in
closed form, so Frenet frames, curvature, torsion and the frame ODEs can be checked against exact
values.  Every evaluation broadcasts: ``t`` of shape ``S`` gives points of shape ``S + (3,)``.

Constructors (all return a :class:`Curve`):

* :func:`helix` ``(a cos t, a sin t, b t)``: radius ``a``, rise ``b`` per radian (pitch ``2 pi b``),
  ``kappa = a/(a²+b²)``, ``tau = b/(a²+b²)``;
* :func:`circle` of radius ``r`` in the xy plane (``tau = 0``, closed);
* :func:`torus_knot` ``((R + r cos qt) cos pt, (R + r cos qt) sin pt, r sin qt)``: the (p, q) knot,
  ``p`` turns about the z axis and ``q`` about the core circle (``(2, 3)`` is the trefoil), closed;
* :func:`cubic` ``(t, c t³, 0)`` and :func:`sine_wave` ``(t, A sin kt, 0)``: planar curves whose
  curvature vanishes at inflection points (``t = 0``; ``t = m pi/k``);
* :func:`viviani` ``(a (1 + cos t), a sin t, 2a sin(t/2))``, ``t in [0, 4 pi)``: the figure-eight
  intersection of the sphere of radius ``2a`` and a cylinder, closed, ``kappa >= 1/(2a)``.

Derivative formulas (``d1 = x'``, ``d2 = x''``, ``d3 = x'''``, all with respect to ``t``)::

    speed v = |x'|,   kappa = |x' × x''| / |x'|³,   tau = (x' × x'') · x''' / |x' × x''|².

:func:`finite_difference_derivatives` gives ``x', x'', x'''`` of sampled curves (order-4 accurate
by default, periodic for closed curves).
"""

from __future__ import annotations

from collections.abc import Callable
from math import comb

import numpy as np

from pipeline.checks import as_array

__all__ = [
    "KAPPA_TOL",
    "Curve",
    "circle",
    "cubic",
    "curvature",
    "finite_difference_derivatives",
    "helix",
    "sine_wave",
    "speed",
    "torsion",
    "torus_knot",
    "viviani",
]

#: Curvature (1/length) at or below which a point counts as a zero-curvature point (an
#: inflection or a straight piece): there the Frenet normal, and the torsion, are undefined.
KAPPA_TOL = 1e-9


def _sqn(a: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", a, a)


# ----------------------------------------------------------------------------------------------
# curvature and torsion from derivatives


def speed(d1) -> np.ndarray:
    """``v = |x'|``; ``d1`` has shape ``(..., 3)``, the result ``(...)``."""
    return np.sqrt(_sqn(as_array(d1, "d1", 3)))


def curvature(d1, d2) -> np.ndarray:
    """``kappa = |x' × x''| / |x'|³``, shape ``(...)``; raises ValueError where ``x' = 0``."""
    d1, d2 = as_array(d1, "d1", 3), as_array(d2, "d2", 3)
    v2 = _sqn(d1)
    if np.any(v2 == 0.0):
        i = int(np.argmax(np.ravel(v2 == 0.0)))
        raise ValueError(f"zero speed at flat index {i}: curvature undefined")
    return np.sqrt(_sqn(np.cross(d1, d2))) / v2**1.5


def torsion(d1, d2, d3, at_zero_curvature: str = "raise", kappa_tol: float = KAPPA_TOL) -> np.ndarray:
    """``tau = (x' × x'') · x''' / |x' × x''|²``, shape ``(...)``.

    Torsion is undefined where the curvature is zero (``kappa <= kappa_tol``).  There
    ``at_zero_curvature="raise"`` (default) raises ValueError naming the flat index, and
    ``"zero"`` returns 0 (the right value for planar curves, whose torsion is 0 elsewhere).
    """
    if at_zero_curvature not in ("raise", "zero"):
        raise ValueError(f"at_zero_curvature must be 'raise' or 'zero', got {at_zero_curvature!r}")
    d1, d2, d3 = as_array(d1, "d1", 3), as_array(d2, "d2", 3), as_array(d3, "d3", 3)
    c = np.cross(d1, d2)
    c2 = _sqn(c)
    zero = curvature(d1, d2) <= kappa_tol
    if np.any(zero) and at_zero_curvature == "raise":
        i = int(np.argmax(np.ravel(zero)))
        raise ValueError(f"torsion undefined at flat index {i}: zero curvature (x' x x'' = 0)")
    with np.errstate(invalid="ignore", divide="ignore"):
        tau = np.einsum("...i,...i->...", c, d3) / np.where(zero, 1.0, c2)
    return np.where(zero, 0.0, tau)


# ----------------------------------------------------------------------------------------------
# the Curve class


class Curve:
    """A space curve with analytic derivatives.

    ``func(t, k)`` returns the ``k``-th derivative ``d^k x/dt^k`` (``k = 0..3``) at the parameter
    values ``t`` (any shape ``S``) as an array ``S + (3,)``.  ``domain = (t0, t1)`` is the default
    parameter interval; ``period`` is set for closed curves (``x(t + period) = x(t)``, and then
    ``domain = (0, period)``).
    """

    def __init__(self, name: str, func: Callable, domain, period: float | None = None):
        self.name = name
        self._func = func
        self.domain = (float(domain[0]), float(domain[1]))
        self.period = None if period is None else float(period)

    @property
    def closed(self) -> bool:
        return self.period is not None

    def __repr__(self) -> str:
        return f"Curve({self.name!r}, domain={self.domain}, period={self.period})"

    def derivative(self, t, k: int) -> np.ndarray:
        """``d^k x / dt^k`` at ``t`` (shape ``S``): ``S + (3,)``; ``k`` in 0..3."""
        if k not in (0, 1, 2, 3):
            raise ValueError(f"derivative order must be 0, 1, 2 or 3, got {k}")
        t = np.asarray(t, dtype=np.float64)
        if not np.isfinite(t).all():
            raise ValueError("parameter values t must be finite")
        return self._func(t, k)

    def __call__(self, t) -> np.ndarray:
        """Points ``x(t)``, shape ``S + (3,)``."""
        return self.derivative(t, 0)

    def derivatives(self, t):
        """``(x, x', x'', x''')`` at ``t``, each of shape ``S + (3,)``."""
        return tuple(self.derivative(t, k) for k in range(4))

    def speed(self, t) -> np.ndarray:
        """``|x'(t)|``, shape ``S``."""
        return speed(self.derivative(t, 1))

    def curvature(self, t) -> np.ndarray:
        """``kappa(t)``, shape ``S``."""
        return curvature(self.derivative(t, 1), self.derivative(t, 2))

    def torsion(self, t, at_zero_curvature: str = "raise") -> np.ndarray:
        """``tau(t)``, shape ``S`` (see :func:`torsion` for zero-curvature points)."""
        _, d1, d2, d3 = self.derivatives(t)
        return torsion(d1, d2, d3, at_zero_curvature)

    def tangent(self, t) -> np.ndarray:
        """Unit tangent ``T(t) = x'/|x'|``, shape ``S + (3,)``."""
        d1 = self.derivative(t, 1)
        return d1 / speed(d1)[..., None]

    def parameters(self, n: int) -> np.ndarray:
        """``n`` uniform parameter values over the domain: the period without its end point for
        a closed curve (``closed=True`` polylines do not repeat their first point), else the
        domain with both ends."""
        if n < 2:
            raise ValueError(f"need at least 2 samples, got {n}")
        t0, t1 = self.domain
        return np.linspace(t0, t1, n, endpoint=not self.closed)

    def sample(self, n: int):
        """``(t, points)``: ``n`` parameter values from :meth:`parameters` and ``x(t)`` (n, 3)."""
        t = self.parameters(n)
        return t, self(t)


def _cos_k(w, t, k):
    """``d^k/dt^k cos(w t) = w^k cos(w t + k pi/2)``."""
    return w**k * np.cos(w * t + 0.5 * np.pi * k)


def _sin_k(w, t, k):
    """``d^k/dt^k sin(w t) = w^k sin(w t + k pi/2)``."""
    return w**k * np.sin(w * t + 0.5 * np.pi * k)


def _poly_k(coeffs, t, k):
    """``d^k/dt^k sum_j c_j t^j``."""
    p = np.polynomial.polynomial.Polynomial(coeffs).deriv(k) if k else np.polynomial.polynomial.Polynomial(coeffs)
    return p(t)


def _check_positive(**kw):
    for name, val in kw.items():
        if not (np.isfinite(val) and val > 0):
            raise ValueError(f"{name} must be a positive number, got {val!r}")


def helix(a: float = 1.0, b: float = 0.4, turns: float = 2.0) -> Curve:
    """Helix ``(a cos t, a sin t, b t)``, ``t in [0, 2 pi turns]``.

    Radius ``a > 0``, rise ``b`` per radian (pitch = rise per turn = ``2 pi b``; ``b < 0`` is
    left-handed), ``kappa = a/(a²+b²)``, ``tau = b/(a²+b²)``, speed ``sqrt(a²+b²)``.
    """
    _check_positive(a=a, turns=turns)
    b = float(b)

    def f(t, k):
        z = _poly_k([0.0, b], t, k) * np.ones_like(t)
        return np.stack([a * _cos_k(1.0, t, k), a * _sin_k(1.0, t, k), z], axis=-1)

    return Curve(f"helix(a={a}, b={b})", f, (0.0, 2 * np.pi * turns))


def circle(r: float = 1.0) -> Curve:
    """Circle ``(r cos t, r sin t, 0)``, period ``2 pi``; ``kappa = 1/r``, ``tau = 0``."""
    _check_positive(r=r)

    def f(t, k):
        return np.stack([r * _cos_k(1.0, t, k), r * _sin_k(1.0, t, k), np.zeros_like(t)], axis=-1)

    return Curve(f"circle(r={r})", f, (0.0, 2 * np.pi), period=2 * np.pi)


def torus_knot(p: int = 2, q: int = 3, R: float = 1.0, r: float = 0.4) -> Curve:
    """The (p, q) torus knot ``((R + r cos qt) cos pt, (R + r cos qt) sin pt, r sin qt)``.

    Period ``2 pi``; ``p`` turns about the z axis, ``q`` about the core circle of radius ``R``
    (``r < R`` is the tube radius).  Derivatives by Leibniz's rule on ``rho(t) e^{i p t}``.
    """
    _check_positive(R=R, r=r)
    if r >= R:
        raise ValueError(f"need r < R for an embedded torus, got r={r}, R={R}")
    p, q = int(p), int(q)
    if p == 0 or q == 0:
        raise ValueError("p and q must be non-zero")

    def rho(t, j):
        return (R + r * np.cos(q * t)) if j == 0 else r * _cos_k(q, t, j)

    def f(t, k):
        x = sum(comb(k, j) * rho(t, j) * _cos_k(p, t, k - j) for j in range(k + 1))
        y = sum(comb(k, j) * rho(t, j) * _sin_k(p, t, k - j) for j in range(k + 1))
        return np.stack([x, y, r * _sin_k(q, t, k)], axis=-1)

    return Curve(f"torus_knot(p={p}, q={q}, R={R}, r={r})", f, (0.0, 2 * np.pi), period=2 * np.pi)


def cubic(c: float = 1.0, t_range: float = 1.0) -> Curve:
    """Planar cubic ``(t, c t³, 0)``, ``t in [-t_range, t_range]``: an inflection at ``t = 0``.

    ``kappa = 6|c t| / (1 + 9c²t⁴)^{3/2}``, zero at ``t = 0`` where the Frenet normal flips.
    """
    _check_positive(c=c, t_range=t_range)

    def f(t, k):
        return np.stack([_poly_k([0.0, 1.0], t, k) * np.ones_like(t), _poly_k([0, 0, 0, c], t, k) * np.ones_like(t),
                         np.zeros_like(t)], axis=-1)

    return Curve(f"cubic(c={c})", f, (-t_range, t_range))


def sine_wave(A: float = 1.0, k: float = 1.0, periods: float = 1.0) -> Curve:
    """Planar sine wave ``(t, A sin kt, 0)``, ``t in [0, 2 pi periods / k]``; inflections
    (zero curvature) at ``t = m pi / k``."""
    _check_positive(A=A, k=k, periods=periods)
    w = k

    def f(t, n):
        return np.stack([_poly_k([0.0, 1.0], t, n) * np.ones_like(t), A * _sin_k(w, t, n), np.zeros_like(t)], axis=-1)

    return Curve(f"sine_wave(A={A}, k={k})", f, (0.0, 2 * np.pi * periods / k))


def viviani(a: float = 1.0) -> Curve:
    """Viviani's curve ``(a (1 + cos t), a sin t, 2a sin(t/2))``, period ``4 pi``.

    It lies on the sphere of radius ``2a`` about the origin, crosses itself at ``(2a, 0, 0)``
    (``t = 0`` and ``2 pi``), and its curvature never vanishes (``kappa >= 1/(2a)``).
    """
    _check_positive(a=a)

    def f(t, k):
        x = a * _cos_k(1.0, t, k) + (a if k == 0 else 0.0)
        return np.stack([x, a * _sin_k(1.0, t, k), 2 * a * _sin_k(0.5, t, k)], axis=-1)

    return Curve(f"viviani(a={a})", f, (0.0, 4 * np.pi), period=4 * np.pi)


# ----------------------------------------------------------------------------------------------
# derivatives of sampled curves


def _fd_weights(offsets: np.ndarray, orders) -> np.ndarray:
    """Finite-difference weights for the stencils ``offsets`` (m, w) (in units of the local
    spacing): returns (len(orders), m, w) such that ``sum_j W[k, i, j] f(x_i + o_ij)`` is
    the ``orders[k]``-th derivative (times spacing**order).  Solves the Vandermonde systems
    ``sum_j o_ij^p W_j = p! [p == order]``."""
    m, w = offsets.shape
    powers = np.arange(w)
    vander = offsets[:, None, :] ** powers[None, :, None]  # (m, p, j)
    rhs = np.zeros((m, w, len(orders)))
    for k, order in enumerate(orders):
        rhs[:, order, k] = float(np.prod(np.arange(1, order + 1)))
    sol = np.linalg.solve(vander, rhs)  # (m, w, len(orders))
    return np.moveaxis(sol, 2, 0)


def finite_difference_derivatives(points, t, closed: bool = False, order: int = 4, period: float | None = None):
    """``(x', x'', x''')`` of a sampled curve, each of shape ``(n, 3)``, by finite differences.

    ``points`` (n, 3) are samples at the strictly increasing parameter values ``t`` (n,), which
    may be non-uniform.  Each derivative uses a ``order + 3``-point stencil (7 for the default
    ``order = 4``): centred in the interior, shifted inwards near the ends of an open curve, so
    every derivative is accurate to ``O(h^order)`` everywhere (the third derivative exactly
    order ``order``, the first two higher in the interior).  ``closed=True`` wraps the stencil
    periodically; the period defaults to ``n`` times the (then required uniform) spacing, and
    the first point must not be repeated at the end.

    Raises ValueError for bad shapes, non-increasing or non-finite ``t``, too few samples, or
    (closed) a non-uniform ``t`` without ``period``.
    """
    p = np.asarray(points, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (n, 3), got {p.shape}")
    if t.shape != (len(p),):
        raise ValueError(f"t must have shape ({len(p)},), got {t.shape}")
    if not (np.isfinite(p).all() and np.isfinite(t).all()):
        raise ValueError("points and t must be finite")
    order = int(order)
    if order < 1:
        raise ValueError(f"order must be >= 1, got {order}")
    w = order + 3
    n = len(p)
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ValueError(f"t must be strictly increasing (t[{int(np.argmax(dt <= 0)) + 1}] <= its predecessor)")
    idx = np.arange(n)
    if closed:
        if n < w:
            raise ValueError(f"a closed curve needs at least {w} samples for order {order}, got {n}")
        if period is None:
            h = dt.mean()
            if not np.allclose(dt, h, rtol=1e-9, atol=0.0):
                raise ValueError("closed curves with non-uniform t need an explicit period")
            period = n * h
        period = float(period)
        if period <= t[-1] - t[0]:
            raise ValueError(f"period {period} must exceed t[-1] - t[0] = {t[-1] - t[0]}")
        rel = idx[:, None] + np.arange(w)[None, :] - w // 2  # (n, w), may leave [0, n)
        wraps = np.floor_divide(rel, n)
        cols = rel - wraps * n
        tt = t[cols] + wraps * period
    else:
        if n < w:
            raise ValueError(f"an open curve needs at least {w} samples for order {order}, got {n}")
        start = np.clip(idx - w // 2, 0, n - w)
        cols = start[:, None] + np.arange(w)[None, :]
        tt = t[cols]
    off = tt - t[:, None]
    scale = (tt[:, -1] - tt[:, 0]) / (w - 1)  # local spacing, for a well-conditioned system
    weights = _fd_weights(off / scale[:, None], (1, 2, 3))  # (3, n, w)
    vals = p[cols]  # (n, w, 3)
    out = []
    for k in range(3):
        d = np.einsum("nw,nwc->nc", weights[k], vals)
        out.append(d / scale[:, None] ** (k + 1))
    return tuple(out)
