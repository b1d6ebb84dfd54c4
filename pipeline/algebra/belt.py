"""The belt trick: a ribbon that really moves between two fixed plates (docs/design.md §4, Part I).

A belt of fixed length joins two plates that never move.  The left plate sits at the origin, the right
plate P at ``(SPAN, 0, 0)``; the belt leaves the left plate along +x̂ and enters P along +x̂, and both plates
have the identity frame (T = x̂ along the belt, N = ŷ across it, B = ẑ through its face).  The frames of the
belt's cross-sections, read along its length, are a path of unit quaternions ``q(u)`` from ``q(0) = 1`` to
``q(1) = ±1`` (both give the plate's frame): ``+1`` for a belt twisted by 4π, ``-1`` for one twisted by 2π.

The motion, for animation time ``s`` in [0, 1] (:func:`belt`), in arclength ``σ`` along the belt:

* **Hanging part** ``σ in [0, L_U]``: a planar curve in the xz plane given by its tangent angle
  ``ψ(t) = -a sin 2πt - b sin² πt + ψ_J t⁴``, ``t = σ/L_U``, so ``T = (cos ψ, 0, sin ψ)`` and
  its length is exactly ``L_U``.  ``a`` and ``b`` are solved (Newton) so that it ends on the axis at
  ``J = (SPAN - R_OUT, 0, 0)``, with the angle ``ψ_J`` at which the loop below leaves J.  Its parallel
  transport frames are exactly ``R_y(-ψ)``: the rotation about ŷ that turns x̂ onto T.
* **Loop** ``σ in [L_U, L_U + L_C]``: ``P + ρ(t) d(t)``, ``t in [0, 1]``, with ``ρ`` falling linearly
  from ``R_OUT`` to ``R_IN`` and ``d(t)`` the direction ``-x̂`` (from P back towards the left plate)
  turned by ``HAND φ(t)`` about ``c(β) = (-cos β, HAND sin β, 0)``: once round the circle of
  directions through ``-x̂`` of angular radius β, leaving ``-x̂`` towards +ẑ.  ``φ`` runs at a
  constant rate, then comes to a C² stop, so the belt enters P radially.  β grows from 0 to π with s
  (:func:`loop_angle`): at ``β = 0`` and ``β = π`` the circle is a point and the loop a straight
  piece; at ``β = π/2`` it is the great circle in the xz plane and the loop runs once around P.  In
  between the loop swings over the plate, from the front (``HAND ŷ``) to the back.  Because ``ρ``
  falls strictly, no two points of the loop are at the same distance from P: the loop never meets
  itself, and it stays outside the ball of radius ``R_IN`` around P.
* **Neck** ``σ in [L_U + L_C, LENGTH]``: straight into P along +x̂.

The lengths ``L_C(β)`` (integrated) and ``L_U = LENGTH - L_C - R_IN`` change with ``s``; their sum does
not: the belt is inextensible.  Its tangent is continuous everywhere (curvature may jump at J).

Frames: parallel transport along the centreline (Magnus integration of ``Ω = T × dT/dt`` on the loop,
closed form elsewhere), then a twist ``χ(σ)`` about T: ``q(σ) = q_pt(σ) (cos χ/2, sin χ/2, 0, 0)``.
All of the twist ``Φ`` sits on the hanging part, at a uniform rate that eases in and out over its first
and last ``TAPER`` (so the frames' turning rate does not jump); the loop and the neck carry none.
Parallel transport ends at ``q_pt = (cos γ/2, sin γ/2, 0, 0)``, a turn γ about x̂ (T is x̂ again at P),
so a belt that starts with k full turns keeps its plate, ``q(1) = (-1)^k``, when ``Φ + γ ≡ 2πk`` mod 4π.
The holonomy γ(s) grows continuously, by 4π in all, as the loop sweeps over the plate (its tantrix
sweeps the sphere); tracked continuously from ``γ(0) = 0`` it gives ``Φ(s) = 2πk - γ(s)``: the 4π belt
(k = 2) goes from two full turns to none, the 2π belt (k = 1) from one turn to one turn the other way.
The twist is ``Tw = Φ/2π`` exactly
(parallel transport does not twist), the writhe of the belt closed by a fixed planar return path
(:func:`closure`) follows from the Gauss integral (:func:`writhe`), and Călugăreanu's ``Lk = Tw + Wr``
can be checked with ``pipeline.algebra.hopf.linking_number``.  ``Lk`` drops by 2 when the loop passes
over P (it crosses the return path, which leaves P along +x̂): a belt can lose its 4π only by going round
a plate.

:func:`shrinking_family` is an abstract homotopy of loops on S³ (no embedding), kept for comparison.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from pipeline.algebra import quaternion
from pipeline.algebra.integrators import integrate_rates

__all__ = [
    "LENGTH",
    "R_IN",
    "R_OUT",
    "SPAN",
    "Belt",
    "belt",
    "closure",
    "holonomy",
    "loop_angle",
    "shrinking_family",
    "writhe",
]

#: Plate to plate distance, belt length, and the loop's outer and inner distance from the right plate.
SPAN = 4.4
LENGTH = 9.0
R_OUT = 0.98
R_IN = 0.34
#: Handedness of the motion: the loop swings first towards HAND·ŷ; HAND = -1 makes the 4π twist
#: right-handed (+4π) and the loop come towards a camera on the -ŷ side first.
HAND = -1.0
#: The loop's angle φ runs at a constant rate for t < STOP, then slows to a stop at t = 1.
STOP = 0.55
#: The twist rate eases in and out over this fraction of the hanging part at each end.
TAPER = 0.12

_GL_X, _GL_W = np.polynomial.legendre.leggauss(12)
_PANELS = 96  # Gauss-Legendre panels for the hanging part's end point
_FAMILY = 64  # grid of loop angles on which the holonomy is tracked continuously
_COIL_TABLE = 160  # arclength table intervals along the loop


def _check_time(s) -> float:
    s = float(s)
    if not 0.0 <= s <= 1.0:
        raise ValueError(f"animation time s must lie in [0, 1], got {s!r}")
    return s


def loop_angle(s) -> float:
    """Angular radius β of the loop's circle of directions at animation time s: ``π (s + 3s² - 2s³)/2``.

    Parameters
    ----------
    s : float
        Animation time in [0, 1].

    Returns
    -------
    float
        β in [0, π], increasing; half a uniform sweep and half an ease-in-out, so the loop is already
        visible at s = 0.2 while the ends (where the twist changes fastest) still go slowly.

    Examples
    --------
    >>> loop_angle(0.5)
    1.5707963267948966
    """
    s = _check_time(s)
    return float(0.5 * np.pi * (s + 3 * s * s - 2 * s**3))


# ----------------------------------------------------------------------------------------------
# the loop


def _smooth(x):
    x = np.clip(x, 0.0, 1.0)
    return 3 * x * x - 2 * x**3


def _loop_phase(t):
    """φ/2π along the loop and its first two t-derivatives: constant rate, then a C² stop at t = 1."""
    t = np.asarray(t, dtype=float)
    w = 1.0 - STOP
    total = STOP + 0.5 * w
    x = np.clip((t - STOP) / w, 0.0, 1.0)
    ease = STOP + w * (x - x**3 + 0.5 * x**4)  # ∫ (1 - smooth) from STOP
    e0 = np.where(t <= STOP, t, ease) / total
    e1 = np.where(t <= STOP, 1.0, 1.0 - _smooth(x)) / total
    e2 = np.where(t <= STOP, 0.0, -(6 * x - 6 * x * x) / w) / total
    return e0, e1, e2


def _loop(t, beta):
    """Loop points and their first two t-derivatives, each (m, 3), for t (m,) in [0, 1]."""
    t = np.asarray(t, dtype=float)
    v = np.array([-1.0, 0.0, 0.0])
    c = np.array([-np.cos(beta), HAND * np.sin(beta), 0.0])
    k = c * (c @ v)  # the circle's centre on the sphere of directions, scaled
    a, b = v - k, HAND * np.cross(c, v)  # d(φ) = k + a cos φ + b sin φ: leaves -x̂ towards +ẑ
    rho, rho1 = R_OUT - (R_OUT - R_IN) * t, -(R_OUT - R_IN)
    e0, e1, e2 = _loop_phase(t)
    ph, ph1, ph2 = 2 * np.pi * e0, 2 * np.pi * e1, 2 * np.pi * e2
    cs, sn = np.cos(ph)[:, None], np.sin(ph)[:, None]
    d0 = k + a * cs + b * sn
    dphi = -a * sn + b * cs
    d1 = ph1[:, None] * dphi
    d2 = ph2[:, None] * dphi - (ph1**2)[:, None] * (a * cs + b * sn)
    x0 = np.array([SPAN, 0.0, 0.0]) + rho[:, None] * d0
    x1 = rho1 * d0 + rho[:, None] * d1
    x2 = 2 * rho1 * d1 + rho[:, None] * d2
    return x0, x1, x2


def _gauss_nodes(edges):
    """Gauss-Legendre nodes (m, G) and weights (m, G) on the intervals between `edges` (m + 1,)."""
    return _gauss_between(edges[:-1], edges[1:])


def _gauss_between(a, b):
    """Gauss-Legendre nodes (m, G) and weights (m, G) on the intervals [a_i, b_i]."""
    a, b = np.asarray(a, dtype=float)[:, None], np.asarray(b, dtype=float)[:, None]
    return 0.5 * (a + b) + 0.5 * (b - a) * _GL_X, 0.5 * (b - a) * _GL_W


def _loop_speed(t, beta):
    shape = np.shape(t)
    return np.linalg.norm(_loop(np.ravel(t), beta)[1], axis=1).reshape(shape)


@lru_cache(maxsize=64)
def _loop_table(beta):
    """(t grid, arclength at the grid) along the loop, by Gauss-Legendre per interval."""
    grid = np.union1d(np.linspace(0.0, 1.0, _COIL_TABLE + 1), [STOP])
    x, w = _gauss_nodes(grid)
    cum = np.concatenate([[0.0], np.cumsum(np.sum(w * _loop_speed(x, beta), axis=1))])
    return grid, cum


def _loop_parameter(sig, beta):
    """t on the loop at arclength `sig` (m,) from its start: table bracket, then Newton steps."""
    grid, cum = _loop_table(beta)
    sig = np.clip(np.asarray(sig, dtype=float), 0.0, cum[-1])
    k = np.clip(np.searchsorted(cum, sig, side="right") - 1, 0, len(grid) - 2)
    t = grid[k] + (sig - cum[k]) / (cum[k + 1] - cum[k]) * (grid[k + 1] - grid[k])
    for _ in range(4):
        x, w = _gauss_between(grid[k], t)
        part = cum[k] + np.sum(w * _loop_speed(x, beta), axis=1)
        t = np.clip(t - (part - sig) / _loop_speed(t, beta), grid[k], grid[k + 1])
    return t


# ----------------------------------------------------------------------------------------------
# the hanging part


def _psi(t, a, b, psi_j):
    """Tangent angle of the hanging part at t = σ/L_U, and its derivatives with respect to a and b."""
    s2 = np.sin(np.pi * t) ** 2
    return -a * np.sin(2 * np.pi * t) - b * s2 + psi_j * t**4, -np.sin(2 * np.pi * t), -s2


def _exit_angle(beta) -> float:
    """Angle above +x̂ at which the loop leaves J (the hanging part arrives there at this angle)."""
    _, x1, _ = _loop(np.zeros(1), beta)
    return float(np.arctan2(x1[0, 2], x1[0, 0]))


def _solve_hanging(beta, guess):
    """(a, b, L_U, ψ_J): the hanging part's shape for loop angle β, by Newton from `guess`."""
    length_u = LENGTH - _loop_table(beta)[1][-1] - R_IN
    psi_j = _exit_angle(beta)
    target = np.array([SPAN - R_OUT, 0.0])
    x, w = _gauss_nodes(np.linspace(0.0, 1.0, _PANELS + 1))
    p = np.array(guess, dtype=float)
    for _ in range(40):
        ang, da, db = _psi(x, p[0], p[1], psi_j)
        cs, sn = np.cos(ang), np.sin(ang)
        miss = length_u * np.array([np.sum(w * cs), np.sum(w * sn)]) - target
        if np.max(np.abs(miss)) < 1e-12:
            break
        jac = length_u * np.array([[np.sum(w * -sn * da), np.sum(w * -sn * db)],
                                   [np.sum(w * cs * da), np.sum(w * cs * db)]])
        p = p - np.clip(np.linalg.solve(jac, miss), -0.3, 0.3)
    else:
        raise RuntimeError(f"belt: the hanging part does not reach the loop at β = {beta:.6f} (miss {miss})")
    return float(p[0]), float(p[1]), float(length_u), psi_j


