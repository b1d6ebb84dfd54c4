"""The Hopf fibration S³ -> S², its fibres, and the Gauss linking number (docs/design.md §4, Part II).

* Hopf map ``h(q) = R(q) x̂``: the tangent T (first frame column) of the frame ``q``.
* The fibre over ``p in S²`` is the great circle ``{q_p (cos a/2, sin a/2 x̂) : a in [0, 4 pi)}`` of all frames
  whose tangent is ``p`` (right-multiplying by a rotation about ``x̂`` spins the frame about its own T).
* ``q_p`` is the section :func:`section`: the minimal rotation taking ``x̂`` to ``p``,
  ``normalize(1 + x̂·p, x̂ × p)``.  It is singular at ``p = -x̂`` (no global section exists: the bundle is
  not trivial); there it is defined as the half turn about ``ẑ``, ``q = (0, 0, 0, 1)``, so the section is
  discontinuous at ``-x̂`` (its limit depends on the direction of approach) while each fibre, as a set,
  is always correct.
* Stereographically projected from -1 (``projections.stereographic``), any two distinct fibres are linked
  circles (linking number ±1, the same sign for every pair); the fibre over ``x̂`` passes through ``-1`` and
  becomes the x-axis (a line through infinity).  Fibres over a latitude circle about ``x̂`` fill a torus
  of revolution about the x-axis.
"""

from __future__ import annotations

import numpy as np

from pipeline.algebra import quaternion
from pipeline.algebra.projections import stereographic
from pipeline.checks import as_array, as_unit

__all__ = [
    "XHAT",
    "hopf",
    "section",
    "fibre",
    "linking_number",
    "latitude_circle",
    "torus_of_fibres",
]

#: The reference direction of the Hopf map: ``h(1) = XHAT``.
XHAT = np.array([1.0, 0.0, 0.0])

#: Segment pairs of curve_a handled per block in :func:`linking_number` (bounds temporary memory).
_LINK_BLOCK = 256


def hopf(q) -> np.ndarray:
    """Hopf map ``h(q) = R(q) x̂ = (q0²+q1²-q2²-q3², 2(q1q2+q0q3), 2(q1q3-q0q2))``, shape ``(..., 3)``.

    ``q``: unit quaternions ``(..., 4)`` (ValueError otherwise).  ``h(q) = h(-q)``; the result is on S².
    """
    return quaternion.rotate(as_unit(q, "q", 4), XHAT)


def _as_direction(p, name: str = "p") -> np.ndarray:
    p = as_array(p, name, 3)
    n = np.sqrt(np.einsum("...i,...i->...", p, p))
    zero = n == 0.0
    if np.any(zero):
        idx = tuple(int(i) for i in np.argwhere(zero)[0])
        raise ValueError(f"{name} = 0 at index {idx}: a point of S² needs a direction")
    return p / n[..., None]


def section(p) -> np.ndarray:
    """The chosen frame ``q_p`` over ``p``: the minimal rotation taking ``x̂`` to ``p``, shape ``(..., 4)``.

    ``p``: nonzero vectors ``(..., 3)``, normalized here (``p = 0`` raises ValueError).
    ``q_p = (1 + p_x, 0, -p_z, p_y) / |...|``; ``1 + p_x`` is computed as ``(p_y² + p_z²) / (1 - p_x)`` for
    ``p_x < 0`` so the section stays accurate up to ``p = -x̂``, where it is the half turn ``(0, 0, 0, 1)``
    about ``ẑ`` (a discontinuity of the section, not of the fibre).  ``hopf(section(p)) = p``.
    """
    p = _as_direction(p)
    px, py, pz = p[..., 0], p[..., 1], p[..., 2]
    t2 = py * py + pz * pz
    neg = px < 0.0
    w = np.where(neg, t2 / np.where(neg, 1.0 - px, 1.0), 1.0 + px)
    q = np.stack([w, np.zeros_like(w), -pz, py], axis=-1)
    nrm = np.sqrt(np.einsum("...i,...i->...", q, q))
    anti = nrm == 0.0  # p = -x̂ exactly
    q = q / np.where(anti, 1.0, nrm)[..., None]
    if np.any(anti):
        q[anti] = (0.0, 0.0, 0.0, 1.0)
    return q


