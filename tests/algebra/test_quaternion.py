"""Tests of pipeline.algebra.quaternion: Part I of the seed, scipy as an oracle, properties, edges."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation, Slerp

from pipeline.algebra import complex2d
from pipeline.algebra import quaternion as Q

PROPS = settings(max_examples=200, deadline=None, database=None)
N_ORACLE = 20_000  # random cases per scipy comparison (>= 10,000)
TAU = 2 * np.pi


# ----------------------------------------------------------------------------------------------
# helpers written independently of the module under test


def seed_R3_axis_angle(theta, n):
    """The seed's R3(theta, n), entry by entry (c = cos theta, s = sin theta, n unit)."""
    n = np.asarray(n, dtype=float)
    n1, n2, n3 = n[..., 0], n[..., 1], n[..., 2]
    c, s = np.cos(theta), np.sin(theta)
    C = 1 - c
    return np.stack(
        [
            np.stack([c + n1**2 * C, n1 * n2 * C - s * n3, n3 * n1 * C + s * n2], -1),
            np.stack([n1 * n2 * C + s * n3, c + n2**2 * C, n3 * n2 * C - s * n1], -1),
            np.stack([n1 * n3 * C - s * n2, n2 * n3 * C + s * n1, c + n3**2 * C], -1),
        ],
        -2,
    )


def seed_R3_q(q):
    """The seed's quadratic form R3(q0, q1, q2, q3), entry by entry."""
    q0, q1, q2, q3 = (np.asarray(q, dtype=float)[..., i] for i in range(4))
    return np.stack(
        [
            np.stack([q0**2 + q1**2 - q2**2 - q3**2, 2 * q1 * q2 - 2 * q0 * q3, 2 * q1 * q3 + 2 * q0 * q2], -1),
            np.stack([2 * q1 * q2 + 2 * q0 * q3, q0**2 - q1**2 + q2**2 - q3**2, 2 * q2 * q3 - 2 * q0 * q1], -1),
            np.stack([2 * q1 * q3 - 2 * q0 * q2, 2 * q2 * q3 + 2 * q0 * q1, q0**2 - q1**2 - q2**2 + q3**2], -1),
        ],
        -2,
    )


def to_scipy(q):
    """Our scalar-first quaternions as a scipy Rotation (scalar last)."""
    return Rotation.from_quat(np.asarray(q)[..., [1, 2, 3, 0]])


def from_scipy(r):
    return r.as_quat()[..., [3, 0, 1, 2]]


def dev_up_to_sign(a, b):
    """Per-row max deviation between a and b, allowing b -> -b."""
    a = np.asarray(a).reshape(-1, 4)
    b = np.asarray(b).reshape(-1, 4)
    return np.minimum(np.abs(a - b).max(axis=1), np.abs(a + b).max(axis=1))


def s3_angle(a, b):
    """Angle between unit 4-vectors, accurate for small and large angles."""
    return 2 * np.arctan2(np.linalg.norm(a - b, axis=-1), np.linalg.norm(a + b, axis=-1))


def plane_angle(a, b, k):
    """Signed angle from (a0, ak) to (b0, bk): cross and dot in exact rational arithmetic.

    For quaternions in the plane spanned by 1 and the k-th unit (rotations about one coordinate
    axis) this is half the rotation angle from a to b, to one rounding, however small it is.
    """
    a0, ak, b0, bk = (Fraction(float(x)) for x in (a[0], a[k], b[0], b[k]))
    return math.atan2(float(a0 * bk - ak * b0), float(a0 * b0 + ak * bk))