def _end_turn(beta, hanging) -> float:
    """Parallel transport from J through the loop: the turn angle about x̂ at P, in (-2π, 2π]."""
    psi_j = hanging[3]
    q_j = np.array([np.cos(-psi_j / 2), 0.0, np.sin(-psi_j / 2), 0.0])
    t = np.union1d(np.linspace(0.0, 1.0, 161), [STOP])
    q = _loop_transport(t, beta, q_j)[-1]
    return float(2 * np.arctan2(q[1], q[0]))


def _loop_transport(t, beta, q_j):
    """Parallel-transport quaternions along the loop at t (sorted, with 0 first), from q_j at J."""

    def rate(tt):
        _, x1, x2 = _loop(tt, beta)
        return np.cross(x1, x2) / np.sum(x1 * x1, axis=1)[:, None]

    grid = np.union1d(t, [0.0, STOP, 1.0])
    q = integrate_rates(rate, grid, q_j, substeps=12, frame="world")
    return q[np.searchsorted(grid, t)]


@lru_cache(maxsize=1)
def _family():
    """Loop angles on a grid over [0, π], the hanging-part shapes (by continuation) and the
    parallel-transport turn γ, unwrapped so that it is continuous in β."""
    betas = np.linspace(0.0, np.pi, _FAMILY + 1)
    shapes, turns = [], []
    guess = (1.6, 0.0)
    for beta in betas:
        h = _solve_hanging(beta, guess)
        guess = h[:2]
        g = _end_turn(beta, h)
        if turns:
            g += 4 * np.pi * np.round((turns[-1] - g) / (4 * np.pi))
        shapes.append(h)
        turns.append(g)
    return betas, shapes, np.array(turns)


