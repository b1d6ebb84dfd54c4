"""Tests for pipeline.algebra.rotation4d: x ↦ p x q̄ on R⁴ = H, and its Cl(4,0) rotor."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.algebra.clifford import Algebra, is_versor, sandwich, versor_from_matrix, versor_to_matrix
from pipeline.algebra.rotation4d import (
    cl4_vector_to_quaternion,
    double_rotation_4d,
    isoclinic_decomposition,
    left_isoclinic_matrix,
    left_matrix,
    quaternion_to_cl4_vector,
    right_isoclinic_matrix,
    right_matrix,
    rotate_4d,
    rotation_4d_matrix,
    rotor_4d,
)


def qmul_ref(q, p):
    """Reference product from the seed: q*p = (q0 p0 − q·p, q0 p + p0 q + q × p)."""
    q0, qv = q[..., :1], q[..., 1:]
    p0, pv = p[..., :1], p[..., 1:]
    s = q0 * p0 - np.sum(qv * pv, axis=-1, keepdims=True)
    return np.concatenate([s, q0 * pv + p0 * qv + np.cross(qv, pv)], axis=-1)


def qconj_ref(q):
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def units(rng, n):
    q = rng.standard_normal((n, 4))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


@pytest.fixture
def rng():
    return np.random.default_rng(2024)


@pytest.fixture(scope="module")
def quaternion():
    from pipeline.algebra import quaternion as quat

    return quat


def test_multiplication_matrices_match_the_product(rng):
    p, x = rng.standard_normal((2, 500, 4))
    np.testing.assert_allclose(np.einsum("nij,nj->ni", left_matrix(p), x), qmul_ref(p, x), atol=1e-13)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", right_matrix(p), x), qmul_ref(x, p), atol=1e-13)


def test_multiplication_matrices_match_pipeline_quaternion(quaternion, rng):
    p, x = rng.standard_normal((2, 500, 4))
    np.testing.assert_allclose(np.einsum("nij,nj->ni", left_matrix(p), x), quaternion.multiply(p, x), atol=1e-13)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", right_matrix(p), x), quaternion.multiply(x, p), atol=1e-13)


def test_rotation_matrix_is_special_orthogonal_and_sign_invariant(rng):
    p, q = units(rng, 300), units(rng, 300)
    M = rotation_4d_matrix(p, q)
    assert M.shape == (300, 4, 4)
    np.testing.assert_allclose(np.swapaxes(M, 1, 2) @ M, np.broadcast_to(np.eye(4), M.shape), atol=1e-13)
    np.testing.assert_allclose(np.linalg.det(M), 1.0, atol=1e-12)
    np.testing.assert_allclose(rotation_4d_matrix(-p, -q), M, atol=0)
    np.testing.assert_allclose(rotation_4d_matrix(-p, q), -M, atol=0)  # a single sign flip is −Id ∘ M
    x = rng.standard_normal((300, 4))
    expected = qmul_ref(qmul_ref(p, x), qconj_ref(q))
    np.testing.assert_allclose(rotate_4d(p, q, x), expected, atol=1e-13)
    np.testing.assert_allclose(rotation_4d_matrix(3 * p, 0.5 * q), M, atol=1e-14)  # inputs are normalized


def test_composition_is_a_group_homomorphism(rng):
    p1, q1, p2, q2 = (units(rng, 200) for _ in range(4))
    lhs = rotation_4d_matrix(p1, q1) @ rotation_4d_matrix(p2, q2)
    np.testing.assert_allclose(lhs, rotation_4d_matrix(qmul_ref(p1, p2), qmul_ref(q1, q2)), atol=1e-13)


def test_equal_pair_is_the_3d_rotation(quaternion, rng):
    p = units(rng, 100)
    M = rotation_4d_matrix(p, p)
    np.testing.assert_allclose(M[:, 0], np.broadcast_to([1.0, 0, 0, 0], (100, 4)), atol=1e-14)
    np.testing.assert_allclose(M[:, 1:, 1:], quaternion.to_matrix(p), atol=1e-13)


def test_isoclinic_rotations(rng):
    p, q = units(rng, 50), units(rng, 50)
    L, R = left_isoclinic_matrix(p), right_isoclinic_matrix(q)
    np.testing.assert_allclose(L @ R, R @ L, atol=1e-13)  # left and right isoclinic rotations commute
    np.testing.assert_allclose(L @ R, rotation_4d_matrix(p, q), atol=1e-14)
    x = rng.standard_normal((50, 4))
    # every point turns by the same angle arccos p0: x · (p x) = p0 |x|²
    np.testing.assert_allclose(np.einsum("ni,nij,nj->n", x, L, x), p[:, 0] * np.sum(x * x, -1), atol=1e-12)
    np.testing.assert_allclose(np.einsum("ni,nij,nj->n", x, R, x), q[:, 0] * np.sum(x * x, -1), atol=1e-12)


def test_double_rotation_blocks():
    alpha, beta = 0.4, -1.3
    M = rotation_4d_matrix(*double_rotation_4d(alpha, beta))
    c, s = np.cos, np.sin
    expected = np.array(
        [[c(alpha), -s(alpha), 0, 0], [s(alpha), c(alpha), 0, 0], [0, 0, c(beta), -s(beta)], [0, 0, s(beta), c(beta)]]
    )
    np.testing.assert_allclose(M, expected, atol=1e-14)
    p, q = double_rotation_4d(0.8, 0.8)  # isoclinic: right factor is the identity
    np.testing.assert_allclose(q, [1, 0, 0, 0], atol=1e-15)


def test_isoclinic_decomposition_round_trip(rng):
    for p, q in zip(units(rng, 40), units(rng, 40), strict=True):
        pp, qq = isoclinic_decomposition(rotation_4d_matrix(p, q))
        np.testing.assert_allclose(rotation_4d_matrix(pp, qq), rotation_4d_matrix(p, q), atol=1e-12)
        sign = 1.0 if np.allclose(pp, p, atol=1e-10) else -1.0
        np.testing.assert_allclose(pp, sign * p, atol=1e-10)
        np.testing.assert_allclose(qq, sign * q, atol=1e-10)
        assert pp[np.argmax(np.abs(pp))] > 0
    with pytest.raises(ValueError, match="not a rotation"):
        isoclinic_decomposition(np.diag([1.0, 1.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match="4x4"):
        isoclinic_decomposition(np.eye(3))


def test_cl4_rotor_matches_the_matrix(rng):
    alg = Algebra(4)
    p, q = units(rng, 200), units(rng, 200)
    R = rotor_4d(p, q)
    assert np.all(is_versor(R)) and R.grades_present() == (0, 2, 4)
    np.testing.assert_allclose((R * ~R).coeffs, np.broadcast_to(alg.scalar(1).coeffs, (200, 16)), atol=1e-13)
    np.testing.assert_allclose(versor_to_matrix(R), rotation_4d_matrix(p, q), atol=1e-13)
    x = rng.standard_normal((200, 4))
    got = cl4_vector_to_quaternion(sandwich(R, quaternion_to_cl4_vector(x)))
    np.testing.assert_allclose(got, qmul_ref(qmul_ref(p, x), qconj_ref(q)), atol=1e-13)
    # (p, q) ↦ R is the isomorphism SU(2)×SU(2) → Spin(4): (−1, −1) ↦ −1 (same rotation, the 2:1 kernel),
    # (−1, 1) ↦ I = e1234 (x ↦ −x), not −1
    np.testing.assert_allclose(rotor_4d(-p, -q).coeffs, -R.coeffs, atol=1e-15)
    np.testing.assert_allclose(rotor_4d(-p, q).coeffs, (alg.pseudoscalar() * R).coeffs, atol=1e-15)
    np.testing.assert_allclose(versor_to_matrix(rotor_4d(-p, q)), -rotation_4d_matrix(p, q), atol=1e-13)
    np.testing.assert_array_equal(rotor_4d([1, 0, 0, 0], [1, 0, 0, 0]).coeffs, alg.scalar(1).coeffs)


def test_cl4_rotor_is_a_homomorphism_of_spin4(rng):
    p1, q1, p2, q2 = (units(rng, 100) for _ in range(4))
    lhs = rotor_4d(p1, q1) * rotor_4d(p2, q2)
    rhs = rotor_4d(qmul_ref(p1, p2), qmul_ref(q1, q2))
    np.testing.assert_allclose(lhs.coeffs, rhs.coeffs, atol=1e-13)  # exact, not just up to sign


def test_versor_from_matrix_recovers_the_rotor_up_to_sign(rng):
    alg = Algebra(4)
    for p, q in zip(units(rng, 10), units(rng, 10), strict=True):
        R = rotor_4d(p, q)
        V = versor_from_matrix(alg, rotation_4d_matrix(p, q))
        assert np.allclose(V.coeffs, R.coeffs, atol=1e-10) != np.allclose(V.coeffs, -R.coeffs, atol=1e-10)


def test_malformed_inputs():
    with pytest.raises(ValueError, match="shape \\(\\.\\.\\., 4\\)"):
        rotation_4d_matrix([1, 0, 0], [1, 0, 0, 0])
    with pytest.raises(ValueError, match="zero quaternion"):
        rotation_4d_matrix([0, 0, 0, 0], [1, 0, 0, 0])
    with pytest.raises(ValueError, match="Cl\\(4,0\\)"):
        cl4_vector_to_quaternion(Algebra(3).e(1))