def fibre(p, alpha=128, *, endpoint: bool = False) -> np.ndarray:
    """Points of the Hopf fibre over ``p``: ``q_p (cos a/2, sin a/2, 0, 0)``, a great circle of S³.

    ``p``: ``(..., 3)``, nonzero (normalized; ``p = 0`` raises ValueError).  ``alpha``: either an int ``m``
    (``m`` angles evenly spaced over ``[0, 4 pi)``, one full turn of the great circle; with
    ``endpoint=True`` over ``[0, 4 pi]``, repeating the first point) or an array of angles ``a`` of any shape
    ``A``.  Returns ``(..., m, 4)`` or ``(..., *A, 4)``: unit quaternions ``q`` with ``hopf(q) = p``.
    ``a`` is the spin of the frame about its tangent ``p`` (``a`` and ``a + 2 pi`` are the same frame and
    antipodal quaternions).
    """
    qp = section(p)
    if isinstance(alpha, (bool, np.bool_)):
        raise ValueError("alpha must be a sample count (int) or an array of angles")
    if isinstance(alpha, (int, np.integer)):
        if alpha < 1:
            raise ValueError(f"alpha as a sample count must be >= 1; got {alpha}")
        a = np.linspace(0.0, 4.0 * np.pi, int(alpha), endpoint=endpoint)
    else:
        a = np.asarray(alpha, dtype=np.float64)
        if not np.all(np.isfinite(a)):
            raise ValueError("alpha has non-finite angles")
    r = np.zeros(a.shape + (4,))
    r[..., 0] = np.cos(0.5 * a)
    r[..., 1] = np.sin(0.5 * a)
    qp = qp.reshape(qp.shape[:-1] + (1,) * a.ndim + (4,))
    return quaternion.multiply(qp, r)


def _closed_polyline(c, name: str) -> np.ndarray:
    c = np.asarray(c, dtype=np.float64)
    if c.ndim != 2 or c.shape[1] != 3:
        raise ValueError(f"{name} must be a polyline of shape (n, 3); got shape {c.shape}")
    if not np.all(np.isfinite(c)):
        raise ValueError(f"{name} has non-finite entries")
    if c.shape[0] > 1 and np.array_equal(c[0], c[-1]):
        c = c[:-1]  # closing vertex given explicitly
    if c.shape[0] < 3:
        raise ValueError(f"{name} needs at least 3 distinct vertices to be a closed curve; got {c.shape[0]}")
    return c


def _unit_rows(v: np.ndarray) -> np.ndarray:
    n = np.sqrt(np.einsum("...i,...i->...", v, v))
    return v / np.where(n == 0.0, 1.0, n)[..., None]