def _state(s):
    """(β, hanging-part shape, continuous holonomy γ) at animation time s."""
    beta = loop_angle(s)
    betas, shapes, turns = _family()
    k = int(np.argmin(np.abs(betas - beta)))
    h = _solve_hanging(beta, shapes[k][:2])
    g = _end_turn(beta, h)
    g += 4 * np.pi * np.round((turns[k] - g) / (4 * np.pi))
    return beta, h, g


def holonomy(s) -> float:
    """Parallel transport's turn γ about x̂ from plate to plate at time s, continuous in s from γ(0) = 0.

    Parameters
    ----------
    s : float
        Animation time in [0, 1].

    Returns
    -------
    float
        γ in radians.  ``γ(1) - γ(0) = ±4π``: the untwisted transport gains two full turns while the
        loop sweeps over the plate, though the belt's shape at ``s = 1`` is the shape at ``s = 0``.

    Examples
    --------
    >>> print(round(holonomy(1.0) / (2 * np.pi), 6))
    2.0
    """
    return _state(_check_time(s))[2]


def _twist_share(x):
    """Fraction of the twist done by x = σ/L_U: a uniform rate that eases in and out (C¹) over the
    first and last TAPER of the hanging part, so the frames' turning rate has no jump at the plates
    or at J; 1 beyond the hanging part."""
    x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
    w = TAPER
    up = w * (x / w) ** 3 * (1 - 0.5 * x / w)  # ∫ of the C¹ ramp 3u² - 2u³, u = x/w
    mid = 0.5 * w + (x - w)
    down = (1 - w) - w * ((1 - x) / w) ** 3 * (1 - 0.5 * (1 - x) / w)
    return np.where(x < w, up, np.where(x > 1 - w, down, mid)) / (1 - w)


