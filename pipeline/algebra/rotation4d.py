"""Rotations of R⁴ by pairs of unit quaternions: x ↦ p x q̄ (Spin(4) = SU(2) × SU(2)).

A point of R⁴ is a quaternion ``x = (x0, x1, x2, x3)`` (scalar first, shape ``(..., 4)``), product
``q*p = (q0 p0 − q·p, q0 p + p0 q + q × p)`` as in the rest of ``pipeline.algebra``.

* ``left_matrix(p)``  is L(p): ``L(p) x = p x``;   ``right_matrix(q)`` is R(q): ``R(q) x = x q``.
* ``rotation_4d_matrix(p, q) = L(p) R(q̄)`` is the matrix of ``x ↦ p x q̄``: orthogonal, det +1, and
  ``(−p, −q)`` gives the same matrix. ``(p, p)`` fixes the real axis: the 3D rotation ``R(p)`` on (x1, x2, x3).
* Left isoclinic rotations are ``(p, 1)``, right isoclinic ones ``(1, q)``; they commute with each other.
* ``double_rotation_4d(alpha, beta)`` rotates by α in the (1, i) plane and by β in the (j, k) plane.
* ``rotor_4d(p, q)`` is the corresponding rotor of Cl(4,0) under ``x ↔ x0 e1 + x1 e2 + x2 e3 + x3 e4``:
  ``sandwich(rotor_4d(p, q), v(x)) = v(p x q̄)``. ``(p, q) ↦ rotor_4d(p, q)`` is the isomorphism
  SU(2) × SU(2) → Spin(4): ``rotor_4d(−p, −q) = −rotor_4d(p, q)`` (same rotation: the kernel ±1 of
  Spin(4) → SO(4)), while ``rotor_4d(−p, q) = e1234 · rotor_4d(p, q)`` (composed with x ↦ −x).

This module writes the 4×4 multiplication matrices directly and does not depend on
``pipeline.algebra.quaternion``. Inputs are normalized; a zero quaternion raises ValueError.
"""

from __future__ import annotations

import numpy as np

from pipeline.algebra.clifford import Algebra, Multivector, algebra

__all__ = [
    "left_matrix",
    "right_matrix",
    "rotation_4d_matrix",
    "rotate_4d",
    "left_isoclinic_matrix",
    "right_isoclinic_matrix",
    "isoclinic_decomposition",
    "double_rotation_4d",
    "rotor_4d",
    "quaternion_to_cl4_vector",
    "cl4_vector_to_quaternion",
]


def _quat(q, name: str, normalize: bool = True) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.ndim == 0 or q.shape[-1] != 4:
        raise ValueError(f"{name}: expected quaternions of shape (..., 4), got {q.shape}")
    if not normalize:
        return q
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n < 1e-12):
        raise ValueError(f"{name}: zero quaternion cannot be normalized")
    return q / n


def left_matrix(p) -> np.ndarray:
    """L(p), shape (..., 4, 4), with L(p) @ x = p * x (p not normalized)."""
    p0, p1, p2, p3 = np.moveaxis(_quat(p, "left_matrix", normalize=False), -1, 0)
    rows = [
        [p0, -p1, -p2, -p3],
        [p1, p0, -p3, p2],
        [p2, p3, p0, -p1],
        [p3, -p2, p1, p0],
    ]
    return np.moveaxis(np.array(rows), (0, 1), (-2, -1))


def right_matrix(q) -> np.ndarray:
    """R(q), shape (..., 4, 4), with R(q) @ x = x * q (q not normalized)."""
    q0, q1, q2, q3 = np.moveaxis(_quat(q, "right_matrix", normalize=False), -1, 0)
    rows = [
        [q0, -q1, -q2, -q3],
        [q1, q0, q3, -q2],
        [q2, -q3, q0, q1],
        [q3, q2, -q1, q0],
    ]
    return np.moveaxis(np.array(rows), (0, 1), (-2, -1))


def _conj(q: np.ndarray) -> np.ndarray:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def left_isoclinic_matrix(p) -> np.ndarray:
    """x ↦ p x for unit p (normalized here)."""
    return left_matrix(_quat(p, "left_isoclinic_matrix"))


def right_isoclinic_matrix(q) -> np.ndarray:
    """x ↦ x q̄ for unit q (normalized here)."""
    return right_matrix(_conj(_quat(q, "right_isoclinic_matrix")))


def rotation_4d_matrix(p, q) -> np.ndarray:
    """4×4 matrix of x ↦ p x q̄ (p, q normalized; broadcasts over leading axes)."""
    return left_isoclinic_matrix(p) @ right_isoclinic_matrix(q)


def rotate_4d(p, q, x) -> np.ndarray:
    """p x q̄ for points x of shape (..., 4)."""
    x = _quat(x, "rotate_4d", normalize=False)
    return np.einsum("...ij,...j->...i", rotation_4d_matrix(p, q), x)