def linking_number(curve_a, curve_b) -> float:
    """Gauss linking number of two closed polylines in R³, ``(1/4 pi) ∮∮ (r_a - r_b)·(dr_a × dr_b) / |r_a - r_b|³``.

    ``curve_a``: ``(n, 3)``, ``curve_b``: ``(m, 3)`` vertices; each is closed by the segment from its last
    vertex back to its first (a repeated closing vertex is dropped).  Evaluated exactly for the polygons:
    every segment pair contributes its signed solid angle ``Omega_ij`` (Klenin & Langowski 2000, "Computation
    of writhe in modeling of supercoiled DNA", eq. 16), with each ``arcsin(n_k·n_l)`` taken as
    ``atan2(n_k·n_l, |n_k × n_l|)`` for accuracy; ``Lk = sum Omega_ij / (4 pi)``.  For non-intersecting
    polygons the result is an integer up to rounding (observed ~1e-12), independent of the sampling density;
    the polygons must not intersect (and coplanar or touching segment pairs contribute 0).  Reversing one
    curve flips the sign.  Cost O(n m), vectorized in blocks.  Returns a float.
    """
    a = _closed_polyline(curve_a, "curve_a")
    b = _closed_polyline(curve_b, "curve_b")
    a1, a2 = a, np.roll(a, -1, axis=0)
    b1, b2 = b[None], np.roll(b, -1, axis=0)[None]
    b12 = b2 - b1
    total = 0.0
    for start in range(0, a.shape[0], _LINK_BLOCK):
        p1 = a1[start : start + _LINK_BLOCK, None]
        p2 = a2[start : start + _LINK_BLOCK, None]
        r13 = b1 - p1
        r14 = b2 - p1
        r23 = b1 - p2
        r24 = b2 - p2
        n1 = _unit_rows(np.cross(r13, r14))
        n2 = _unit_rows(np.cross(r14, r24))
        n3 = _unit_rows(np.cross(r24, r23))
        n4 = _unit_rows(np.cross(r23, r13))
        omega = np.zeros(r13.shape[:-1])
        for u, v in ((n1, n2), (n2, n3), (n3, n4), (n4, n1)):
            dot = np.einsum("...i,...i->...", u, v)
            crs = np.linalg.norm(np.cross(u, v), axis=-1)
            omega += np.arctan2(dot, crs)
        sign = np.sign(np.einsum("...i,...i->...", np.cross(b12, p2 - p1), r13))
        total += float(np.sum(omega * sign))
    return total / (4.0 * np.pi)


def latitude_circle(latitude: float, n: int) -> np.ndarray:
    """``n`` points on the circle of latitude about the pole ``x̂``, shape ``(n, 3)``.

    ``p_j = (sin lat, cos lat cos phi_j, cos lat sin phi_j)``, ``phi_j = 2 pi j / n``.
    """
    if not isinstance(n, (int, np.integer)) or isinstance(n, (bool, np.bool_)) or n < 1:
        raise ValueError(f"n must be a positive int; got {n!r}")
    lat = float(latitude)
    if not np.isfinite(lat) or abs(lat) > np.pi / 2:
        raise ValueError(f"latitude must lie in [-pi/2, pi/2]; got {latitude!r}")
    phi = 2.0 * np.pi * np.arange(n) / n
    return np.stack([np.full(n, np.sin(lat)), np.cos(lat) * np.cos(phi), np.cos(lat) * np.sin(phi)], axis=-1)


def torus_of_fibres(latitude: float, n_fibres: int, samples: int) -> np.ndarray:
    """Stereographically projected fibres over a circle of latitude about ``x̂``, shape ``(n_fibres, samples, 3)``.

    ``latitude in [-pi/2, pi/2)``: ``+pi/2`` (the base point ``x̂``, whose fibre passes through ``-1`` and
    projects to a line through infinity) raises ValueError; ``-pi/2`` gives ``n_fibres`` copies of the unit
    circle in the yz-plane (the fibre over ``-x̂``).  Each fibre is a closed curve of ``samples`` points
    (``a in [0, 4 pi)``, the first point not repeated); together they lie on a torus of revolution about the
    x-axis (for latitude 0, the image of the Clifford torus), and any two of them link once.
    """
    if not isinstance(samples, (int, np.integer)) or isinstance(samples, (bool, np.bool_)) or samples < 1:
        raise ValueError(f"samples must be a positive int; got {samples!r}")
    lat = float(latitude)
    if lat >= np.pi / 2:
        raise ValueError(
            "latitude pi/2 is the base point x̂, whose fibre passes through -1 (the stereographic pole); "
            "use latitude < pi/2"
        )
    p = latitude_circle(lat, n_fibres)
    return stereographic(fibre(p, int(samples)))
