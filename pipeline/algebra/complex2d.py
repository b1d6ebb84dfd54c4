"""2D frames as half-angle pairs ``(a, b)``: the complex numbers of Part I of the tutorial.

Conventions:

* A 2D frame ``[T N] = R2(theta)`` (columns: tangent T, then normal N) is stored as the pair
  ``(a, b) = (cos(theta/2), sin(theta/2))``, i.e. the unit complex number ``a + ib = e^{i theta/2}``,
  as arrays of shape ``(..., 2)``.  ``(a, b)`` and ``(-a, -b)`` are the same frame.
* ``R2(a, b) = [[a²-b², -2ab], [2ab, a²-b²]]`` (:func:`frame_matrix`); the frame rotates the plane by
  ``theta``, i.e. by the complex number ``(a + ib)² = e^{i theta}``.
* Composition is complex multiplication, ``(a', b') * (a, b) = (a'a - b'b, a'b + ab')``; it adds
  (half-)angles.
* Frame evolution along a curve: ``(a, b)' = (kappa/2) (-b, a)`` (:func:`ode_rhs`) contains both
  ``T' = kappa N`` and ``N' = -kappa T``.  Angles are in radians.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "from_angle",
    "to_angle",
    "normalize",
    "frame_matrix",
    "frame_matrix_from_angle",
    "multiply",
    "rotate_point",
    "ode_rhs",
    "integrate_frames",
    "FrameCurve",
]


def _as_pairs(x, name: str = "ab") -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.ndim == 0 or a.shape[-1] != 2:
        raise ValueError(f"{name} must have shape (..., 2); got shape {a.shape}")
    return a


def _check_nonzero(ab: np.ndarray) -> np.ndarray:
    sq = ab[..., 0] ** 2 + ab[..., 1] ** 2
    zero = sq == 0.0
    if np.any(zero):
        idx = tuple(int(i) for i in np.argwhere(zero)[0])
        raise ValueError(f"zero (a, b) at index {idx}: a frame needs a^2 + b^2 > 0")
    return sq


def from_angle(theta) -> np.ndarray:
    """Half-angle pair ``(cos(theta/2), sin(theta/2))`` of the frame ``R2(theta)``, shape ``(..., 2)``."""
    half = 0.5 * np.asarray(theta, dtype=np.float64)
    out = np.empty(half.shape + (2,))
    out[..., 0] = np.cos(half)
    out[..., 1] = np.sin(half)
    return out


def to_angle(ab) -> np.ndarray:
    """Frame angle ``theta = 2 atan2(b, a)``, in ``(-2 pi, 2 pi]``; ``(a, b)`` need not be unit.

    ``from_angle(to_angle(ab)) == ab / |ab|``; ``(a, b)`` and ``(-a, -b)`` give angles that differ
    by ``2 pi`` (the same frame).  Raises ValueError for a zero ``(a, b)``.
    """
    ab = _as_pairs(ab)
    _check_nonzero(ab)
    return 2.0 * np.arctan2(ab[..., 1], ab[..., 0])


def normalize(ab) -> np.ndarray:
    """``(a, b) / sqrt(a² + b²)``.  Raises ValueError for a zero ``(a, b)``."""
    ab = _as_pairs(ab)
    return ab / np.sqrt(_check_nonzero(ab))[..., None]


def frame_matrix(ab) -> np.ndarray:
    """The seed's ``R2(a, b) = [[a²-b², -2ab], [2ab, a²-b²]]``, shape ``(..., 2, 2)``; columns T, N.

    Evaluated as written: for a unit ``(a, b)`` it is the rotation by ``theta = 2 atan2(b, a)``; in
    general its columns have length ``a² + b²``.
    """
    ab = _as_pairs(ab)
    a = ab[..., 0]
    b = ab[..., 1]
    c = a * a - b * b
    s = 2.0 * a * b
    out = np.empty(ab.shape[:-1] + (2, 2))
    out[..., 0, 0] = c
    out[..., 0, 1] = -s
    out[..., 1, 0] = s
    out[..., 1, 1] = c
    return out


def frame_matrix_from_angle(theta) -> np.ndarray:
    """``R2(theta) = [[cos theta, -sin theta], [sin theta, cos theta]]``, shape ``(..., 2, 2)``."""
    theta = np.asarray(theta, dtype=np.float64)
    c = np.cos(theta)
    s = np.sin(theta)
    out = np.empty(theta.shape + (2, 2))
    out[..., 0, 0] = c
    out[..., 0, 1] = -s
    out[..., 1, 0] = s
    out[..., 1, 1] = c
    return out


def multiply(ab1, ab2) -> np.ndarray:
    """Complex product ``(a', b') * (a, b) = (a'a - b'b, a'b + ab')``: composes frames, adds angles."""
    p = _as_pairs(ab1, "ab1")
    q = _as_pairs(ab2, "ab2")
    a1, b1 = p[..., 0], p[..., 1]
    a2, b2 = q[..., 0], q[..., 1]
    re = a1 * a2 - b1 * b2
    im = a1 * b2 + a2 * b1
    out = np.empty(re.shape + (2,))
    out[..., 0] = re
    out[..., 1] = im
    return out


def rotate_point(ab, xy) -> np.ndarray:
    """Rotate points ``xy`` (``(..., 2)``) by the frame's angle ``theta``: multiply by ``(a + ib)²``.

    Equals ``frame_matrix(ab) @ xy`` (so for a non-unit ``(a, b)`` the result is scaled by ``a² + b²``).
    """
    ab = _as_pairs(ab)
    return multiply(multiply(ab, ab), _as_pairs(xy, "xy"))


def ode_rhs(ab, kappa) -> np.ndarray:
    """Right-hand side of the half-angle frame equation: ``(a, b)' = (kappa/2) (-b, a)``.

    ``kappa`` (shape ``(...)``) broadcasts against the leading axes of ``ab``.
    """
    ab = _as_pairs(ab)
    k = 0.5 * np.asarray(kappa, dtype=np.float64)
    re = -k * ab[..., 1]
    im = k * ab[..., 0]
    out = np.empty(re.shape + (2,))
    out[..., 0] = re
    out[..., 1] = im
    return out


class FrameCurve(NamedTuple):
    """Result of :func:`integrate_frames` (``n`` samples)."""

    t: np.ndarray  #: (n,) the parameter grid
    ab: np.ndarray  #: (n, 2) half-angle frames, continuous along t (after a 2 pi turn: -ab)
    frames: np.ndarray  #: (n, 2, 2) frame matrices [T N] = R2(a, b)
    points: np.ndarray  #: (n, 2) the curve x(t), with x' = v T
    theta: np.ndarray  #: (n,) the unwrapped frame angle theta(t) (ab = from_angle(theta))


def _samples(f, t: np.ndarray, tm: np.ndarray, name: str):
    """Values of ``f`` (callable, scalar or samples on ``t``) at ``t`` and at the midpoints ``tm``.

    For samples the midpoint values are the linear interpolants (Simpson's rule then reduces to
    the trapezoidal rule).
    """
    if callable(f):
        vals = []
        for x in (t, tm):
            y = np.asarray(f(x), dtype=np.float64)
            if y.shape not in ((), x.shape):
                raise ValueError(
                    f"{name}(t) must return a scalar or an array shaped like t {x.shape}; "
                    f"got shape {y.shape}"
                )
            vals.append(np.broadcast_to(y, x.shape))
        node, mid = vals
    else:
        y = np.asarray(f, dtype=np.float64)
        if y.shape == ():
            node = np.broadcast_to(y, t.shape)
            mid = np.broadcast_to(y, tm.shape)
        elif y.shape == t.shape:
            node = y
            mid = 0.5 * (y[1:] + y[:-1])
        else:
            raise ValueError(
                f"{name} has shape {y.shape}; expected a scalar, a callable or samples of shape "
                f"{t.shape} matching t"
            )
    if not (np.isfinite(node).all() and np.isfinite(mid).all()):
        raise ValueError(f"{name} has non-finite values")
    return node, mid


def integrate_frames(kappa, t, theta0: float = 0.0, origin=(0.0, 0.0), speed=1.0) -> FrameCurve:
    """Grow a planar curve and its frames from its curvature by the half-angle ODE.

    Solves ``(a, b)' = (v kappa / 2) (-b, a)`` with ``(a, b)(t0) = from_angle(theta0)`` and
    ``x' = v T`` with ``x(t0) = origin``.  ``kappa`` is the curvature per unit arc length (so with
    the default ``speed=1`` the parameter is arc length and the equation is the seed's
    ``(a, b)' = (kappa/2)(-b, a)``); ``kappa`` and ``speed`` may each be a callable ``f(t)`` taking
    and returning numpy arrays, a scalar, or samples on the grid ``t`` (shape ``(n,)``).

    Scheme: the ODE's generator commutes with itself, so each interval is an exact exponential
    step ``(a, b) <- (a, b) * from_angle(dtheta)``, ``dtheta = integral of v kappa`` (Simpson's
    rule for callables, the trapezoidal rule for samples; exact for linear ``v kappa``), applied as
    one vectorized cumulative complex product and renormalized.  The position step is the exact
    chord of a circular arc of length ``L = integral of v`` turning by ``dtheta``, plus the
    Hermite correction for a linearly varying curvature: exact for lines and circles, fourth
    order in the step for smooth curvature at constant speed.

    ``t`` must be 1-D, finite, strictly increasing, with at least 2 samples.
    Returns a :class:`FrameCurve` ``(t, ab, frames, points, theta)``.
    """
    t = np.asarray(t, dtype=np.float64)
    if t.ndim != 1 or t.shape[0] < 2:
        raise ValueError(f"t must be a 1-D array of at least 2 samples; got shape {t.shape}")
    if not np.isfinite(t).all():
        raise ValueError("t has non-finite values")
    h = np.diff(t)
    if np.any(h <= 0.0):
        i = int(np.argmax(h <= 0.0))
        raise ValueError(f"t must be strictly increasing; t[{i + 1}] = {t[i + 1]} <= t[{i}] = {t[i]}")
    theta0 = float(theta0)
    if not np.isfinite(theta0):
        raise ValueError("theta0 must be finite")
    origin = np.asarray(origin, dtype=np.float64)
    if origin.shape != (2,) or not np.isfinite(origin).all():
        raise ValueError(f"origin must be a finite point of shape (2,); got shape {origin.shape}")

    tm = 0.5 * (t[1:] + t[:-1])
    k, km = _samples(kappa, t, tm, "kappa")
    v, vm = _samples(speed, t, tm, "speed")

    # per-interval arc length and turning angle (Simpson; trapezoid for sampled inputs)
    length = h / 6.0 * (v[:-1] + 4.0 * vm + v[1:])
    w = v * k
    dtheta = h / 6.0 * (w[:-1] + 4.0 * (vm * km) + w[1:])

    # frames: exact exponential steps, (a + ib)_{i+1} = (a + ib)_i e^{i dtheta_i / 2}
    z = np.empty(t.shape[0], dtype=np.complex128)
    z[0] = np.exp(0.5j * theta0)
    np.cumprod(np.exp(0.5j * dtheta), out=z[1:])
    z[1:] *= z[0]
    z /= np.abs(z)
    ab = np.stack((z.real, z.imag), axis=-1)
    theta = np.empty(t.shape[0])
    theta[0] = theta0
    np.cumsum(dtheta, out=theta[1:])
    theta[1:] += theta0

    # positions: chord of the arc from the start of each interval, direction theta_i + dtheta_i/2
    half = 0.5 * dtheta
    sinc = np.sinc(half / np.pi)  # sin(half)/half, exact 1 at 0
    # Hermite correction: with theta'(s) = kappa at both ends, theta(s) bulges from the linear
    # model by delta = L (k_i - k_{i+1}) / 8 at mid-arc; to first order in delta that adds
    # i * (2L/3) * delta * e^{i phi} to the chord (Simpson's rule on i delta(s) e^{i phi(s)}).
    corr = length * (k[:-1] - k[1:]) / 12.0
    mid_dir = (z[:-1] * z[:-1]) * np.exp(1j * half)  # e^{i (theta_i + dtheta_i/2)}
    step = length * mid_dir * (sinc + 1j * corr)
    pts = np.empty(t.shape[0], dtype=np.complex128)
    pts[0] = origin[0] + 1j * origin[1]
    np.cumsum(step, out=pts[1:])
    pts[1:] += pts[0]
    points = np.stack((pts.real, pts.imag), axis=-1)

    return FrameCurve(t=t, ab=ab, frames=frame_matrix(ab), points=points, theta=theta)