# Orthonormal basis of 4×4 matrices: L(e_a) R(ē_b), Frobenius norm² 4; M = Σ A_ab L(e_a) R(ē_b).
_BASIS = np.array([[left_matrix(ea) @ right_matrix(_conj(eb)) for eb in np.eye(4)] for ea in np.eye(4)])


def isoclinic_decomposition(M) -> tuple[np.ndarray, np.ndarray]:
    """Unit quaternions (p, q) with rotation_4d_matrix(p, q) = M for M ∈ SO(4).

    The pair is unique up to (−p, −q); the sign is chosen so that p's largest-magnitude component is
    positive. Method: the coefficients A_ab = ¼ tr(B_abᵀ M) of M in the basis B_ab = L(e_a) R(ē_b) form the
    rank-one matrix p qᵀ (van Elfrinkhof's associate matrix), factored by SVD.
    """
    M = np.asarray(M, dtype=float)
    if M.shape != (4, 4):
        raise ValueError(f"isoclinic_decomposition: expected a 4x4 matrix, got shape {M.shape}")
    if not np.allclose(M.T @ M, np.eye(4), atol=1e-8) or np.linalg.det(M) < 0:
        raise ValueError("isoclinic_decomposition: matrix is not a rotation (orthogonal with det +1)")
    A = np.einsum("abij,ij->ab", _BASIS, M) / 4.0
    u, s, vt = np.linalg.svd(A)
    p, q = u[:, 0] * np.sqrt(s[0]), vt[0] * np.sqrt(s[0])
    if p[np.argmax(np.abs(p))] < 0:
        p, q = -p, -q
    return p / np.linalg.norm(p), q / np.linalg.norm(q)


def double_rotation_4d(alpha, beta) -> tuple[np.ndarray, np.ndarray]:
    """(p, q) rotating by α in the (1, i) plane (1 → i) and by β in the (j, k) plane (j → k).

    p = exp(i (α+β)/2), q = exp(i (β−α)/2). Isoclinic when α = ±β (then q = 1 or p = 1).
    """
    a = 0.5 * (np.asarray(alpha, dtype=float) + np.asarray(beta, dtype=float))
    b = 0.5 * (np.asarray(beta, dtype=float) - np.asarray(alpha, dtype=float))
    z = np.zeros(np.broadcast(a, b).shape)
    p = np.stack([np.cos(a) + z, np.sin(a) + z, z, z], axis=-1)
    q = np.stack([np.cos(b) + z, np.sin(b) + z, z, z], axis=-1)
    return p, q


# ---------------------------------------------------------------- Cl(4,0) rotors
def _cl4() -> Algebra:
    return algebra(4)


def quaternion_to_cl4_vector(x) -> Multivector:
    """x0 e1 + x1 e2 + x2 e3 + x3 e4 in Cl(4,0)."""
    return _cl4().vector(_quat(x, "quaternion_to_cl4_vector", normalize=False))


def cl4_vector_to_quaternion(v: Multivector) -> np.ndarray:
    if not isinstance(v, Multivector) or v.algebra != _cl4():
        raise ValueError("cl4_vector_to_quaternion: expected a vector of Cl(4,0)")
    return v.vector_coefficients()


def rotor_4d(p, q) -> Multivector:
    """The Cl(4,0) rotor R with R v(x) R̃ = v(p x q̄) (p, q normalized).

    With I = e1234, P± = (1 ± I)/2 and the commuting triples of bivectors
    J = ((e12+e34)/2, (e13−e24)/2, (e14+e23)/2) (generators of x ↦ i x, j x, k x; J_a² = −P₋) and
    K = ((e12−e34)/2, (e13+e24)/2, (e14−e23)/2) (generators of x ↦ x i, x j, x k; K_a² = −P₊):
    R = [P₊ + p0 P₋ − Σ p_a J_a] [P₋ + q0 P₊ + Σ q_a K_a].

    This is a group isomorphism SU(2) × SU(2) → Spin(4) (products of pairs map to products of rotors,
    exactly, without a sign ambiguity); (−1, −1) ↦ −1 and (−1, 1) ↦ e1234.
    """
    alg = _cl4()
    p = _quat(p, "rotor_4d")
    q = _quat(q, "rotor_4d")
    b = alg.blade
    one = alg.scalar(1.0)
    I4 = alg.pseudoscalar()
    Pp, Pm = (one + I4) * 0.5, (one - I4) * 0.5
    J = [(b("e12") + b("e34")) * 0.5, (b("e13") - b("e24")) * 0.5, (b("e14") + b("e23")) * 0.5]
    K = [(b("e12") - b("e34")) * 0.5, (b("e13") + b("e24")) * 0.5, (b("e14") - b("e23")) * 0.5]
    RL = Pp + Pm * p[..., 0] - J[0] * p[..., 1] - J[1] * p[..., 2] - J[2] * p[..., 3]
    RR = Pm + Pp * q[..., 0] + K[0] * q[..., 1] + K[1] * q[..., 2] + K[2] * q[..., 3]
    return RL * RR