# ----------------------------------------------------------------------------------------------
# the belt


@dataclass(frozen=True)
class Belt:
    """One belt at one instant: samples at equal arclength ``u = σ / LENGTH`` from plate to plate.

    s, beta: animation time and the loop's angle; turns: the twist Tw = Φ/2π;
    u (n,); points (n, 3); q (n, 4) sign-continuous with q[0] = 1; frames = R(q) (n, 3, 3), columns
    (T, N, B) with T the unit tangent and N the width direction; hanging: the arclength L_U of the
    hanging part, which carries all of the twist; loop: the loop's arclength L_C.
    """

    s: float
    beta: float
    turns: float
    u: np.ndarray
    points: np.ndarray
    q: np.ndarray
    frames: np.ndarray
    hanging: float
    loop: float


def belt(s, full_turns: int = 2, samples: int = 481) -> Belt:
    """The belt at animation time s, starting (s = 0) with `full_turns` full twists.

    Parameters
    ----------
    s : float
        Animation time in [0, 1].  Every s has the same plates, the same length, and a shape that
        depends on s only: the 2π and the 4π belt move the same way.
    full_turns : int
        2 for the 4π belt (its frame path is a loop, q = 1 at both ends, and its twist is gone at
        s = 1), 1 for the 2π belt (its path ends at -1 at every s; its twist goes from one turn to one
        turn the other way).  Other integers work the same way (even: loops, odd: paths to -1).
    samples : int
        Number of samples, at least 16.

    Returns
    -------
    Belt

    Examples
    --------
    >>> b = belt(0.0, full_turns=2, samples=64)
    >>> bool(np.allclose(b.q[-1], [1, 0, 0, 0], atol=1e-6)), round(b.turns, 6)
    (True, 2.0)
    """
    s = _check_time(s)
    if int(full_turns) != full_turns:
        raise ValueError(f"full_turns must be an integer, got {full_turns!r}")
    samples = int(samples)
    if samples < 16:
        raise ValueError(f"samples must be at least 16, got {samples}")
    beta, (a, b, length_u, psi_j), gamma = _state(s)
    gamma_end = _family()[2][-1]
    hand = np.sign(gamma_end)
    # Φ + γ ≡ 2π·full_turns·hand (mod 4π), continuous in s, = that at s = 0 (γ(0) = 0).
    phi = hand * 2 * np.pi * full_turns - gamma
    loop_len = float(_loop_table(beta)[1][-1])
    sig = np.linspace(0.0, LENGTH, samples)
    points = np.empty((samples, 3))
    q_pt = np.empty((samples, 4))

    on_u = sig <= length_u
    t_u = sig[on_u] / length_u
    x, w = _gauss_nodes(np.concatenate([[0.0], t_u]) if t_u[0] > 0 else t_u)
    ang = _psi(x, a, b, psi_j)[0]
    steps = length_u * np.stack([np.sum(w * np.cos(ang), 1), np.zeros(len(x)), np.sum(w * np.sin(ang), 1)], 1)
    points[on_u] = np.concatenate([[np.zeros(3)], np.cumsum(steps, axis=0)])[-len(t_u):]
    psi = _psi(t_u, a, b, psi_j)[0]
    q_pt[on_u] = np.stack([np.cos(psi / 2), np.zeros_like(psi), -np.sin(psi / 2), np.zeros_like(psi)], 1)

    on_loop = (sig > length_u) & (sig < length_u + loop_len)
    t_l = _loop_parameter(sig[on_loop] - length_u, beta)
    points[on_loop] = _loop(t_l, beta)[0]
    q_j = np.array([np.cos(psi_j / 2), 0.0, -np.sin(psi_j / 2), 0.0])
    transported = _loop_transport(np.concatenate([t_l, [1.0]]), beta, q_j)
    q_pt[on_loop] = transported[:-1]

    on_neck = sig >= length_u + loop_len
    rest = LENGTH - sig[on_neck]
    points[on_neck] = np.stack([SPAN - rest, np.zeros_like(rest), np.zeros_like(rest)], 1)
    q_pt[on_neck] = transported[-1]

    chi = phi * _twist_share(sig / length_u)
    spin = np.stack([np.cos(chi / 2), np.sin(chi / 2), np.zeros_like(chi), np.zeros_like(chi)], 1)
    q = quaternion.make_continuous(quaternion.multiply(q_pt, spin))
    return Belt(s, beta, float(phi / (2 * np.pi)), sig / LENGTH, points, q, quaternion.to_matrix(q),
                float(length_u), loop_len)


