"""Quaternions as numpy arrays, following Part I of Hanson's "Visualizing Quaternions".

Conventions (pinned project-wide, see docs/design.md §3):

* A quaternion is an array of shape ``(..., 4)``, **scalar first**:
  ``q = (q0, q1, q2, q3) = q0 + i q1 + j q2 + k q3``.  (scipy's ``Rotation`` is scalar *last*.)
* Every function broadcasts over the leading axes, so stacks of quaternions (and stacks of
  axes, angles, vectors, matrices, interpolation parameters) are handled in one call.
* Product (the tutorial's rule): ``q*p = (q0 p0 - q.p, q0 p + p0 q + q x p)``; ``i^2 = j^2 = k^2 = ijk = -1``.
* Rotation by angle ``theta`` (radians, right-handed) about the unit axis ``n`` is
  ``q = (cos(theta/2), n sin(theta/2))``; it acts on vectors as ``v -> q v q̄`` and as the matrix
  ``R(q)`` (the seed's ``R3(q0, q1, q2, q3)``), whose **columns are the frame**: first column T,
  then N, then B.  ``q`` and ``-q`` are the same rotation.
* Angles: :func:`to_axis_angle` returns ``theta`` in ``[0, 2*pi]`` (it keeps the sign of ``q``, so
  ``from_axis_angle(*to_axis_angle(q)) == q``); :func:`to_rotvec` returns a rotation vector of
  length in ``[0, pi]`` (like scipy); :func:`log` returns a 3-vector of length in ``[0, pi]``.

All arithmetic is float64.  Large stacks are processed in cache-sized blocks of explicit
component arithmetic (a loop over blocks, never over elements).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "identity",
    "multiply",
    "conjugate",
    "inverse",
    "norm",
    "normalize",
    "from_axis_angle",
    "to_axis_angle",
    "to_matrix",
    "from_matrix",
    "rotate",
    "exp",
    "log",
    "power",
    "slerp",
    "make_continuous",
    "from_rotvec",
    "to_rotvec",
]

#: Number of elements handled per block by the blocked kernels: the block's temporaries stay in
#: the CPU cache, which makes large stacks 2-3x faster than whole-array numpy expressions.
_BLOCK = 4096

#: Below this angle W (radians) between the end points, :func:`slerp` does not use
#: ``sin(t W) / sin W`` (0/0 at ``W = 0``) but turns ``p`` by ``t W`` about the axis of ``p̄ q``.
_SLERP_SMALL_ANGLE = 1e-6

#: Below this |v| (radians), :func:`exp` uses the Taylor series of sin|v|/|v|.
#: The first omitted term, |v|**6/5040, is < 2e-28 there.
_EXP_TAYLOR = 1e-3


# ----------------------------------------------------------------------------------------------
# helpers


def _as_float(x, last: int, name: str) -> np.ndarray:
    """``x`` as a float64 array whose last axis has length ``last`` (else ValueError)."""
    a = np.asarray(x, dtype=np.float64)
    if a.ndim == 0 or a.shape[-1] != last:
        raise ValueError(f"{name} must have shape (..., {last}); got shape {a.shape}")
    return a


def _first_index(mask: np.ndarray):
    """Index (tuple) of the first True entry of ``mask``, for error messages."""
    idx = tuple(int(i) for i in np.argwhere(mask)[0])
    return idx if mask.ndim else ()


def _broadcast_flat(arrays, trailing):
    """Broadcast the leading axes of ``arrays`` (whose last ``trailing[i]`` axes are their own).

    Returns ``(lead_shape, flats)`` where each flat array has shape ``(N, *tail)`` with
    ``N = prod(lead_shape)`` (at least 1 row for scalar leads).  No copy is made unless a
    broadcast stack cannot be viewed as one flat axis.
    """
    leads = [a.shape[: a.ndim - k] for a, k in zip(arrays, trailing, strict=True)]
    lead = np.broadcast_shapes(*leads)
    flats = []
    for a, k in zip(arrays, trailing, strict=True):
        tail = a.shape[a.ndim - k :]
        flats.append(np.broadcast_to(a, lead + tail).reshape((-1,) + tail))
    return lead, flats


def _blocks(n: int):
    for start in range(0, n, _BLOCK):
        yield slice(start, min(start + _BLOCK, n))


def _non_finite_error(what: str, bad: np.ndarray) -> ValueError:
    """The error for a NaN or infinite component at the first True entry of ``bad``."""
    return ValueError(f"{what} at index {_first_index(bad)} has a NaN or infinite component")


def _check_nonzero(nrm: np.ndarray, what: str = "quaternion") -> None:
    """Raise if any norm in ``nrm`` is zero, or not finite (a NaN or infinite component)."""
    zero = nrm == 0.0
    if np.any(zero):
        raise ValueError(f"zero {what} at index {_first_index(zero)} (its norm is 0)")
    bad = ~np.isfinite(nrm)
    if np.any(bad):
        raise _non_finite_error(what, bad)


def _check_finite(a: np.ndarray, name: str, vector: bool = True) -> None:
    """Raise ValueError naming ``name`` and the first index where ``a`` holds a NaN or infinity.

    With ``vector`` the last axis holds the components and the index is over the leading axes
    (as :func:`normalize` reports it); otherwise ``a`` is a stack of scalars.  One
    ``np.isfinite`` pass when all is well; the index is searched for only on failure.
    """
    fin = np.isfinite(a)
    if fin.all():
        return
    if vector:
        raise _non_finite_error(name, ~fin.all(axis=-1))
    raise ValueError(f"{name} at index {_first_index(~fin)} is NaN or infinite")


def _norm4(q: np.ndarray) -> np.ndarray:
    """|q| without underflow or overflow of the squares."""
    return np.hypot(np.hypot(q[..., 0], q[..., 1]), np.hypot(q[..., 2], q[..., 3]))


def _norm3(v: np.ndarray) -> np.ndarray:
    """|v| of 3-vectors without underflow or overflow of the squares."""
    return np.hypot(np.hypot(v[..., 0], v[..., 1]), v[..., 2])


def _unit3(v: np.ndarray, nonzero: np.ndarray) -> np.ndarray:
    """v/|v| where ``nonzero`` (else 0), exact to rounding even for subnormal v (scaled first)."""
    m = np.max(np.abs(v), axis=-1, keepdims=True)
    u = np.zeros(v.shape)
    np.divide(v, m, out=u, where=nonzero[..., None])
    u /= np.where(nonzero, _norm3(u), 1.0)[..., None]
    return u


# ----------------------------------------------------------------------------------------------
# basic algebra


def identity(shape=()) -> np.ndarray:
    """Identity quaternions ``(1, 0, 0, 0)`` of shape ``shape + (4,)``."""
    shape = (shape,) if np.isscalar(shape) else tuple(shape)
    q = np.zeros(shape + (4,))
    q[..., 0] = 1.0
    return q


def _multiply_kernel(q, p, out):
    q0, q1, q2, q3 = q.T
    p0, p1, p2, p3 = p.T
    o = out.T
    np.subtract(q0 * p0 - q1 * p1 - q2 * p2, q3 * p3, out=o[0])
    np.subtract(q0 * p1 + q1 * p0 + q2 * p3, q3 * p2, out=o[1])
    np.subtract(q0 * p2 + q2 * p0 + q3 * p1, q1 * p3, out=o[2])
    np.subtract(q0 * p3 + q3 * p0 + q1 * p2, q2 * p1, out=o[3])


def multiply(q, p) -> np.ndarray:
    """Quaternion product ``q * p`` (rotation ``p`` first, then ``q``: ``R(q*p) = R(q) R(p)``).

    Component form, exactly as in the seed::

        [q*p]0 = q0 p0 - q1 p1 - q2 p2 - q3 p3
        [q*p]1 = q0 p1 + q1 p0 + q2 p3 - q3 p2
        [q*p]2 = q0 p2 + q2 p0 + q3 p1 - q1 p3
        [q*p]3 = q0 p3 + q3 p0 + q1 p2 - q2 p1

    ``q`` and ``p`` have shape ``(..., 4)`` and broadcast against each other.
    """
    q = _as_float(q, 4, "q")
    p = _as_float(p, 4, "p")
    lead, (qf, pf) = _broadcast_flat([q, p], [1, 1])
    out = np.empty((qf.shape[0], 4))
    for s in _blocks(out.shape[0]):
        _multiply_kernel(qf[s], pf[s], out[s])
    return out.reshape(lead + (4,))


def conjugate(q) -> np.ndarray:
    """Conjugate ``q̄ = (q0, -q1, -q2, -q3)``."""
    q = _as_float(q, 4, "q")
    out = np.empty_like(q)
    out[..., 0] = q[..., 0]
    np.negative(q[..., 1:], out=out[..., 1:])
    return out


def norm(q) -> np.ndarray:
    """Euclidean norm ``|q| = sqrt(q0² + q1² + q2² + q3²)``, shape ``(...)``."""
    return _norm4(_as_float(q, 4, "q"))


def normalize(q) -> np.ndarray:
    """``q / |q|``.  Raises ValueError for a zero or non-finite quaternion (anywhere in a stack)."""
    q = _as_float(q, 4, "q")
    n = _norm4(q)
    _check_nonzero(n)
    return q / n[..., None]


def inverse(q) -> np.ndarray:
    """Multiplicative inverse ``q̄ / |q|²`` (equals ``q̄`` for unit ``q``).

    Raises ValueError for a zero or non-finite quaternion.
    """
    q = _as_float(q, 4, "q")
    n = _norm4(q)
    _check_nonzero(n)
    n = n[..., None]
    return conjugate(q) / n / n


# ----------------------------------------------------------------------------------------------
# axis-angle, matrices, action on vectors


def from_axis_angle(axis, angle) -> np.ndarray:
    """Quaternion of the rotation by ``angle`` about ``axis``: ``(cos(angle/2), n sin(angle/2))``.

    Parameters
    ----------
    axis : array_like, shape (..., 3)
        Rotation axis, any nonzero finite length (``n = axis / |axis|``).
    angle : array_like, shape (...)
        Angle in radians, any finite real (right-handed about ``n``); broadcasts with ``axis``.

    Returns
    -------
    q : ndarray, shape (..., 4)
        Unit quaternions, scalar first.

    Raises
    ------
    ValueError
        For a zero axis, or a NaN or infinite component of ``axis`` or value of ``angle``
        (the message names the argument and the first bad index).

    Examples
    --------
    >>> from_axis_angle([0.0, 0.0, 2.0], np.pi / 2).round(6)
    array([0.707107, 0.      , 0.      , 0.707107])
    """
    axis = _as_float(axis, 3, "axis")
    angle = np.asarray(angle, dtype=np.float64)
    _check_finite(axis, "axis")
    _check_finite(angle, "angle", vector=False)
    zero = np.all(axis == 0.0, axis=-1)
    if np.any(zero):
        raise ValueError(f"zero axis at index {_first_index(zero)}: the rotation axis needs a direction")
    n = _unit3(axis, ~zero)
    half = 0.5 * angle
    lead = np.broadcast_shapes(n.shape[:-1], half.shape)
    out = np.empty(lead + (4,))
    out[..., 0] = np.cos(half)
    out[..., 1:] = n * np.sin(half)[..., None]
    return out


def to_axis_angle(q):
    """Axis and angle of ``q``: returns ``(axis, angle)`` with shapes ``(..., 3)`` and ``(...)``.

    ``angle = 2 atan2(|q_vec|, q0)`` lies in ``[0, 2*pi]`` and ``axis`` is the unit vector along
    ``q_vec``, so ``from_axis_angle(axis, angle)`` gives back ``q / |q|`` itself (not ``-q``):
    ``q`` and ``-q`` map to angles ``theta`` and ``2*pi - theta`` about opposite axes.
    For ``q = ±1`` (no axis) the axis is the fixed ``(1, 0, 0)``, with angle 0 (``q = 1``) or
    ``2*pi`` (``q = -1``).  ``q`` need not be unit; a zero quaternion raises ValueError.
    """
    q = _as_float(q, 4, "q")
    v = q[..., 1:]
    s = _norm3(v)
    _check_nonzero(np.hypot(s, q[..., 0]))
    angle = 2.0 * np.arctan2(s, q[..., 0])
    has_axis = s > 0.0
    axis = _unit3(v, has_axis)
    axis[..., 0] = np.where(has_axis, axis[..., 0], 1.0)
    return axis, angle


#: ``R3(q)`` as a linear map of the ten products ``[q0², q1², q2², q3², q0q1, q0q2, q0q3, q1q2,
#: q1q3, q2q3]``: row ``3*r + c`` holds the coefficients of entry ``(r, c)``.  Every coefficient is
#: 0, ±1 or ±2, so the products and sums are those of the seed's formula, to rounding.
_R3_OF_PRODUCTS = np.array(
    [
        # q0²  q1²  q2²  q3²  q0q1 q0q2 q0q3 q1q2 q1q3 q2q3
        [1, 1, -1, -1, 0, 0, 0, 0, 0, 0],  # q0²+q1²-q2²-q3²
        [0, 0, 0, 0, 0, 0, -2, 2, 0, 0],  # 2q1q2-2q0q3
        [0, 0, 0, 0, 0, 2, 0, 0, 2, 0],  # 2q1q3+2q0q2
        [0, 0, 0, 0, 0, 0, 2, 2, 0, 0],  # 2q1q2+2q0q3
        [1, -1, 1, -1, 0, 0, 0, 0, 0, 0],  # q0²-q1²+q2²-q3²
        [0, 0, 0, 0, -2, 0, 0, 0, 0, 2],  # 2q2q3-2q0q1
        [0, 0, 0, 0, 0, -2, 0, 0, 2, 0],  # 2q1q3-2q0q2
        [0, 0, 0, 0, 2, 0, 0, 0, 0, 2],  # 2q2q3+2q0q1
        [1, -1, -1, 1, 0, 0, 0, 0, 0, 0],  # q0²-q1²-q2²+q3²
    ],
    dtype=np.float64,
).T.copy()


def _to_matrix_kernel(q, out, qt, x):
    """``R3`` of one block ``q`` (k, 4) into ``out`` (k, 3, 3); ``qt`` (4, k), ``x`` (10, k) are scratch.

    The ten products are formed as contiguous rows (fast numpy loops), then one BLAS product
    ``x.T @ _R3_OF_PRODUCTS`` combines them and writes the rows of ``out`` directly; separate
    element-wise sums into the strided entries of ``out`` were the slow part.
    """
    np.copyto(qt, q.T)
    np.multiply(qt, qt, out=x[0:4])
    np.multiply(qt[1:4], qt[0], out=x[4:7])
    np.multiply(qt[1], qt[2:4], out=x[7:9])
    np.multiply(qt[2], qt[3], out=x[9])
    np.matmul(x.T, _R3_OF_PRODUCTS, out=out.reshape(-1, 9))


def to_matrix(q) -> np.ndarray:
    """The seed's matrix ``R3(q0, q1, q2, q3)``, shape ``(..., 3, 3)``; its columns are T, N, B::

        [[q0²+q1²-q2²-q3²,  2q1q2-2q0q3,      2q1q3+2q0q2    ],
         [2q1q2+2q0q3,      q0²-q1²+q2²-q3²,  2q2q3-2q0q1    ],
         [2q1q3-2q0q2,      2q2q3+2q0q1,      q0²-q1²-q2²+q3²]]

    The quadratic form is evaluated as written, without normalizing ``q``: for a unit ``q`` it
    is the rotation matrix, in general it is ``|q|²`` times the rotation of ``q/|q|``.
    """
    q = _as_float(q, 4, "q")
    lead = q.shape[:-1]
    qf = q.reshape(-1, 4)
    n = qf.shape[0]
    out = np.empty((n, 3, 3))
    k = min(n, _BLOCK)
    qt, x = np.empty((4, k)), np.empty((10, k))
    for s in _blocks(n):
        m = s.stop - s.start
        _to_matrix_kernel(qf[s], out[s], qt[:, :m], x[:, :m])
    return out.reshape(lead + (3, 3))


def _check_finite_matrices(m, offset: int = 0) -> None:
    """Raise naming the flat index of the first matrix of ``m`` (k, 3, 3) with a NaN or infinity."""
    if not np.isfinite(m).all():
        bad = ~np.isfinite(m).all(axis=(1, 2))
        raise ValueError(f"matrix at flat index {offset + _first_index(bad)[0]} has non-finite entries")


def _nearest_rotations(m) -> np.ndarray:
    """The rotation nearest to each matrix of ``m`` (k, 3, 3) in the Frobenius norm.

    Polar decomposition by SVD, ``m = U S Vt`` -> ``U diag(1, 1, d) Vt`` with ``d = det(U Vt)``
    (the orthogonal Procrustes solution restricted to rotations).  ``det m > 0`` is required:
    a reflection or a degenerate frame is an error in the caller's data, not noise.
    """
    _check_finite_matrices(m)
    det = np.linalg.det(m)
    bad = ~(det > 0.0)
    if np.any(bad):
        i = _first_index(bad)[0]
        raise ValueError(
            f"matrix at flat index {i} has determinant {det[i]:.3g} <= 0 (a reflection or a "
            "degenerate frame), so it is no perturbed rotation to orthonormalize"
        )
    if m.shape[0] == 0:
        return m
    u, _, vt = np.linalg.svd(m)
    # d = +1 in exact arithmetic (det m > 0); taken from U and Vt so the result is a rotation
    # even when rounding disagrees with the sign of a nearly singular m
    u[:, :, 2] *= (np.linalg.det(u) * np.linalg.det(vt))[:, None]
    return u @ vt


def _from_matrix_kernel(m, out, atol2, offset):
    """Validate one block of matrices ``m`` (k, 3, 3) and write their quaternions to ``out``."""
    _check_finite_matrices(m, offset)
    e = m.reshape(-1, 9).T
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = e
    # orthonormality: squared Frobenius norm of M^T M - I, written with the column dot products
    g00 = m00 * m00 + m10 * m10 + m20 * m20 - 1.0
    g11 = m01 * m01 + m11 * m11 + m21 * m21 - 1.0
    g22 = m02 * m02 + m12 * m12 + m22 * m22 - 1.0
    g01 = m00 * m01 + m10 * m11 + m20 * m21
    g02 = m00 * m02 + m10 * m12 + m20 * m22
    g12 = m01 * m02 + m11 * m12 + m21 * m22
    err2 = g00 * g00 + g11 * g11 + g22 * g22 + 2.0 * (g01 * g01 + g02 * g02 + g12 * g12)
    bad = err2 > atol2
    if np.any(bad):
        i = _first_index(bad)[0]
        raise ValueError(
            f"matrix at flat index {offset + i} is not orthonormal: "
            f"||M^T M - I|| = {np.sqrt(err2[i]):.3g} > atol = {np.sqrt(atol2):.3g}"
        )
    # determinant = col0 . (col1 x col2)
    det = (
        m00 * (m11 * m22 - m21 * m12)
        + m10 * (m21 * m02 - m01 * m22)
        + m20 * (m01 * m12 - m11 * m02)
    )
    bad = det < 0.0
    if np.any(bad):
        i = _first_index(bad)[0]
        raise ValueError(
            f"matrix at flat index {offset + i} has determinant -1 (a reflection, not a rotation)"
        )
    # Shepperd: the symmetric matrix K = 4 q q^T from the entries of M; use the row of the
    # largest diagonal entry 4 q_k² (largest of trace, m00, m11, m22), which is >= 1.
    t0 = 1.0 + m00 + m11 + m22
    t1 = 1.0 + m00 - m11 - m22
    t2 = 1.0 - m00 + m11 - m22
    t3 = 1.0 - m00 - m11 + m22
    s01 = m21 - m12
    s02 = m02 - m20
    s03 = m10 - m01
    s12 = m10 + m01
    s13 = m02 + m20
    s23 = m21 + m12
    k = np.argmax(np.stack((t0, t1, t2, t3)), axis=0)
    r0 = np.choose(k, (t0, s01, s02, s03))
    r1 = np.choose(k, (s01, t1, s12, s13))
    r2 = np.choose(k, (s02, s12, t2, s23))
    r3 = np.choose(k, (s03, s13, s23, t3))
    # normalize (also projects slightly non-orthonormal input onto the unit sphere) and pick
    # the sign with q0 >= 0
    scale = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2 + r3 * r3)
    np.divide(np.copysign(1.0, r0), scale, out=scale)
    o = out.T
    np.multiply(r0, scale, out=o[0])  # = |r0| / |r| >= 0
    np.multiply(r1, scale, out=o[1])
    np.multiply(r2, scale, out=o[2])
    np.multiply(r3, scale, out=o[3])
    zero = o[0] == 0.0
    if np.any(zero):
        # q0 == 0 (a half turn): make the first nonzero of (q1, q2, q3) positive
        v = out[zero, 1:]
        first = np.argmax(v != 0.0, axis=1)
        sign = np.copysign(1.0, v[np.arange(v.shape[0]), first])
        out[zero, 1:] = v * sign[:, None]
        out[zero, 0] = 0.0


def from_matrix(m, atol: float = 1e-6, *, orthonormalize: bool = False) -> np.ndarray:
    """Unit quaternion of the rotation matrix ``m``, by Shepperd's method.

    The branch is chosen on the largest of ``trace(m)``, ``m00``, ``m11``, ``m22``, so the result
    is accurate for every angle, including exactly ``pi`` and angles within 1e-9 of ``pi``.
    Sign convention: ``q0 >= 0``; if ``q0 == 0`` (a half turn) the first nonzero of
    ``(q1, q2, q3)`` is positive.  The result is normalized, so matrices that are orthonormal to
    within ``atol`` give unit quaternions.

    Parameters
    ----------
    m : array_like, shape (..., 3, 3)
        Rotation matrices (columns T, N, B); finite.
    atol : float, default 1e-6
        Without ``orthonormalize``: the largest accepted ``||m^T m - I||_F``.  Not used with it.
    orthonormalize : bool, default False (keyword only)
        If True, accept any ``m`` with ``det m > 0`` (drifted frames, rounded or noisy data) and
        return the quaternion of the rotation nearest to it in the Frobenius norm (SVD polar
        decomposition, as scipy's ``Rotation.from_matrix`` does).  As fast as scipy, and 20-30x
        slower than the validating path: one LAPACK SVD per matrix.

    Returns
    -------
    q : ndarray, shape (..., 4)
        Unit quaternions, scalar first, with the sign convention above.

    Raises
    ------
    ValueError
        If ``m`` has the wrong shape or non-finite entries; without ``orthonormalize`` if it is
        not orthonormal (``||m^T m - I||_F > atol``) or has determinant -1 (a reflection); with
        it if ``det m <= 0``.  Messages name the flat index of the first bad matrix.

    Examples
    --------
    >>> from_matrix([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]]).round(6)  # a quarter turn about z
    array([0.707107, 0.      , 0.      , 0.707107])
    >>> from_matrix([[0.0, -1.01, 0], [1, 0, 0], [0, 0, 1]], orthonormalize=True).round(6)
    array([0.707107, 0.      , 0.      , 0.707107])
    """
    m = np.asarray(m, dtype=np.float64)
    if m.ndim < 2 or m.shape[-2:] != (3, 3):
        raise ValueError(f"m must have shape (..., 3, 3); got shape {m.shape}")
    lead = m.shape[:-2]
    mf = m.reshape(-1, 3, 3)
    out = np.empty((mf.shape[0], 4))
    if orthonormalize:
        mf = _nearest_rotations(mf)
        atol = 1e-12  # only a check of the SVD's own rounding (~1e-15)
    atol2 = float(atol) ** 2
    for s in _blocks(out.shape[0]):
        _from_matrix_kernel(mf[s], out[s], atol2, s.start)
    return out.reshape(lead + (4,))


def _rotate_kernel(q, v, out):
    q0, q1, q2, q3 = q.T
    x, y, z = v.T
    o = out.T
    # q v q̄ = (q0² - |u|²) v + 2 (u.v) u + 2 q0 (u x v), u = (q1, q2, q3): equals R(q) v for any q
    s = q0 * q0 - q1 * q1 - q2 * q2 - q3 * q3
    d = 2.0 * (q1 * x + q2 * y + q3 * z)
    w = q0 + q0
    np.add(s * x + d * q1, w * (q2 * z - q3 * y), out=o[0])
    np.add(s * y + d * q2, w * (q3 * x - q1 * z), out=o[1])
    np.add(s * z + d * q3, w * (q1 * y - q2 * x), out=o[2])


def rotate(q, v) -> np.ndarray:
    """Rotate vectors: ``v -> q v q̄`` (``v`` as the pure quaternion ``(0, v)``), shape ``(..., 3)``.

    Equals ``to_matrix(q) @ v``; for a unit ``q`` this is the rotation by ``q``.  ``q`` (``(..., 4)``)
    and ``v`` (``(..., 3)``) broadcast.
    """
    q = _as_float(q, 4, "q")
    v = _as_float(v, 3, "v")
    lead, (qf, vf) = _broadcast_flat([q, v], [1, 1])
    out = np.empty((qf.shape[0], 3))
    for s in _blocks(out.shape[0]):
        _rotate_kernel(qf[s], vf[s], out[s])
    return out.reshape(lead + (3,))


# ----------------------------------------------------------------------------------------------
# exp / log / power / rotation vectors


def _exp(v: np.ndarray, name: str) -> np.ndarray:
    """:func:`exp` of a float array ``v`` (..., 3); a non-finite ``v`` raises, naming ``name``."""
    th = _norm3(v)  # NaN or inf exactly where a component is (or |v| overflows)
    if not np.isfinite(th).all():
        _check_finite(v, name)
    small = th < _EXP_TAYLOR
    th2 = th * th
    with np.errstate(invalid="ignore", divide="ignore"):
        sinc = np.where(small, 1.0 - th2 / 6.0 * (1.0 - th2 / 20.0), np.sin(th) / th)
    out = np.empty(v.shape[:-1] + (4,))
    out[..., 0] = np.cos(th)
    out[..., 1:] = v * sinc[..., None]
    return out


def exp(v) -> np.ndarray:
    """Exponential of the pure quaternion ``(0, v)``: ``(cos|v|, v/|v| sin|v|)``.

    Exact and smooth at and near ``v = 0`` (Taylor series of ``sin|v|/|v|`` below
    ``|v| = 1e-3``).  ``exp(theta/2 n)`` is the rotation by ``theta`` about ``n``.

    Parameters
    ----------
    v : array_like, shape (..., 3)
        Vector part of the pure quaternion; finite.

    Returns
    -------
    q : ndarray, shape (..., 4)
        Unit quaternions, scalar first.

    Raises
    ------
    ValueError
        If ``v`` has a NaN or infinite component (the message names ``v`` and the index).

    Examples
    --------
    >>> exp([0.0, 0.0, np.pi / 4]).round(6)
    array([0.707107, 0.      , 0.      , 0.707107])
    """
    return _exp(_as_float(v, 3, "v"), "v")


def log(q) -> np.ndarray:
    """Logarithm of a unit quaternion as a 3-vector: ``log(cos a, n sin a) = a n``, ``a in [0, pi]``.

    The inverse of :func:`exp` on unit quaternions; ``|log q| = theta/2``.  ``q`` need not be unit:
    ``log(q) = log(q/|q|)`` (the scalar part ``ln|q|`` is dropped).  Stable near ``1`` and near
    ``-1``; for ``q = -1`` exactly (every direction is equally valid) it returns ``(pi, 0, 0)``.
    Raises ValueError for a zero quaternion.
    """
    q = _as_float(q, 4, "q")
    w = q[..., 0]
    v = q[..., 1:]
    s = _norm3(v)
    _check_nonzero(np.hypot(s, w))
    a = np.arctan2(s, w)
    pos = s > 0.0
    out = a[..., None] * _unit3(v, pos)  # (not v * a/s, which overflows for tiny s near -1)
    minus_one = ~pos & (w < 0.0)
    if np.any(minus_one):
        out[minus_one] = (np.pi, 0.0, 0.0)
    return out


def power(q, t) -> np.ndarray:
    """``q**t = exp(t log q)`` for unit ``q`` (``q`` is taken as ``q/|q|``); ``t`` broadcasts with ``q``.

    ``power(q, 1) = q``, ``power(q, 0) = 1`` and ``power(q, 0.5)`` squares to ``q``.  With
    ``q = (cos(theta/2), n sin(theta/2))``, ``theta in [0, 2 pi]`` (see :func:`to_axis_angle`),
    ``q**t`` is the rotation by ``t theta`` about ``n``: the sign of ``q`` matters (for ``q0 < 0``
    it is the long way round; use ``q`` with ``q0 >= 0`` for scipy's ``Rotation.__pow__``).
    A NaN or infinite ``t`` raises ValueError (naming ``t`` and the index), as a bad ``q`` does.
    """
    t = np.asarray(t, dtype=np.float64)
    _check_finite(t, "t", vector=False)
    return _exp(t[..., None] * log(q), "t * log(q)")


def from_rotvec(rotvec) -> np.ndarray:
    """Quaternion of the rotation vector ``theta n``: ``exp(rotvec / 2)``.

    Parameters
    ----------
    rotvec : array_like, shape (..., 3)
        Rotation vectors (axis times angle in radians, any finite length).

    Returns
    -------
    q : ndarray, shape (..., 4)
        Unit quaternions, scalar first.

    Raises
    ------
    ValueError
        If ``rotvec`` has a NaN or infinite component (the message names ``rotvec`` and the index).

    Examples
    --------
    >>> from_rotvec([np.pi, 0.0, 0.0]).round(6)
    array([0., 1., 0., 0.])
    """
    return _exp(0.5 * _as_float(rotvec, 3, "rotvec"), "rotvec")


def to_rotvec(q) -> np.ndarray:
    """Rotation vector ``theta n`` with ``theta in [0, pi]`` (scipy's ``as_rotvec`` convention).

    ``q`` and ``-q`` give the same rotation vector (``q`` is first flipped to ``q0 >= 0``).
    """
    q = _as_float(q, 4, "q")
    q = np.where(q[..., :1] < 0.0, -q, q)
    return 2.0 * log(q)


# ----------------------------------------------------------------------------------------------
# interpolation and sign continuity


#: Signs that turn q into its conjugate q̄ by one multiplication.
_CONJ = np.array([1.0, -1.0, -1.0, -1.0])


def _slerp_redo(p, q, t, small, out) -> None:
    """Rewrite the rows of ``out`` where ``ca p + cb q`` loses digits, as ``p exp(t W n)``.

    Those rows are ``W`` below 1e-6 (``sin(t W)/sin W`` is 0/0 at ``W = 0``) and ``t`` outside
    [0, 1] (``ca``, ``cb`` have opposite signs and grow like ``1/sin W``: their sum cancels, and
    it magnifies the rounding of ``|q|`` by ``|t|``).  There the relative rotation
    ``p̄ q = |p|² + p̄ (q - p) = |p||q| (cos W, n sin W)`` is formed from the difference, which is
    exact for nearby ``p``, ``q`` (Sterbenz), so ``W`` and ``n`` are accurate to rounding however
    small ``W`` is; then ``p`` is turned by ``t W`` exactly.  ``q`` is already flipped.
    """
    i = np.flatnonzero(small | (t < 0.0) | (t > 1.0))
    ti, pi, qi = np.take(t, i), np.take(p, i, axis=0), np.take(q, i, axis=0)
    r = np.empty_like(pi)
    _multiply_kernel(pi * _CONJ, qi - pi, r)
    v = r[:, 1:]
    s = _norm3(v)
    w = np.arctan2(s, np.einsum("ij,ij->i", pi, pi) + r[:, 0])
    e = np.empty_like(pi)
    e[:, 0] = np.cos(ti * w)
    f = np.zeros_like(s)
    np.divide(np.sin(ti * w), s, out=f, where=s > 0.0)  # n sin(t W) = v sin(t W) / |v|
    np.multiply(v, f[:, None], out=e[:, 1:])
    _multiply_kernel(pi, e, r)  # exact p at t = 0 (e = 1)
    out[i] = np.where((ti == 1.0)[:, None], qi, r)  # and exact q at t = 1, as the formula is


def _slerp_kernel(p, q, t, out, extrapolate: bool) -> bool:
    """Slerp of one block into ``out``; returns False if ``p`` or ``q`` may hold a NaN or inf.

    The test is the sum of ``d = p.q``: a NaN or infinity anywhere in a row of ``p`` or ``q``
    makes it non-finite (so would an overflow of huge finite input).  ``extrapolate``: some ``t``
    of the whole call lies outside [0, 1].
    """
    p0, p1, p2, p3 = p.T
    q0, q1, q2, q3 = q.T
    d = p0 * q0 + p1 * q1 + p2 * q2 + p3 * q3
    sgn = np.where(d < 0.0, -1.0, 1.0)
    # flip q to the short way
    q0 = q0 * sgn
    q1 = q1 * sgn
    q2 = q2 * sgn
    q3 = q3 * sgn
    # angle between p and q: 2 atan2(|q-p|, |q+p|) is accurate for every angle (arccos is not)
    dm = (q0 - p0) ** 2 + (q1 - p1) ** 2 + (q2 - p2) ** 2 + (q3 - p3) ** 2
    dp = (q0 + p0) ** 2 + (q1 + p1) ** 2 + (q2 + p2) ** 2 + (q3 + p3) ** 2
    om = 2.0 * np.arctan2(np.sqrt(dm), np.sqrt(dp))
    small = om < _SLERP_SMALL_ANGLE
    any_small = bool(np.any(small))
    so = np.sin(np.where(small, 1.0, om)) if any_small else np.sin(om)
    ca = np.sin((1.0 - t) * om) / so
    cb = np.sin(t * om) / so
    o = out.T
    np.add(ca * p0, cb * q0, out=o[0])
    np.add(ca * p1, cb * q1, out=o[1])
    np.add(ca * p2, cb * q2, out=o[2])
    np.add(ca * p3, cb * q3, out=o[3])
    if any_small or extrapolate:
        _slerp_redo(p, np.stack((q0, q1, q2, q3), axis=-1), t, small, out)
    return bool(np.isfinite(d.sum()))


def slerp(p, q, t) -> np.ndarray:
    """Spherical linear interpolation from unit ``p`` (t = 0) to unit ``q`` (t = 1), the short way.

    ``slerp = [sin((1-t) W) p + sin(t W) q] / sin W`` with ``cos W = p.q``, after flipping ``q``
    to ``-q`` where ``p.q < 0`` (so the arc is at most 90° on S³, i.e. a rotation of at most 180°).
    Constant angular speed ``W``: ``slerp(p, q, t)`` is ``p`` turned by ``t W`` along the great
    circle, for every real ``t`` and every ``W``, ``W = 0`` (gives ``p``) and ``W`` far below
    1e-6 included.  Where the formula cancels (``t`` outside [0, 1], or ``W < 1e-6``) it is
    evaluated as ``p exp(t W n)`` with ``p̄ q = |p||q| (cos W, n sin W)`` formed from ``q - p``:
    the angle from ``p`` is then ``t W`` to a few ulps for any ``t`` and ``W``.  Elsewhere the
    formula is used as written.
    Exact at ``t = 0`` (returns ``p``) and ``t = 1`` (returns the flipped ``q``).

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        Unit quaternions (not normalized here), scalar first; finite.
    t : array_like, shape (...)
        Interpolation parameter, any finite real: values outside [0, 1] extrapolate along the
        great circle.  ``p``, ``q`` and ``t`` broadcast against each other.

    Returns
    -------
    ndarray, shape (..., 4)
        The interpolated quaternions.

    Raises
    ------
    ValueError
        If ``p``, ``q`` or ``t`` holds a NaN or infinity (the message names the argument and
        the first bad index).

    Examples
    --------
    >>> z = [0.0, 0.0, 1.0]
    >>> a, b = from_axis_angle(z, 0.0), from_axis_angle(z, 2e-9)  # W = 1e-9 on S³
    >>> round(float(to_axis_angle(slerp(a, b, 1e8))[1]), 14)  # rotated by t * 2 W
    0.2
    """
    p = _as_float(p, 4, "p")
    q = _as_float(q, 4, "q")
    t = np.asarray(t, dtype=np.float64)
    lead, (pf, qf, tf) = _broadcast_flat([p, q, t], [1, 1, 0])
    out = np.empty((pf.shape[0], 4))
    lo, hi = (t.min(), t.max()) if t.size else (0.0, 1.0)  # NaN if any t is NaN
    if not (np.isfinite(lo) and np.isfinite(hi)):
        _check_finite(t, "t", vector=False)
    extrapolate = bool(lo < 0.0 or hi > 1.0)
    checked = False
    for s in _blocks(out.shape[0]):
        if not _slerp_kernel(pf[s], qf[s], tf[s], out[s], extrapolate) and not checked:
            _check_finite(p, "p")
            _check_finite(q, "q")
            checked = True  # all finite: an overflow of huge input, computed as before
    return out.reshape(lead + (4,))


def make_continuous(qs, axis: int = 0) -> np.ndarray:
    """Flip signs along a sequence so that neighbours satisfy ``q_i . q_{i-1} >= 0``.

    ``qs`` has shape ``(..., 4)``; ``axis`` is the sequence axis of that array (counted like a
    numpy axis of ``qs``; it may not be the last, component axis).  The first element keeps its
    sign; every element keeps its rotation (``q`` and ``-q``).  Returns a new array.
    """
    qs = _as_float(qs, 4, "qs")
    if qs.ndim == 1:
        return qs.copy()
    ax = axis + qs.ndim if axis < 0 else axis
    if not 0 <= ax < qs.ndim - 1:
        raise ValueError(
            f"axis {axis} is not a sequence axis of an array of shape {qs.shape} "
            "(the last axis holds the 4 components)"
        )
    x = np.moveaxis(qs, ax, 0)
    d = np.einsum("...i,...i->...", x[1:], x[:-1])
    s = np.empty(x.shape[:-1])
    s[0] = 1.0
    np.cumprod(np.where(d < 0.0, -1.0, 1.0), axis=0, out=s[1:])
    return np.moveaxis(x * s[..., None], 0, ax)