def random_unit(rng, n):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def random_axes(rng, n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


# hypothesis strategies
coords = st.floats(min_value=-10, max_value=10, allow_nan=False, allow_infinity=False)
raw_quats = arrays(np.float64, 4, elements=coords).filter(lambda q: np.linalg.norm(q) > 1e-3)
unit_quats = raw_quats.map(lambda q: q / np.linalg.norm(q))
vectors = arrays(np.float64, 3, elements=coords)
axes = vectors.filter(lambda v: np.linalg.norm(v) > 1e-3)
angles = st.floats(min_value=-2 * TAU, max_value=2 * TAU, allow_nan=False)
params = st.floats(min_value=0.0, max_value=1.0, allow_nan=False)


# ----------------------------------------------------------------------------------------------
# Part I of the seed: every formula and claim


def test_units_i_j_k():
    one, i, j, k = np.eye(4)
    for u in (i, j, k):
        assert np.array_equal(Q.multiply(u, u), -one)  # i² = j² = k² = -1
    assert np.array_equal(Q.multiply(i, j), k)  # ij = k, cyclic
    assert np.array_equal(Q.multiply(j, k), i)
    assert np.array_equal(Q.multiply(k, i), j)
    assert np.array_equal(Q.multiply(j, i), -k)  # and anticommuting
    assert np.array_equal(Q.multiply(Q.multiply(i, j), k), -one)  # ijk = -1
    assert np.array_equal(Q.multiply(one, i), i)
    assert np.array_equal(Q.identity(), one)
    assert Q.identity((2, 3)).shape == (2, 3, 4)
    assert np.array_equal(Q.identity(5)[:, 0], np.ones(5))


def test_component_product_equals_scalar_vector_form():
    rng = np.random.default_rng(1)
    q, p = rng.normal(size=(2, 1000, 4))
    got = Q.multiply(q, p)
    q0, qv, p0, pv = q[:, 0], q[:, 1:], p[:, 0], p[:, 1:]
    scalar = q0 * p0 - np.einsum("ij,ij->i", qv, pv)
    vector = q0[:, None] * pv + p0[:, None] * qv + np.cross(qv, pv)
    np.testing.assert_allclose(got[:, 0], scalar, rtol=0, atol=1e-13)
    np.testing.assert_allclose(got[:, 1:], vector, rtol=0, atol=1e-13)


def test_component_product_matches_seed_table():
    # the seed's component table, typed in directly for one concrete pair
    qp = np.array([0.3, -1.2, 2.5, 0.7])
    q = np.array([1.1, 0.4, -0.9, 2.0])
    expect = np.array([
        qp[0] * q[0] - qp[1] * q[1] - qp[2] * q[2] - qp[3] * q[3],
        qp[0] * q[1] + qp[1] * q[0] + qp[2] * q[3] - qp[3] * q[2],
        qp[0] * q[2] + qp[2] * q[0] + qp[3] * q[1] - qp[1] * q[3],
        qp[0] * q[3] + qp[3] * q[0] + qp[1] * q[2] - qp[2] * q[1],
    ])
    np.testing.assert_allclose(Q.multiply(qp, q), expect, rtol=0, atol=1e-15)


def test_pauli_matrix_representation():
    # i, j, k -> -i sigma_x, -i sigma_y, -i sigma_z is a representation of the product
    sx = np.array([[0, 1], [1, 0]], complex)
    sy = np.array([[0, -1j], [1j, 0]])
    sz = np.array([[1, 0], [0, -1]], complex)

    def U(q):
        return q[..., 0, None, None] * np.eye(2) - 1j * (
            q[..., 1, None, None] * sx + q[..., 2, None, None] * sy + q[..., 3, None, None] * sz
        )

    rng = np.random.default_rng(2)
    q, p = rng.normal(size=(2, 500, 4))
    np.testing.assert_allclose(U(Q.multiply(q, p)), U(q) @ U(p), atol=1e-12)


def test_to_matrix_is_the_seed_quadratic_form():
    rng = np.random.default_rng(3)
    q = rng.normal(size=(5000, 4)) * rng.uniform(0.1, 10, size=(5000, 1))
    np.testing.assert_allclose(Q.to_matrix(q), seed_R3_q(q), rtol=1e-13, atol=1e-12)


def test_columns_orthogonal_with_length_norm_squared_for_nonunit_q():
    rng = np.random.default_rng(4)
    q = rng.normal(size=(5000, 4)) * rng.uniform(0.1, 10, size=(5000, 1))
    R = Q.to_matrix(q)
    gram = np.einsum("nki,nkj->nij", R, R)  # col_i . col_j
    s2 = np.sum(q * q, axis=1) ** 2  # (q0² + q1² + q2² + q3²)²
    np.testing.assert_allclose(gram, s2[:, None, None] * np.eye(3), rtol=0, atol=1e-13 * s2.max())
    np.testing.assert_allclose(np.diagonal(gram, axis1=1, axis2=2), np.repeat(s2[:, None], 3, 1), rtol=1e-13)
    # for unit q: a rotation (orthonormal, det +1)
    u = q / np.linalg.norm(q, axis=1, keepdims=True)
    Ru = Q.to_matrix(u)
    np.testing.assert_allclose(np.einsum("nki,nkj->nij", Ru, Ru), np.broadcast_to(np.eye(3), Ru.shape), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(Ru), 1.0, atol=1e-14)


def test_q_and_minus_q_give_the_same_matrix():
    rng = np.random.default_rng(5)
    q = rng.normal(size=(2000, 4))
    assert np.array_equal(Q.to_matrix(q), Q.to_matrix(-q))


def test_product_is_matrix_product():
    rng = np.random.default_rng(6)
    qp, q = rng.normal(size=(2, 2000, 4))
    # holds for non-unit q too: both sides scale by |q'|²|q|²
    np.testing.assert_allclose(Q.to_matrix(Q.multiply(qp, q)), Q.to_matrix(qp) @ Q.to_matrix(q),
                               rtol=1e-12, atol=1e-12)
    u, v = Q.normalize(qp), Q.normalize(q)
    np.testing.assert_allclose(Q.to_matrix(Q.multiply(u, v)), Q.to_matrix(u) @ Q.to_matrix(v), atol=1e-14)


def test_axis_angle_quaternion_makes_seed_axis_angle_matrix():
    rng = np.random.default_rng(7)
    n = random_axes(rng, 5000)
    theta = rng.uniform(-2 * TAU, 2 * TAU, 5000)
    q = Q.from_axis_angle(n, theta)
    np.testing.assert_allclose(q[:, 0], np.cos(theta / 2), atol=1e-15)
    np.testing.assert_allclose(q[:, 1:], n * np.sin(theta / 2)[:, None], atol=1e-15)
    np.testing.assert_allclose(Q.to_matrix(q), seed_R3_axis_angle(theta, n), atol=1e-14)
    # axis of any length is normalized first
    np.testing.assert_allclose(Q.from_axis_angle(3.5 * n, theta), q, atol=1e-15)


def test_trace_gives_the_angle():
    rng = np.random.default_rng(8)
    n = random_axes(rng, 5000)
    theta = rng.uniform(0, np.pi, 5000)
    M = Q.to_matrix(Q.from_axis_angle(n, theta))
    tr = np.trace(M, axis1=1, axis2=2)
    np.testing.assert_allclose(tr, 1 + 2 * np.cos(theta), atol=1e-14)
    keep = (theta > 1e-3) & (theta < np.pi - 1e-3)  # arccos is ill-conditioned at the ends
    np.testing.assert_allclose(np.arccos((tr[keep] - 1) / 2), theta[keep], atol=1e-10)


def test_antisymmetric_part_gives_the_axis():
    rng = np.random.default_rng(9)
    n = random_axes(rng, 5000)
    theta = rng.uniform(0.01, np.pi - 0.01, 5000)
    M = Q.to_matrix(Q.from_axis_angle(n, theta))
    s = np.sin(theta)
    n1, n2, n3 = n.T
    z = np.zeros_like(s)
    seed = np.stack([
        np.stack([z, -2 * n3 * s, 2 * n2 * s], -1),
        np.stack([2 * n3 * s, z, -2 * n1 * s], -1),
        np.stack([-2 * n2 * s, 2 * n1 * s, z], -1),
    ], -2)
    A = M - np.swapaxes(M, 1, 2)
    np.testing.assert_allclose(A, seed, atol=1e-14)
    axis = np.stack([A[:, 2, 1], A[:, 0, 2], A[:, 1, 0]], -1) / (2 * s[:, None])
    np.testing.assert_allclose(axis, n, atol=1e-12)


@pytest.mark.parametrize("k", [1, 2, 3])
def test_two_zero_components_give_a_2d_rotation(k):
    # the seed's hint: q1 = q2 = 0 (or any other pair) leaves the 2D matrix R2(a, b)
    rng = np.random.default_rng(10 + k)
    theta = rng.uniform(-TAU, TAU, 200)
    a, b = np.cos(theta / 2), np.sin(theta / 2)
    q = np.zeros((200, 4))
    q[:, 0], q[:, k] = a, b
    R = Q.to_matrix(q)
    others = [i for i in range(3) if i != k - 1]  # the plane perpendicular to axis k
    i, j = others if k != 2 else (2, 0)  # right-handed: (y,z) for x, (z,x) for y, (x,y) for z
    block = R[:, [i, j]][:, :, [i, j]]
    R2 = np.stack([np.stack([a**2 - b**2, -2 * a * b], -1), np.stack([2 * a * b, a**2 - b**2], -1)], -2)
    np.testing.assert_allclose(block, R2, atol=1e-15)
    np.testing.assert_allclose(block, complex2d.frame_matrix(np.stack([a, b], -1)), atol=1e-15)
    np.testing.assert_allclose(block, complex2d.frame_matrix_from_angle(theta), atol=1e-14)
    assert np.allclose(R[:, k - 1, k - 1], 1.0) and np.allclose(R[:, k - 1, others], 0.0)
    assert np.allclose(R[:, others, k - 1], 0.0)


def test_quaternion_vector_points_along_the_axis():
    rng = np.random.default_rng(11)
    n = random_axes(rng, 2000)
    theta = rng.uniform(0.1, TAU - 0.1, 2000)
    q = Q.from_axis_angle(n, theta)
    # the axis is the eigenvector (fixed by the rotation); |q_vec| = sin(theta/2)
    np.testing.assert_allclose(Q.rotate(q, n), n, atol=1e-14)
    np.testing.assert_allclose(Q.to_matrix(q) @ n[:, :, None], n[:, :, None], atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(q[:, 1:], axis=1), np.abs(np.sin(theta / 2)), atol=1e-15)
    # and a vector perpendicular to it turns by theta, counter-clockwise about n
    u = np.cross(n, random_axes(rng, 2000))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    w = Q.rotate(q, u)
    np.testing.assert_allclose(np.einsum("ij,ij->i", u, w), np.cos(theta), atol=1e-14)
    np.testing.assert_allclose(np.einsum("ij,ij->i", np.cross(u, w), n), np.sin(theta), atol=1e-14)


def test_rotate_is_q_v_qbar_and_matrix_product():
    rng = np.random.default_rng(12)
    q = rng.normal(size=(3000, 4))  # not normalized: still q v q̄ = R3(q) v
    v = rng.normal(size=(3000, 3))
    pure = np.concatenate([np.zeros((3000, 1)), v], axis=1)
    qvq = Q.multiply(Q.multiply(q, pure), Q.conjugate(q))
    got = Q.rotate(q, v)
    np.testing.assert_allclose(qvq[:, 0], 0.0, atol=1e-12)
    np.testing.assert_allclose(got, qvq[:, 1:], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(got, np.einsum("nij,nj->ni", Q.to_matrix(q), v), rtol=1e-12, atol=1e-12)


def test_matrix_inverts_to_quaternion_up_to_sign():
    rng = np.random.default_rng(13)
    q = random_unit(rng, 5000)
    back = Q.from_matrix(Q.to_matrix(q))
    assert np.all(back[:, 0] >= 0)
    assert dev_up_to_sign(back, q).max() < 1e-14


def test_belt_trick_paths():
    u = np.linspace(0, 1, 101)
    z = np.array([0.0, 0.0, 1.0])
    # a 2 pi twist returns the frame to the identity but ends the quaternion path at -1
    q2 = Q.from_axis_angle(z, TAU * u)
    np.testing.assert_allclose(Q.to_matrix(q2[-1]), np.eye(3), atol=1e-15)
    np.testing.assert_allclose(q2[-1], [-1, 0, 0, 0], atol=1e-15)
    # a 4 pi twist is a closed loop; docs/design.md §4: the explicit shrinking family
    phi = TAU * u
    for s in np.linspace(0, 1, 11):
        psi = np.pi / 2 * (1 - s)
        c2, s2, sc = np.cos(psi) ** 2, np.sin(psi) ** 2, np.sin(psi) * np.cos(psi)
        fam = np.stack([c2 + s2 * np.cos(phi), 0 * phi, sc * (1 - np.cos(phi)), np.sin(psi) * np.sin(phi)], -1)
        np.testing.assert_allclose(Q.norm(fam), 1.0, atol=1e-15)
        np.testing.assert_allclose(fam[[0, -1]], [[1, 0, 0, 0]] * 2, atol=1e-15)
        if s == 0:
            np.testing.assert_allclose(fam, Q.from_axis_angle(z, 2 * phi), atol=1e-15)  # 4 pi about z
        if s == 1:
            np.testing.assert_allclose(fam, Q.identity(101), atol=1e-15)


# ----------------------------------------------------------------------------------------------
# scipy.spatial.transform.Rotation as an oracle (scalar-last there)
# Tolerances: 1e-12 absolute for every comparison (the observed deviations are ~1e-15).


@pytest.fixture(scope="module")
def oracle_data():
    rng = np.random.default_rng(20010812)
    return {
        "p": random_unit(rng, N_ORACLE),
        "q": random_unit(rng, N_ORACLE),
        "v": rng.normal(size=(N_ORACLE, 3)) * 3,
        "n": random_axes(rng, N_ORACLE),
        "theta": rng.uniform(-TAU, TAU, N_ORACLE),
        "t": rng.uniform(0, 1, N_ORACLE),
        "raw": rng.normal(size=(N_ORACLE, 4)) * rng.uniform(0.1, 10, size=(N_ORACLE, 1)),
    }


def test_oracle_multiply(oracle_data):
    p, q = oracle_data["p"], oracle_data["q"]
    ref = from_scipy(to_scipy(p) * to_scipy(q))  # scipy composes like the matrices: R(p) R(q)
    assert dev_up_to_sign(Q.multiply(p, q), ref).max() < 1e-12


def test_oracle_to_matrix(oracle_data):
    p, raw = oracle_data["p"], oracle_data["raw"]
    assert np.abs(Q.to_matrix(p) - to_scipy(p).as_matrix()).max() < 1e-12
    # non-unit input: ours is |q|² times the rotation, scipy normalizes
    s2 = np.sum(raw * raw, axis=1)[:, None, None]
    assert np.abs(Q.to_matrix(raw) / s2 - to_scipy(raw).as_matrix()).max() < 1e-12


def test_oracle_from_matrix(oracle_data):
    M = to_scipy(oracle_data["p"]).as_matrix()
    ours = Q.from_matrix(M)
    assert dev_up_to_sign(ours, from_scipy(Rotation.from_matrix(M))).max() < 1e-12
    assert dev_up_to_sign(ours, oracle_data["p"]).max() < 1e-12
    assert np.all(ours[:, 0] >= 0)


def test_oracle_rotate(oracle_data):
    p, v = oracle_data["p"], oracle_data["v"]
    assert np.abs(Q.rotate(p, v) - to_scipy(p).apply(v)).max() < 1e-12


def test_oracle_axis_angle_via_rotvec(oracle_data):
    n, theta, p = oracle_data["n"], oracle_data["theta"], oracle_data["p"]
    ref = from_scipy(Rotation.from_rotvec(theta[:, None] * n))
    assert dev_up_to_sign(Q.from_axis_angle(n, theta), ref).max() < 1e-12
    assert dev_up_to_sign(Q.from_rotvec(theta[:, None] * n), ref).max() < 1e-12
    axis, angle = Q.to_axis_angle(p)
    assert np.all((angle >= 0) & (angle <= TAU))
    # scipy's rotation vector has length in [0, pi]: angle > pi is 2 pi - angle about -axis
    rotvec = np.where((angle > np.pi)[:, None], -(TAU - angle)[:, None] * axis, angle[:, None] * axis)
    ref_rv = to_scipy(p).as_rotvec()
    assert np.abs(rotvec - ref_rv).max() < 1e-12
    assert np.abs(Q.to_rotvec(p) - ref_rv).max() < 1e-12


def test_oracle_slerp(oracle_data):
    p, q, t = oracle_data["p"], oracle_data["q"], oracle_data["t"]
    ours = Q.slerp(p, q, t)
    rp, rq = to_scipy(p), to_scipy(q)
    ref = rp * Rotation.from_rotvec((rp.inv() * rq).as_rotvec() * t[:, None])
    assert dev_up_to_sign(ours, from_scipy(ref)).max() < 1e-12
    # and scipy's Slerp class itself on a few key sequences
    keys = to_scipy(p[:50])
    times = np.arange(50.0)
    tt = np.linspace(0, 49, 1000)
    seg = np.minimum(tt.astype(int), 48)
    mine = Q.slerp(p[seg], p[seg + 1], tt - seg)
    assert dev_up_to_sign(mine, from_scipy(Slerp(times, keys)(tt))).max() < 1e-12


def test_oracle_power(oracle_data):
    p = oracle_data["p"][:2000]
    p = np.where(p[:, :1] < 0, -p, p)  # scipy powers the rotation (angle <= pi): use q0 >= 0
    r = to_scipy(p)
    for t in (0.5, 1.0 / 3.0, 2.0, -0.75):
        assert dev_up_to_sign(Q.power(p, t), from_scipy(r**t)).max() < 1e-12


# ----------------------------------------------------------------------------------------------
# property tests (hypothesis)


@PROPS
@given(unit_quats)
def test_prop_from_matrix_round_trip(q):
    M = Q.to_matrix(q)
    back = Q.from_matrix(M)
    assert back[0] >= 0
    assert dev_up_to_sign(back, q).max() < 1e-14
    assert np.abs(Q.to_matrix(back) - M).max() < 1e-14


@PROPS
@given(raw_quats)
def test_prop_axis_angle_round_trip(q):
    axis, angle = Q.to_axis_angle(q)
    assert 0 <= angle <= TAU
    assert abs(np.linalg.norm(axis) - 1) < 1e-15
    # angle in [0, 2 pi] keeps the sign: exactly q/|q| back, not only up to sign
    np.testing.assert_allclose(Q.from_axis_angle(axis, angle), q / np.linalg.norm(q), atol=1e-14)


@PROPS
@given(axes, angles)
def test_prop_axis_angle_from_then_to(n, theta):
    q = Q.from_axis_angle(n, theta)
    axis, angle = Q.to_axis_angle(q)
    assert dev_up_to_sign(Q.from_axis_angle(axis, angle), q).max() < 1e-14
    # same rotation: the angle is theta mod 4 pi about n, or its complement about -n
    nn = n / np.linalg.norm(n)
    if abs(np.sin(theta / 2)) > 1e-6:
        sgn = np.sign(np.dot(axis, nn))
        assert np.abs(axis - sgn * nn).max() < 1e-9
        assert abs(np.cos(angle / 2) - np.cos(theta / 2)) < 1e-12


@PROPS
@given(unit_quats)
def test_prop_exp_log(q):
    v = Q.log(q)
    assert np.linalg.norm(v) <= np.pi + 1e-15
    np.testing.assert_allclose(Q.exp(v), q, atol=1e-14)
    np.testing.assert_allclose(Q.power(q, 1.0), q, atol=1e-14)
    assert np.array_equal(Q.power(q, 0.0), Q.identity())
    h = Q.power(q, 0.5)
    np.testing.assert_allclose(Q.multiply(h, h), q, atol=1e-14)
    a, b = 0.3, -1.7
    np.testing.assert_allclose(Q.multiply(Q.power(q, a), Q.power(q, b)), Q.power(q, a + b), atol=1e-13)


@PROPS
@given(vectors.filter(lambda v: np.linalg.norm(v) < np.pi - 1e-6))
def test_prop_log_exp(v):
    e = Q.exp(v)
    assert abs(Q.norm(e) - 1) < 1e-15
    np.testing.assert_allclose(Q.log(e), v, atol=1e-12)


@PROPS
@given(raw_quats, raw_quats)
def test_prop_norm_conjugate_inverse(q, p):
    qp = Q.multiply(q, p)
    np.testing.assert_allclose(Q.norm(qp), Q.norm(q) * Q.norm(p), rtol=1e-13)
    np.testing.assert_allclose(Q.conjugate(qp), Q.multiply(Q.conjugate(p), Q.conjugate(q)),
                               rtol=1e-13, atol=1e-13 * Q.norm(q) * Q.norm(p))
    assert np.array_equal(Q.conjugate(Q.conjugate(q)), q)
    n2 = np.sum(q * q)
    np.testing.assert_allclose(Q.multiply(q, Q.conjugate(q)), [n2, 0, 0, 0], rtol=1e-14, atol=1e-13 * n2)
    np.testing.assert_allclose(Q.multiply(Q.inverse(q), q), Q.identity(), atol=1e-14)
    np.testing.assert_allclose(Q.multiply(q, Q.inverse(q)), Q.identity(), atol=1e-14)
    np.testing.assert_allclose(Q.inverse(Q.multiply(q, p)), Q.multiply(Q.inverse(p), Q.inverse(q)),
                               rtol=1e-12, atol=1e-14 / (Q.norm(q) * Q.norm(p)))
    u = Q.normalize(q)
    assert abs(Q.norm(u) - 1) < 1e-15
    np.testing.assert_allclose(Q.inverse(u), Q.conjugate(u), atol=1e-15)


@PROPS
@given(unit_quats, unit_quats)
def test_prop_slerp_endpoints_exact(p, q):
    assume(abs(np.dot(p, q)) > 1e-12)
    qs = q if np.dot(p, q) >= 0 else -q
    assert np.array_equal(Q.slerp(p, q, 0.0), p)
    assert np.array_equal(Q.slerp(p, q, 1.0), qs)
    ends = Q.slerp(p, q, np.array([0.0, 1.0]))
    assert np.array_equal(ends, np.stack([p, qs]))


@PROPS
@given(unit_quats, unit_quats, params, params)
def test_prop_slerp_constant_angular_speed(p, q, t1, t2):
    qs = q if np.dot(p, q) >= 0 else -q
    omega = s3_angle(p, qs)
    a, b = Q.slerp(p, q, np.array([t1, t2]))
    assert abs(Q.norm(a) - 1) < 1e-14
    assert abs(s3_angle(a, b) - abs(t1 - t2) * omega) < 1e-12
    assert abs(s3_angle(p, a) - t1 * omega) < 1e-12


@PROPS
@given(unit_quats, unit_quats, params)
def test_prop_slerp_short_way(p, q, t):
    assume(abs(np.dot(p, q)) > 1e-12)
    s = Q.slerp(p, q, t)
    # q and -q give bit-identical results, and the arc stays within 90° of both ends on S³
    assert np.array_equal(s, Q.slerp(p, -q, t))
    qs = q if np.dot(p, q) >= 0 else -q
    assert np.dot(s, p) >= -1e-15 and np.dot(s, qs) >= -1e-15
    assert s3_angle(p, qs) <= np.pi / 2 + 1e-15
    # the interpolated rotation angle from p is at most 180°
    assert Q.to_axis_angle(Q.multiply(Q.conjugate(p), s))[1] <= np.pi + 1e-12


@PROPS
@given(unit_quats, st.floats(min_value=1e-14, max_value=1e-5), params)
def test_prop_slerp_nearly_equal_ends(p, eps, t):
    # p and q within a tiny angle: still unit, on the arc, no NaN (no 0/0 below 1e-6)
    rng = np.random.default_rng(int(eps * 1e18) % 2**32)
    d = rng.normal(size=4)
    d -= np.dot(d, p) * p
    d /= np.linalg.norm(d)
    q = np.cos(eps) * p + np.sin(eps) * d
    s = Q.slerp(p, q, t)
    assert np.all(np.isfinite(s))
    assert abs(Q.norm(s) - 1) < 1e-15
    expect = np.cos(t * eps) * p + np.sin(t * eps) * d
    assert np.abs(s - expect).max() < 1e-15


# ----------------------------------------------------------------------------------------------
# slerp: tiny angles and extrapolation far outside [0, 1]

SLERP_OMEGAS = (1e-300, 1e-15, 1e-12, 1e-9, 1e-7, 9.99e-7, 1e-6, 1.0001e-6, 3e-6, 1e-4, 0.3)
SLERP_TS = (-3e5, -1e3, -2.5, -0.5, 0.3, 0.999, 1.7, 10.0, 1e3, 1e5, 1e6, 3e8, 1e15)


@pytest.mark.parametrize("k", [1, 2, 3])
def test_slerp_turns_by_t_omega_about_one_axis(k):
    # a, b rotations about coordinate axis k, Omega apart: slerp(a, b, t) is a turned by t Omega,
    # for tiny Omega and for t far outside [0, 1] (below 1e-6 the old nlerp fallback gave
    # 0.0999 for 0.1 at t = 1e5).  Omega is measured on the given floats a, b and the result
    # angle on the output, both exactly (rational cross and dot), so the bound is rounding only.
    rng = np.random.default_rng(40 + k)
    axis = np.eye(3)[k - 1]
    checked = 0
    for alpha in rng.uniform(-6, 6, 4):
        for w in SLERP_OMEGAS:
            a = Q.from_axis_angle(axis, alpha)
            b = Q.from_axis_angle(axis, alpha + 2 * w)
            omega = 2 * plane_angle(a, b, k)  # rotation angle from a to b (S³ angle 2 w)
            ts = np.array([t for t in SLERP_TS if abs(t * omega) <= 6.0])
            got = Q.slerp(a, b, ts)
            for t, s in zip(ts, got, strict=True):
                turned = 2 * plane_angle(a, s, k)
                err = abs(turned - t * omega)
                assert err <= 4 * 2.2e-16 * (1 + abs(t * omega)), (alpha, w, t, turned, t * omega)
                checked += 1
            # and the whole quaternion is the closed form: a rotation by alpha + t Omega
            np.testing.assert_allclose(got, Q.from_axis_angle(axis, alpha + ts * omega), rtol=0,
                                       atol=8e-16 * (1 + np.abs(ts * omega)).max())
    assert checked > 300


def test_slerp_issue_example_and_equal_ends():
    z = np.array([0.0, 0.0, 1.0])
    a, b = Q.identity(), Q.from_axis_angle(z, 1.8e-6)  # S³ angle 9e-7 (rotation 1.8e-6)
    s3 = Q.to_axis_angle(Q.slerp(a, b, 1e5))[1] / 2
    assert abs(s3 - 0.09) < 1e-15  # the old nlerp fallback: 0.08976
    # W = 0 exactly: every t gives p itself, bit for bit
    rng = np.random.default_rng(44)
    p = random_unit(rng, 50)
    for t in (-1e300, -1e8, -3.0, 0.25, 2.0, 1e5, 1e300):
        assert np.array_equal(Q.slerp(p, p, t), p), t
        assert np.array_equal(Q.slerp(p, -p, t), p), t  # -p is p, the short way


def test_slerp_extrapolates_generic_pairs_along_the_great_circle():
    # generic p and direction: q = p exp(w n); slerp(p, q, t) = p exp(t w n).  q is rounded, and
    # extrapolation magnifies that rounding |t|-fold (eps/w in the direction of q - p, times t w),
    # hence the |t|-proportional bound; the old code was off by up to 0.5 here
    rng = np.random.default_rng(45)
    n = 400
    p = random_unit(rng, n)
    axis = random_axes(rng, n)
    w = 10.0 ** rng.uniform(-13, -1, n)
    t = np.where(rng.uniform(size=n) < 0.5, -1, 1) * rng.uniform(0.01, 3.0, n) / w
    q = Q.multiply(p, Q.exp(w[:, None] * axis))
    expect = Q.multiply(p, Q.exp((t * w)[:, None] * axis))
    got = Q.slerp(p, q, t)
    err = np.abs(got - expect).max(axis=1)
    assert np.all(err <= 8 * 2.2e-16 * (1 + np.abs(t))), err.max()
    np.testing.assert_allclose(Q.norm(got), 1.0, atol=1e-15)


def test_slerp_tiny_angles_match_scipy_within_unit_interval():
    rng = np.random.default_rng(46)
    n = 2000
    p = random_unit(rng, n)
    w = 10.0 ** rng.uniform(-15, -5, n)
    q = Q.multiply(p, Q.exp(w[:, None] * random_axes(rng, n)))
    t = rng.uniform(0, 1, n)
    t[:10], t[10:20] = 0.0, 1.0
    rp, rq = to_scipy(p), to_scipy(q)
    ref = rp * Rotation.from_rotvec((rp.inv() * rq).as_rotvec() * t[:, None])
    assert dev_up_to_sign(Q.slerp(p, q, t), from_scipy(ref)).max() < 1e-15
    # scipy's Slerp class on one key sequence of tiny steps
    keys = Q.multiply(p[0], Q.exp(np.cumsum(w[:40])[:, None] * random_axes(rng, 1)))
    tt = np.linspace(0, 39, 500)
    seg = np.minimum(tt.astype(int), 38)
    mine = Q.slerp(keys[seg], keys[seg + 1], tt - seg)
    assert dev_up_to_sign(mine, from_scipy(Slerp(np.arange(40.0), to_scipy(keys))(tt))).max() < 1e-15


@PROPS
@given(st.integers(min_value=1, max_value=60), st.integers(min_value=0, max_value=2**31))
def test_prop_make_continuous(n, seed):
    rng = np.random.default_rng(seed)
    smooth = Q.from_axis_angle(random_axes(rng, 1)[0] + 0.1 * rng.normal(size=(n, 3)),
                               np.linspace(0, 3 * TAU, n))
    flips = rng.choice([-1.0, 1.0], size=n)
    qs = smooth * flips[:, None]
    out = Q.make_continuous(qs)
    assert out.shape == qs.shape
    assert np.all(np.einsum("ij,ij->i", out[1:], out[:-1]) >= 0)
    assert np.array_equal(out[0], qs[0])
    assert np.array_equal(np.abs(out), np.abs(qs))  # only signs change
    assert np.array_equal(Q.make_continuous(out), out)  # idempotent
    # along another axis of a stack
    stack = np.stack([qs, -qs], axis=1)  # (n, 2, 4), sequence along axis 0
    out2 = Q.make_continuous(np.swapaxes(stack, 0, 1), axis=1)
    assert np.array_equal(out2[0], out) and np.array_equal(out2[1], -out)


def test_make_continuous_recovers_a_smooth_path():
    u = np.linspace(0, 1, 400)
    smooth = Q.from_axis_angle([1.0, 2.0, 2.0], 4 * TAU * u)
    rng = np.random.default_rng(14)
    flipped = smooth * rng.choice([-1.0, 1.0], size=400)[:, None]
    out = Q.make_continuous(flipped)
    assert np.array_equal(out, smooth * np.sign(np.dot(flipped[0], smooth[0])))
    with pytest.raises(ValueError, match="axis"):
        Q.make_continuous(flipped, axis=-1)
    with pytest.raises(ValueError, match="axis"):
        Q.make_continuous(flipped, axis=2)


# ----------------------------------------------------------------------------------------------
# matrices at and near a half turn


def test_from_matrix_near_and_at_pi():
    rng = np.random.default_rng(15)
    n = random_axes(rng, 300)
    for theta in (np.pi - 1e-9, np.pi - 1e-12, np.pi, np.pi + 1e-12, np.pi + 1e-9):
        M = seed_R3_axis_angle(np.full(300, theta), n)  # built independently of to_matrix
        q = Q.from_matrix(M)
        expect = Q.from_axis_angle(n, theta)
        assert dev_up_to_sign(q, expect).max() < 1e-12, theta
        assert np.abs(Q.to_matrix(q) - M).max() < 1e-12
        assert np.all(q[:, 0] >= 0)
        # the small scalar part itself is accurate (the trace formula sqrt(1+tr)/2 is not)
        assert np.abs(q[:, 0] - abs(np.cos(theta / 2))).max() < 1e-15


def test_from_matrix_exact_half_turns_and_sign_rule():
    assert np.array_equal(Q.from_matrix(np.eye(3)), [1.0, 0, 0, 0])
    assert np.array_equal(Q.from_matrix(np.diag([1.0, -1, -1])), [0.0, 1, 0, 0])
    assert np.array_equal(Q.from_matrix(np.diag([-1.0, 1, -1])), [0.0, 0, 1, 0])
    assert np.array_equal(Q.from_matrix(np.diag([-1.0, -1, 1])), [0.0, 0, 0, 1])
    for axis in ([1, -1, 0], [0, 1, -2], [-3, 1, 2], [0, 0, -1], [-1, -1, -1]):
        n = np.array(axis, float) / np.linalg.norm(axis)
        M = 2 * np.outer(n, n) - np.eye(3)  # half turn about n (exactly symmetric)
        q = Q.from_matrix(M)
        assert q[0] == 0.0 and not np.signbit(q[0])
        first = q[1:][np.nonzero(q[1:])[0][0]]
        assert first > 0  # documented rule: first nonzero of (q1, q2, q3) positive
        assert dev_up_to_sign(q, np.concatenate([[0.0], n])).max() < 1e-15
        assert np.abs(Q.to_matrix(q) - M).max() < 1e-15


def test_from_matrix_accepts_nearly_orthonormal_within_atol():
    rng = np.random.default_rng(16)
    q = random_unit(rng, 100)
    M = Q.to_matrix(q) + 1e-8 * rng.normal(size=(100, 3, 3))
    back = Q.from_matrix(M)  # default atol = 1e-6
    np.testing.assert_allclose(Q.norm(back), 1.0, atol=1e-15)
    assert dev_up_to_sign(back, q).max() < 1e-7
    with pytest.raises(ValueError, match="not orthonormal"):
        Q.from_matrix(M, atol=1e-10)


def perturbed_rotations(rng, n, noise):
    """Rotation matrices (a quarter of them within 1e-3 of a half turn) plus Gaussian noise."""
    q = random_unit(rng, n)
    q[: n // 4, 0] *= 1e-3 * rng.uniform(size=n // 4)  # q0 small: angles near pi
    q = Q.normalize(q)
    R = Q.to_matrix(q)
    return q, R, R + noise * rng.normal(size=(n, 3, 3))


@pytest.mark.parametrize("noise", [1e-12, 1e-8, 1e-5, 1e-3, 3e-2, 0.2])
def test_from_matrix_orthonormalize_is_the_nearest_rotation(noise):
    rng = np.random.default_rng(int(-np.log10(noise) * 10))
    q, R, M = perturbed_rotations(rng, 4000, noise)
    keep = np.linalg.det(M) > 0.1  # orthonormalizing is for perturbed rotations, not reflections
    M = M[keep]
    got = Q.from_matrix(M, orthonormalize=True)
    # scipy orthonormalizes non-orthonormal input too (SVD, orthogonal Procrustes), except where
    # M M^T is within 1e-12 of I: there it takes M as it is, which is only O(noise) close
    scipy_slack = 10 * noise if noise < 1e-10 else 0.0
    assert dev_up_to_sign(got, from_scipy(Rotation.from_matrix(M))).max() < 1e-13 + scipy_slack
    assert np.all(got[:, 0] >= 0)
    np.testing.assert_allclose(Q.norm(got), 1.0, atol=1e-15)
    # independent of scipy: R* is the nearest rotation iff M = R* P with P = R*^T M symmetric
    # positive definite (the polar decomposition), and no rotation is closer than the one we
    # perturbed.  (LAPACK's own U Vt leaves an asymmetry of ~1.1e-14 here.)
    Rs = Q.to_matrix(got)
    P = np.swapaxes(Rs, 1, 2) @ M
    assert np.abs(P - np.swapaxes(P, 1, 2)).max() < 3e-14
    assert np.all(np.linalg.eigvalsh(P)[:, 0] > 0)
    d_best = np.linalg.norm(Rs - M, axis=(1, 2))
    d_true = np.linalg.norm(R[keep] - M, axis=(1, 2))
    assert np.all(d_best <= d_true + 1e-15)
    if noise >= 1e-5:  # the validating path's normalized Shepperd column is only O(noise) close
        plain = Q.from_matrix(M, atol=10.0)
        assert dev_up_to_sign(plain, got).max() > 10 * noise**2


@PROPS
@given(unit_quats, arrays(np.float64, (3, 3), elements=st.floats(-1, 1)),
       st.floats(min_value=1e-12, max_value=1e-2))
def test_prop_from_matrix_orthonormalize_noise(q, e, scale):
    # a rotation plus noise E maps back within O(|E|) of its quaternion: to first order the
    # nearest rotation turns by |skew(R^T E)|_F / sqrt(2) <= |E|_F / sqrt(2), q by half that
    E = scale * e
    back = Q.from_matrix(Q.to_matrix(q) + E, orthonormalize=True)
    size = np.linalg.norm(E)
    assert dev_up_to_sign(back, q).max() <= 0.5 * size + 1e-15
    assert back[0] >= 0 and abs(Q.norm(back) - 1) < 1e-15
    # exact rotations come back as the validating path gives them
    exact = Q.from_matrix(Q.to_matrix(q), orthonormalize=True)
    assert dev_up_to_sign(exact, Q.from_matrix(Q.to_matrix(q))).max() < 1e-15


def test_from_matrix_orthonormalize_is_keyword_only_and_default_still_validates():
    rng = np.random.default_rng(47)
    _, _, M = perturbed_rotations(rng, 20, 1e-3)
    with pytest.raises(ValueError, match="flat index 0 is not orthonormal"):
        Q.from_matrix(M)
    with pytest.raises(ValueError, match="not orthonormal"):
        Q.from_matrix(M, orthonormalize=False)
    with pytest.raises(TypeError):
        Q.from_matrix(M, 1e-6, True)
    assert Q.from_matrix(M, orthonormalize=True).shape == (20, 4)
    assert Q.from_matrix(M.reshape(4, 5, 3, 3), orthonormalize=True).shape == (4, 5, 4)
    assert Q.from_matrix(np.zeros((0, 3, 3)), orthonormalize=True).shape == (0, 4)
    np.testing.assert_array_equal(Q.from_matrix(M.reshape(4, 5, 3, 3), orthonormalize=True).reshape(20, 4),
                                  Q.from_matrix(M, orthonormalize=True))


def test_errors_from_matrix_orthonormalize():
    M = np.broadcast_to(np.eye(3), (6, 3, 3)).copy()
    M[4] = np.diag([1.0, 1.0, -1.0])
    with pytest.raises(ValueError, match=r"flat index 4 has determinant -1 <= 0 \(a reflection"):
        Q.from_matrix(M, orthonormalize=True)
    M[4] = np.diag([1.0, 1.0, 0.0])  # singular: no nearest rotation to speak of
    with pytest.raises(ValueError, match=r"flat index 4 has determinant 0 <= 0"):
        Q.from_matrix(M, orthonormalize=True)
    M[4] = np.eye(3)
    M[5, 2, 1] = np.nan
    with pytest.raises(ValueError, match="flat index 5 has non-finite entries"):
        Q.from_matrix(M, orthonormalize=True)
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3, 3\)"):
        Q.from_matrix(np.eye(4), orthonormalize=True)


# ----------------------------------------------------------------------------------------------
# malformed input


def test_errors_from_matrix():
    for bad in (np.eye(4), np.zeros((3, 4)), np.zeros(3), 1.0, np.zeros((2, 2))):
        with pytest.raises(ValueError, match=r"shape \(\.\.\., 3, 3\)"):
            Q.from_matrix(bad)
    for bad in (2 * np.eye(3), np.eye(3) + 1e-5, np.ones((3, 3)), np.zeros((3, 3))):
        with pytest.raises(ValueError, match="not orthonormal"):
            Q.from_matrix(bad)
    R = Q.to_matrix(Q.from_axis_angle([1.0, 2, 3], 0.7))
    for bad in (np.diag([1.0, 1, -1]), -np.eye(3), R @ np.diag([1.0, -1, 1]), -R):
        with pytest.raises(ValueError, match=r"determinant -1 \(a reflection, not a rotation\)"):
            Q.from_matrix(bad)
    for value in (np.nan, np.inf, -np.inf):
        bad = np.eye(3)
        bad[1, 2] = value
        with pytest.raises(ValueError, match="non-finite"):
            Q.from_matrix(bad)


def test_errors_in_large_stacks_name_the_index():
    M = np.broadcast_to(np.eye(3), (10_000, 3, 3)).copy()
    M[9000] = np.diag([1.0, -1, 1])  # in a later block
    with pytest.raises(ValueError, match=r"flat index 9000 .*reflection"):
        Q.from_matrix(M)
    M[9000] = np.eye(3)
    M[7777, 0, 0] = 1.1
    with pytest.raises(ValueError, match=r"flat index 7777 is not orthonormal"):
        Q.from_matrix(M.reshape(100, 100, 3, 3))
    q = np.ones((50, 4))
    q[17] = 0.0
    with pytest.raises(ValueError, match=r"zero quaternion at index \(17,\)"):
        Q.normalize(q)


@pytest.mark.parametrize("fn", [Q.normalize, Q.inverse, Q.to_axis_angle, Q.log])
def test_errors_zero_quaternion(fn):
    with pytest.raises(ValueError, match="zero quaternion"):
        fn(np.zeros(4))
    stack = np.tile([0.5, 0.5, 0.5, 0.5], (6, 1))
    stack[4] = 0.0
    with pytest.raises(ValueError, match="zero quaternion"):
        fn(stack)


@pytest.mark.parametrize("fn", [Q.normalize, Q.inverse, Q.to_axis_angle, Q.log])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_errors_non_finite_quaternion(fn, bad):
    stack = np.tile([0.5, 0.5, 0.5, 0.5], (6, 1))
    stack[3, 2] = bad
    with pytest.raises(ValueError, match=r"quaternion at index \(3,\) has a NaN or infinite component"):
        fn(stack)


def test_errors_wrong_last_axis():
    four = r"shape \(\.\.\., 4\)"
    three = r"shape \(\.\.\., 3\)"
    for fn in (Q.conjugate, Q.norm, Q.normalize, Q.inverse, Q.to_axis_angle, Q.to_matrix, Q.log,
               Q.to_rotvec, Q.make_continuous):
        for bad in (np.zeros(3), np.ones((5, 3)), np.ones((2, 5)), 1.0):
            with pytest.raises(ValueError, match=four):
                fn(bad)
    with pytest.raises(ValueError, match=four):
        Q.multiply(np.ones(4), np.ones(3))
    with pytest.raises(ValueError, match=four):
        Q.multiply(np.ones((2, 3)), np.ones(4))
    with pytest.raises(ValueError, match=four):
        Q.slerp(np.ones(4), np.ones(5), 0.5)
    with pytest.raises(ValueError, match=four):
        Q.power(np.ones(3), 0.5)
    with pytest.raises(ValueError, match=four):
        Q.rotate(np.ones(3), np.ones(3))
    with pytest.raises(ValueError, match=three):
        Q.rotate(np.ones(4), np.ones(4))
    with pytest.raises(ValueError, match=three):
        Q.from_axis_angle(np.ones(4), 1.0)
    with pytest.raises(ValueError, match=three):
        Q.exp(np.ones(4))
    with pytest.raises(ValueError, match=three):
        Q.from_rotvec(np.ones(2))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_errors_non_finite_arguments_name_argument_and_index(bad):
    axes_ = np.tile([0.0, 0.6, 0.8], (5, 1))
    angles_ = np.linspace(0, 1, 5)
    a = axes_.copy()
    a[2, 1] = bad
    with pytest.raises(ValueError, match=r"axis at index \(2,\) has a NaN or infinite component"):
        Q.from_axis_angle(a, angles_)  # was a half-NaN quaternion
    with pytest.raises(ValueError, match=r"axis at index \(\) has a NaN or infinite component"):
        Q.from_axis_angle(a[2], 1.0)
    g = angles_.copy()
    g[3] = bad
    with pytest.raises(ValueError, match=r"angle at index \(3,\) is NaN or infinite"):
        Q.from_axis_angle(axes_, g)
    with pytest.raises(ValueError, match=r"angle at index \(3,\) is NaN or infinite"):
        Q.from_axis_angle(axes_[0], g)  # broadcast: the index is the argument's own
    v = 0.3 * axes_.reshape(5, 1, 3).copy()
    v[4, 0, 2] = bad
    with pytest.raises(ValueError, match=r"v at index \(4, 0\) has a NaN or infinite component"):
        Q.exp(v)
    with pytest.raises(ValueError, match=r"rotvec at index \(4, 0\) has a NaN or infinite component"):
        Q.from_rotvec(v)
    p = Q.from_axis_angle(axes_, angles_)
    q = Q.from_axis_angle(axes_, angles_ + 0.5)
    t = np.linspace(0, 1, 5)
    for name, args in (("p", (p, q, t)), ("q", (p, q, t)), ("t", (p, q, t))):
        args = [x.copy() for x in args]
        i = "pqt".index(name)
        if name == "t":
            args[i][1] = bad
        else:
            args[i][1, 3] = bad
        kind = "is NaN or infinite" if name == "t" else "has a NaN or infinite component"
        with pytest.raises(ValueError, match=rf"{name} at index \(1,\) {kind}"):
            Q.slerp(*args)
    with pytest.raises(ValueError, match=r"p at index \(\) has a NaN or infinite component"):
        Q.slerp(np.array([bad, 0, 0, 1.0]), q, 0.5)
    with pytest.raises(ValueError, match=r"t at index \(\) is NaN or infinite"):
        Q.slerp(p, q, bad)
    with pytest.raises(ValueError, match=r"t at index \(2,\) is NaN or infinite"):
        Q.power(p[0], np.array([0.0, 1.0, bad]))


def test_errors_non_finite_in_a_later_block_of_a_large_slerp():
    rng = np.random.default_rng(48)
    p, q = random_unit(rng, 10_000), random_unit(rng, 10_000)
    q[9321, 0] = np.nan
    with pytest.raises(ValueError, match=r"q at index \(9321,\) has a NaN or infinite component"):
        Q.slerp(p, q, 0.5)
    q[9321, 0] = 0.5
    Q.slerp(p, q, 0.5)  # and finite input is accepted


def test_errors_zero_axis():
    with pytest.raises(ValueError, match="zero axis"):
        Q.from_axis_angle([0.0, 0.0, 0.0], 1.0)
    axes_ = np.ones((4, 3))
    axes_[2] = 0
    with pytest.raises(ValueError, match="zero axis"):
        Q.from_axis_angle(axes_, np.ones(4))


# ----------------------------------------------------------------------------------------------
# conventions at special points, broadcasting, stacks


def test_special_values():
    axis, angle = Q.to_axis_angle(Q.identity())
    assert np.array_equal(axis, [1.0, 0, 0]) and angle == 0.0
    axis, angle = Q.to_axis_angle([-1.0, 0, 0, 0])
    assert np.array_equal(axis, [1.0, 0, 0]) and angle == TAU
    axis, angle = Q.to_axis_angle([0.0, 0, 0, 2.0])  # non-unit: norm ignored
    assert np.array_equal(axis, [0.0, 0, 1]) and angle == np.pi
    assert np.array_equal(Q.exp(np.zeros(3)), [1.0, 0, 0, 0])
    assert np.array_equal(Q.log(Q.identity()), np.zeros(3))
    assert np.array_equal(Q.log([-1.0, 0, 0, 0]), [np.pi, 0, 0])
    np.testing.assert_allclose(Q.exp(Q.log([-1.0, 0, 0, 0])), [-1, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(Q.power([-1.0, 0, 0, 0], 0.5), [0, 1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(Q.log([3.0, 0, 0, 4.0]), [0, 0, np.arctan2(4, 3)], atol=1e-15)  # norm dropped
    assert np.array_equal(Q.to_rotvec(Q.identity()), np.zeros(3))
    np.testing.assert_allclose(Q.to_rotvec(-Q.from_axis_angle([0, 1.0, 0], 0.5)), [0, 0.5, 0], atol=1e-15)


def test_exp_and_log_are_smooth_near_zero_and_minus_one():
    # near 0: exp matches the series to full precision on both sides of the switch at 1e-3
    for r in (1e-300, 1e-12, 1e-8, 9.999e-4, 1.0001e-3, 1e-2):
        v = r * np.array([0.6, 0.0, 0.8])
        e = Q.exp(v)
        np.testing.assert_allclose(e, [np.cos(r), *(np.sin(r) * np.array([0.6, 0, 0.8]))], rtol=1e-15, atol=0)
        np.testing.assert_allclose(Q.log(e), v, rtol=1e-14, atol=0)
    # near -1: log recovers angles just below pi
    for gap in (1e-4, 1e-8, 1e-12):
        v = (np.pi - gap) * np.array([0.0, 0.6, -0.8])
        np.testing.assert_allclose(Q.log(Q.exp(v)), v, rtol=0, atol=1e-12)


def test_broadcasting_shapes_and_blocks():
    rng = np.random.default_rng(17)
    single = random_unit(rng, 1)[0]
    many = random_unit(rng, 10_001)  # crosses block boundaries (not a multiple of the block size)
    got = Q.multiply(single, many)
    ref = np.array([Q.multiply(single, m) for m in many[::997]])
    np.testing.assert_array_equal(got[::997], ref)
    assert Q.multiply(np.ones((2, 1, 4)), np.ones((3, 4))).shape == (2, 3, 4)
    assert Q.to_matrix(np.ones(4)).shape == (3, 3)
    assert Q.to_matrix(np.ones((2, 3, 4))).shape == (2, 3, 3, 3)
    assert Q.to_matrix(np.ones((0, 4))).shape == (0, 3, 3)
    assert Q.from_matrix(np.eye(3)).shape == (4,)
    assert Q.from_matrix(np.broadcast_to(np.eye(3), (2, 5, 3, 3))).shape == (2, 5, 4)
    assert Q.rotate(single, np.ones((7, 3))).shape == (7, 3)
    assert Q.rotate(many[:6].reshape(2, 3, 4), np.ones(3)).shape == (2, 3, 3)
    assert Q.from_axis_angle([0, 0, 1.0], np.linspace(0, 1, 9)).shape == (9, 4)
    assert Q.from_axis_angle(np.ones((9, 3)), 0.3).shape == (9, 4)
    assert Q.slerp(single, many[0], np.linspace(0, 1, 11)).shape == (11, 4)
    assert Q.slerp(many[:5], many[5:10], np.linspace(0, 1, 3)[:, None]).shape == (3, 5, 4)
    assert Q.power(single, np.linspace(0, 1, 4)).shape == (4, 4)
    np.testing.assert_allclose(Q.to_matrix(many)[::997], [Q.to_matrix(m) for m in many[::997]], atol=0)
    Ms = Q.to_matrix(many)
    np.testing.assert_array_equal(Q.from_matrix(Ms)[::997], [Q.from_matrix(m) for m in Ms[::997]])
    t = rng.uniform(size=10_001)
    pairs = zip(many[::997], many[::-1][::997], t[::997], strict=True)
    np.testing.assert_array_equal(Q.slerp(many, many[::-1], t)[::997], [Q.slerp(a, b, s) for a, b, s in pairs])
    # integer and list inputs are accepted
    assert np.array_equal(Q.multiply([1, 0, 0, 0], [0, 1, 0, 0]), [0.0, 1, 0, 0])


def test_to_matrix_of_strided_and_fortran_ordered_input():
    """The blocked kernel reads any memory layout: views give the same matrices as copies."""
    rng = np.random.default_rng(29)
    base = rng.normal(size=(2 * 9001, 4))
    want = Q.to_matrix(np.ascontiguousarray(base[::-2]))
    np.testing.assert_array_equal(Q.to_matrix(base[::-2]), want)
    np.testing.assert_array_equal(Q.to_matrix(np.asfortranarray(base[::-2])), want)
    stack = np.moveaxis(base[: 3 * 6000].reshape(4, 3, 6000)[::-1], 0, -1)  # (3, 6000, 4), strided
    np.testing.assert_array_equal(Q.to_matrix(stack), Q.to_matrix(np.ascontiguousarray(stack)))
    np.testing.assert_allclose(want, seed_R3_q(base[::-2]), rtol=1e-13, atol=1e-12)