# ----------------------------------------------------------------------------------------------
# linking bookkeeping


def closure(depth: float = 4.0, reach: float = 2.0, samples: int = 120) -> np.ndarray:
    """A fixed planar return path from the right plate back to the left one, (m, 3), ends excluded.

    It leaves P along +x̂, drops `depth` below the axis, runs back under the belt and comes up to the
    left plate from -x̂: a rectangle in the xz plane with the belt's plate-to-plate segment as its top
    side.  Closing the centreline (and its edge, offset along ŷ, which is the frame's N at both
    plates and is parallel-transported along a planar path) makes linking and writhe well defined.
    The loop crosses this path when it passes over P (at s = 1/2), so Lk changes there.
    """
    corners = np.array([[SPAN, 0, 0], [SPAN + reach, 0, 0], [SPAN + reach, 0, -depth], [-reach, 0, -depth],
                        [-reach, 0, 0], [0, 0, 0]], dtype=float)
    seg = np.linalg.norm(np.diff(corners, axis=0), axis=1)
    per = np.maximum(2, np.round(samples * seg / seg.sum()).astype(int))
    pts = [corners[i] + np.linspace(0, 1, n, endpoint=False)[:, None] * (corners[i + 1] - corners[i])
           for i, n in enumerate(per)]
    return np.concatenate(pts)[1:]


def _triangle_solid_angle(a, b, c):
    """Signed solid angle of the spherical triangle of unit vectors a, b, c (Van Oosterom & Strackee 1983)."""
    num = np.einsum("...i,...i->...", a, np.cross(b, c))
    dot = lambda u, v: np.einsum("...i,...i->...", u, v)  # noqa: E731
    den = 1.0 + dot(a, b) + dot(b, c) + dot(c, a)
    return 2.0 * np.arctan2(num, den)


def _unit_rows(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def writhe(curve, block: int = 256) -> float:
    """Writhe of a closed polyline (n, 3): the Gauss double integral, exactly, for the polygon.

    ``Wr = (1/4π) ∮∮ (r_1 - r_2)·(dr_1 × dr_2) / |r_1 - r_2|³`` (the sign convention of
    ``hopf.linking_number``, so that Călugăreanu's ``Lk = Tw + Wr`` holds).  Each pair of
    non-adjacent segments contributes the signed solid angle of the spherical quadrilateral traced by
    the unit vectors between them, as two triangles by Van Oosterom & Strackee's formula, which is
    continuous and vanishes for coplanar pairs (a planar curve has writhe 0 exactly).

    Parameters
    ----------
    curve : (n, 3) array_like
        Vertices, closed by the segment from the last back to the first (do not repeat it); n >= 4.
    block : int
        Segments per vectorised block (memory bound).

    Returns
    -------
    float

    Examples
    --------
    >>> t = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    >>> abs(writhe(np.stack([np.cos(t), np.sin(t), 0 * t], axis=1)))
    0.0
    """
    c = np.asarray(curve, dtype=float)
    if c.ndim != 2 or c.shape[1] != 3 or len(c) < 4:
        raise ValueError(f"curve must be a closed polyline of shape (n, 3) with n >= 4, got {c.shape}")
    if not np.isfinite(c).all():
        raise ValueError("curve has non-finite vertices")
    n = len(c)
    p1, p2 = c, np.roll(c, -1, axis=0)
    j = np.arange(n)
    total = 0.0
    for start in range(0, n, block):
        i = np.arange(start, min(start + block, n))[:, None]
        pair = (j[None, :] >= i + 2) & ~((i == 0) & (j[None, :] == n - 1))  # i < j, not neighbours
        ii, jj = np.nonzero(pair)
        ii = ii + start
        a = _unit_rows(p1[jj] - p1[ii])
        b = _unit_rows(p2[jj] - p1[ii])
        d = _unit_rows(p2[jj] - p2[ii])
        e = _unit_rows(p1[jj] - p2[ii])
        total += float(np.sum(_triangle_solid_angle(a, b, d) + _triangle_solid_angle(a, d, e)))
    return float(-2.0 * total / (4.0 * np.pi))


# ----------------------------------------------------------------------------------------------
# abstract homotopies on S³ (no embedding)


def shrinking_family(u, s) -> np.ndarray:
    """The 4π twist about z undone on S³: q(φ; ψ) = (cos²ψ + sin²ψ cos φ, 0, sinψ cosψ (1 − cos φ), sinψ sin φ).

    φ = 2πu along the belt; ψ = (π/2)(1 − s) for animation time s in [0, 1].
    s = 0 is the 4π turn about z, s = 1 the constant path 1.  Unit norm and q = 1 at both ends for
    every s.  A homotopy of loops only: it says nothing about where a belt with these frames would be
    (:func:`belt` is the drawn one).  u, s broadcast; returns (..., 4).
    """
    u, s = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(s, dtype=float))
    if np.any((s < 0) | (s > 1)):
        raise ValueError("animation time s must lie in [0, 1]")
    phi = 2 * np.pi * u
    psi = 0.5 * np.pi * (1.0 - s)
    c, sn = np.cos(psi), np.sin(psi)
    return np.stack(
        [c * c + sn * sn * np.cos(phi), np.zeros_like(phi), sn * c * (1 - np.cos(phi)), sn * np.sin(phi)], axis=-1
    )
