"""Tests for pipeline.algebra.clifford (Part IV: Clifford algebras).

Oracles: the `kingdon` package (all signatures, including degenerate PGA) and the `clifford` package
(a few signatures: its numba JIT costs about a second per layout), both mapped to our blade order and
signs explicitly through basis-vector permutations; scipy's expm of the left-multiplication matrix for
exponentials; a local quaternion product and `pipeline.algebra.quaternion` for the isomorphisms.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.algebra import complex2d
from pipeline.algebra.clifford import (
    QUATERNION_UNITS_IN_CL3,
    Algebra,
    Multivector,
    complex_to_even_cl2,
    even_cl2_to_complex,
    even_cl3_to_quaternion,
    is_versor,
    pin_element,
    quaternion_to_even_cl3,
    random_pin,
    random_spin,
    reflect,
    rotor,
    rotor_from_reflections,
    sandwich,
    scalar_product,
    twisted_adjoint,
    unit_vector,
    versor_from_matrix,
    versor_to_matrix,
)

# ---------------------------------------------------------------------------------------------- helpers


def qmul_ref(q, p):
    """Reference product from the seed: q*p = (q0 p0 − q·p, q0 p + p0 q + q × p)."""
    q = np.asarray(q, float)
    p = np.asarray(p, float)
    q0, qv = q[..., :1], q[..., 1:]
    p0, pv = p[..., :1], p[..., 1:]
    s = q0 * p0 - np.sum(qv * pv, axis=-1, keepdims=True)
    v = q0 * pv + p0 * qv + np.cross(qv, pv)
    return np.concatenate([s, v], axis=-1)


def qconj_ref(q):
    return np.asarray(q, float) * np.array([1.0, -1.0, -1.0, -1.0])


def rotate_ref(q, v):
    v = np.asarray(v, float)
    vq = np.concatenate([np.zeros(v.shape[:-1] + (1,)), v], axis=-1)
    return qmul_ref(qmul_ref(q, vq), qconj_ref(q))[..., 1:]


def axis_angle_ref(n, theta):
    n = np.asarray(n, float) / np.linalg.norm(n, axis=-1, keepdims=True)
    theta = np.asarray(theta, float)[..., None]
    return np.concatenate([np.cos(theta / 2), np.sin(theta / 2) * n], axis=-1)


def unit_quaternions(rng, n):
    q = rng.standard_normal((n, 4))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def orthonormal_pair(rng, N):
    Q, _ = np.linalg.qr(rng.standard_normal((N, N)))
    return Q[:, 0], Q[:, 1], Q


@pytest.fixture(scope="module")
def quaternion():
    # Deliberately not importorskip: these tests must run against the real module.
    from pipeline.algebra import quaternion as quat

    return quat


SIGNATURES = [(2, 0, 0), (3, 0, 0), (1, 3, 0), (3, 1, 0), (4, 1, 0), (0, 3, 0), (6, 0, 0), (3, 0, 1), (2, 1, 1)]


def _permutation(alg: Algebra, oracle_sig) -> list[int]:
    """perm[i] = oracle bit position of our basis vector e_{i+1}, matching metrics in order of appearance."""
    oracle_sig = [int(s) for s in oracle_sig]
    used: set[int] = set()
    perm = []
    for eta in alg.metric:
        j = next(k for k, s in enumerate(oracle_sig) if s == int(eta) and k not in used)
        used.add(j)
        perm.append(j)
    return perm


def _blade_map(alg: Algebra, perm):
    """For each of our blades (storage order): the oracle bitmask and the sign e_A(ours) = sign · e_A'(oracle)."""
    masks, signs = [], []
    for t in alg.blade_tuples:
        bits = [perm[i - 1] for i in t]
        inversions = sum(1 for a, b in itertools.combinations(bits, 2) if a > b)
        masks.append(sum(1 << b for b in bits))
        signs.append(-1.0 if inversions % 2 else 1.0)
    return masks, np.array(signs)


class KingdonOracle:
    def __init__(self, alg: Algebra):
        import kingdon

        self.alg = alg
        self.k = kingdon.Algebra(alg.p, alg.q, alg.r)
        self.masks, self.signs = _blade_map(alg, _permutation(alg, self.k.signature))

    def to(self, x: Multivector):
        vals = (x.coeffs * self.signs).T  # (dim, batch)
        return self.k.multivector(vals, keys=tuple(self.masks))

    def back(self, km, batch: int) -> np.ndarray:
        got = dict(zip(km.keys(), km.values(), strict=True))
        out = np.zeros((batch, self.alg.dim))
        for pos, (m, s) in enumerate(zip(self.masks, self.signs, strict=True)):
            if m in got:
                out[:, pos] = s * np.broadcast_to(np.asarray(got[m], float), (batch,))
        return out


class CliffordOracle:
    def __init__(self, alg: Algebra):
        import clifford

        self.alg = alg
        self.layout, _ = clifford.Cl(alg.p, alg.q, alg.r) if alg.r else clifford.Cl(alg.p, alg.q)
        perm = _permutation(alg, self.layout.sig)
        masks, self.signs = _blade_map(alg, perm)
        assert self.layout.bladeTupList[1] == (1,)  # clifford numbers basis vectors from 1
        where = {sum(1 << (i - 1) for i in t): k for k, t in enumerate(self.layout.bladeTupList)}
        self.pos = np.array([where[m] for m in masks])

    def to(self, c: np.ndarray):
        v = np.zeros(self.layout.gaDims)
        v[self.pos] = c * self.signs
        return self.layout.MultiVector(v)

    def back(self, mv) -> np.ndarray:
        return mv.value[self.pos] * self.signs


def _close(a, b, tol=1e-10):
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    scale = max(1.0, float(np.abs(a).max(initial=0)), float(np.abs(b).max(initial=0)))
    np.testing.assert_allclose(a, b, rtol=0, atol=tol * scale)


# ---------------------------------------------------------------------------------------------- structure


def test_blade_order_names_and_dimension():
    alg = Algebra(3)
    assert alg.blade_names == ("1", "e1", "e2", "e3", "e12", "e13", "e23", "e123")
    assert alg.blade_masks.tolist() == [0, 1, 2, 4, 3, 5, 6, 7]
    assert alg.grades.tolist() == [0, 1, 1, 1, 2, 2, 2, 3]
    assert Algebra(4, 1).dim == 32 and Algebra(3, 0, 1).n == 4
    assert Algebra(3, 0, 1).metric.tolist() == [1, 1, 1, 0]
    assert Algebra(1, 3).metric.tolist() == [1, -1, -1, -1]
    assert Algebra(3) == Algebra(3, 0, 0) and Algebra(3) != Algebra(2, 1)
    assert repr(Algebra(3, 0, 1)) == "Cl(3,0,1)"
    assert repr(alg.e(1) * 2 - alg.blade("e12")) == "Multivector(Cl(3,0): 2*e1 - 1*e12)"


@pytest.mark.parametrize("sig", [(3, 0, 0), (1, 3, 0), (0, 3, 0), (2, 2, 1), (3, 0, 1), (6, 0, 0)])
def test_anticommutator_is_twice_the_metric(sig):
    alg = Algebra(*sig)
    E = alg.basis_vectors()
    for i, j in itertools.product(range(alg.n), repeat=2):
        ac = E[i] * E[j] + E[j] * E[i]
        expected = 2.0 * alg.metric[i] if i == j else 0.0
        np.testing.assert_array_equal(ac.coeffs, alg.scalar(expected).coeffs)


def test_blade_product_signs():
    a3 = Algebra(3)
    e1, e2, e3 = a3.basis_vectors()
    assert (e1 * e2).coefficient("e12") == 1.0
    assert (e2 * e1).coefficient("e12") == -1.0
    assert (e2 * e1).coefficient("e21") == 1.0
    assert float(a3.blade("e12") * a3.blade("e12")) == -1.0
    assert float(a3.pseudoscalar() * a3.pseudoscalar()) == -1.0
    assert float(Algebra(4).pseudoscalar() ** 2) == 1.0
    assert float(Algebra(1, 3).pseudoscalar() ** 2) == -1.0
    assert float(Algebra(3, 1).e(4) ** 2) == -1.0
    assert float(Algebra(3, 0, 1).e(4) ** 2) == 0.0
    np.testing.assert_array_equal(a3.e(2, 1).coeffs, -a3.blade("e12").coeffs)
    np.testing.assert_array_equal(a3.blade("e31").coeffs, -a3.blade("e13").coeffs)
    np.testing.assert_array_equal(a3.e(3, 1, 2).coeffs, a3.blade("e123").coeffs)
    np.testing.assert_array_equal(a3.e(1, 1).coeffs, a3.scalar(1).coeffs)
    x = a3.from_dict({"1": 2, "e21": 3, "e3": -1})
    np.testing.assert_array_equal(x.coeffs, [2, 0, 0, -1, -3, 0, 0, 0])
    # the published tables agree with the products
    for i, j in itertools.product(range(8), repeat=2):
        bi, bj = Multivector(a3, np.eye(8)[i]), Multivector(a3, np.eye(8)[j])
        expected = np.zeros(8)
        expected[a3.product_index[i, j]] = a3.product_sign[i, j]
        np.testing.assert_array_equal((bi * bj).coeffs, expected)


# ---------------------------------------------------------------------------------------------- oracles


@pytest.mark.parametrize("sig", SIGNATURES, ids=lambda s: "Cl{}{}{}".format(*s))
def test_against_kingdon(sig):
    alg = Algebra(*sig)
    rng = np.random.default_rng(sum(s * 10**i for i, s in enumerate(sig)))
    B = 12
    x = alg.random_multivector(rng, (B,))
    y = alg.random_multivector(rng, (B,))
    orc = KingdonOracle(alg)
    kx, ky = orc.to(x), orc.to(y)
    _close((x * y).coeffs, orc.back(kx * ky, B))
    _close((x ^ y).coeffs, orc.back(kx ^ ky, B))
    _close((x | y).coeffs, orc.back(kx.lc(ky), B))
    _close(x.rc(y).coeffs, orc.back(kx.rc(ky), B))
    _close(scalar_product(x, y), orc.back(kx.sp(ky), B)[:, 0])
    _close((~x).coeffs, orc.back(kx.reverse(), B))
    _close(x.involute().coeffs, orc.back(kx.involute(), B))
    _close(x.conjugate().coeffs, orc.back(kx.conjugate(), B))
    for k in range(alg.n + 1):
        _close(x.grade(k).coeffs, orc.back(kx.grade(k), B))
    # mapping sanity: the round trip is the identity and does not just copy arrays
    _close(orc.back(kx, B), x.coeffs)
    if alg.r:
        assert orc.masks != list(alg.blade_masks)  # kingdon puts the null vector first: a real permutation


@pytest.mark.parametrize("sig", [(3, 0, 0), (1, 3, 0), (3, 0, 1)], ids=lambda s: "Cl{}{}{}".format(*s))
def test_against_clifford_package(sig):
    alg = Algebra(*sig)
    rng = np.random.default_rng(7 + sum(sig))
    orc = CliffordOracle(alg)
    for _ in range(8):
        x = alg.random_multivector(rng)
        y = alg.random_multivector(rng)
        cx, cy = orc.to(x.coeffs), orc.to(y.coeffs)
        _close((x * y).coeffs, orc.back(cx * cy))
        _close((x ^ y).coeffs, orc.back(cx ^ cy))
        _close((x | y).coeffs, orc.back(cx << cy))  # clifford's << is the left contraction
        _close((~x).coeffs, orc.back(~cx))
        _close(x.involute().coeffs, orc.back(cx.gradeInvol()))
        _close(x.conjugate().coeffs, orc.back(cx.conjugate()))
        for k in range(alg.n + 1):
            _close(x.grade(k).coeffs, orc.back(cx(k)))
    # clifford's | is a different (symmetric) inner product; ours is not it
    e = alg.basis_vectors()
    a, b = e[0] * e[1], e[0]
    assert not np.allclose(orc.back(orc.to(a.coeffs) | orc.to(b.coeffs)), (a | b).coeffs)
    np.testing.assert_array_equal((a | b).coeffs, np.zeros(alg.dim))  # grade 2 ⌋ grade 1 = 0


def test_left_contraction_convention_by_hand():
    alg = Algebra(3)
    e1, e2, e3 = alg.basis_vectors()
    e12 = alg.blade("e12")
    np.testing.assert_array_equal((e1 | e12).coeffs, e2.coeffs)  # e1 ⌋ e12 = e2
    np.testing.assert_array_equal((e2 | e12).coeffs, (-e1).coeffs)
    np.testing.assert_array_equal((e3 | e12).coeffs, alg.zero().coeffs)
    np.testing.assert_array_equal((e12 | e1).coeffs, alg.zero().coeffs)
    np.testing.assert_array_equal((2.0 | e12).coeffs, (2 * e12).coeffs)
    assert scalar_product(e12, e12) == -1.0


# ---------------------------------------------------------------------------------------------- exponential


def _expm_oracle(x: Multivector) -> np.ndarray:
    return scipy.linalg.expm(x.left_matrix())[:, 0]


@pytest.mark.parametrize(
    "sig,terms",
    [
        ((3, 0, 0), {"e12": 0.7, "e13": -1.1, "e23": 0.4}),  # simple, B² < 0
        ((3, 1, 0), {"e14": 1.3}),  # boost, B² > 0
        ((3, 0, 1), {"e14": 2.0, "e24": -1.0}),  # null, B² = 0
        ((4, 0, 0), {"e12": 1.0, "e34": 2.0}),  # not simple
        ((1, 3, 0), {"e12": 0.3, "e34": 0.9, "e13": -0.2}),  # not simple, indefinite
        ((3, 0, 0), {"1": 0.5, "e1": 1.0, "e123": -0.7, "e23": 2.0}),  # mixed grades
    ],
)
def test_exp_matches_matrix_exponential(sig, terms):
    alg = Algebra(*sig)
    x = alg.from_dict(terms)
    _close(x.exp().coeffs, _expm_oracle(x), tol=1e-12)
    big = x * 7.5
    _close(big.exp().coeffs, _expm_oracle(big), tol=1e-11)


def test_exp_stacked_mixes_closed_form_and_series():
    alg = Algebra(4)
    rng = np.random.default_rng(3)
    simple = alg.vector(rng.standard_normal((5, 4))) ^ alg.vector(rng.standard_normal((5, 4)))
    general = alg.random_multivector(rng, (5,), grades=2)
    stack = Multivector(alg, np.concatenate([simple.coeffs, general.coeffs]))
    got = stack.exp()
    for i in range(10):
        _close(got[i].coeffs, _expm_oracle(stack[i]), tol=1e-12)


def test_exp_of_simple_bivector_closed_forms():
    a = Algebra(3, 1)
    B = a.blade("e14")
    assert float(B * B) == 1.0
    _close((B * 0.8).exp().coeffs, (np.cosh(0.8) + B * np.sinh(0.8)).coeffs, 1e-15)
    P = Algebra(3, 0, 1)
    T = P.blade("e14") * 3.0
    np.testing.assert_array_equal(T.exp().coeffs, (1 + T).coeffs)


# ---------------------------------------------------------------------------------------------- rotors


@pytest.mark.parametrize("N", [3, 4, 5])
def test_rotor_closed_form_and_rotation_angle(N):
    alg = Algebra(N)
    rng = np.random.default_rng(N)
    for _ in range(5):
        u, w, Q = orthonormal_pair(rng, N)
        theta = rng.uniform(-np.pi, np.pi)
        B = alg.vector(u) ^ alg.vector(w)
        _close(float(B * B), -1.0, 1e-14)
        R = rotor(B, theta)
        _close(R.coeffs, (np.cos(theta / 2) - B * np.sin(theta / 2)).coeffs, 1e-14)
        _close(sandwich(R, alg.vector(u)).coeffs, alg.vector(np.cos(theta) * u + np.sin(theta) * w).coeffs)
        _close(sandwich(R, alg.vector(w)).coeffs, alg.vector(-np.sin(theta) * u + np.cos(theta) * w).coeffs)
        for k in range(2, N):  # the orthogonal complement is fixed
            _close(sandwich(R, alg.vector(Q[:, k])).coeffs, alg.vector(Q[:, k]).coeffs)
        _close(rotor(B * 3.0, theta).coeffs, R.coeffs, 1e-14)  # normalize=True
        _close((R * ~R).coeffs, alg.scalar(1).coeffs, 1e-14)


def test_rotor_by_two_pi_is_minus_one():
    alg = Algebra(3)
    R = rotor(alg.blade("e12"), 2 * np.pi)
    _close(R.coeffs, alg.scalar(-1).coeffs, 1e-15)
    _close(versor_to_matrix(R), np.eye(3), 1e-15)


def test_boost_rotor_in_minkowski_space():
    alg = Algebra(3, 1)
    phi = 0.9
    B = alg.blade("e14")
    R = rotor(B, phi)
    _close(R.coeffs, (np.cosh(phi / 2) - B * np.sinh(phi / 2)).coeffs, 1e-15)
    M = versor_to_matrix(R)
    eta = np.diag(alg.metric)
    _close(M.T @ eta @ M, eta, 1e-14)
    _close(M[:, 0], [np.cosh(phi), 0, 0, np.sinh(phi)], 1e-14)
    assert np.linalg.det(M) == pytest.approx(1.0)


def test_pga_translator_is_one_plus_bivector():
    alg = Algebra(3, 0, 1)
    B = alg.blade("e14") * 2.0 - alg.blade("e34")
    T = rotor(B, 0.6)  # null bivector: no normalization, exp(−Bθ/2) = 1 − Bθ/2
    np.testing.assert_allclose(T.coeffs, (1 - B * 0.3).coeffs, atol=1e-15)
    _close((T * T.inverse()).coeffs, alg.scalar(1).coeffs, 1e-15)


@pytest.mark.parametrize("N", [3, 4, 5])
def test_two_mirrors_compose_to_rotation_by_twice_the_angle(N):
    alg = Algebra(N)
    rng = np.random.default_rng(100 + N)
    for _ in range(6):
        u, w, _ = orthonormal_pair(rng, N)
        alpha = rng.uniform(0.05, np.pi - 0.05)
        m, n = alg.vector(u), alg.vector(np.cos(alpha) * u + np.sin(alpha) * w)
        R = rotor_from_reflections(m, n)
        c, s = np.cos(2 * alpha), np.sin(2 * alpha)
        expected = np.eye(N) + (c - 1) * (np.outer(u, u) + np.outer(w, w)) + s * (np.outer(w, u) - np.outer(u, w))
        _close(versor_to_matrix(R), expected, 1e-13)
        _close(R.coeffs, rotor(m ^ n, 2 * alpha).coeffs, 1e-13)  # n m = cos α − (u∧w) sin α exactly
        x = alg.vector(rng.standard_normal(N))
        _close(reflect(reflect(x, m), n).coeffs, sandwich(R, x).coeffs)


def test_reflection_is_householder_and_outermorphism():
    alg = Algebra(4)
    rng = np.random.default_rng(11)
    nv = rng.standard_normal(4)
    n = alg.vector(nv * 3.0)
    H = np.eye(4) - 2 * np.outer(nv, nv) / (nv @ nv)
    _close(versor_to_matrix(n), H, 1e-14)
    a, b = alg.vector(rng.standard_normal(4)), alg.vector(rng.standard_normal(4))
    _close(reflect(a, n).vector_coefficients(), H @ a.vector_coefficients())
    _close(reflect(a ^ b, n).coeffs, (reflect(a, n) ^ reflect(b, n)).coeffs)
    _close(twisted_adjoint(n, a).coeffs, reflect(a, n).coeffs)


# ---------------------------------------------------------------------------------------------- Pin / Spin


@pytest.mark.parametrize("sig", [(3, 0, 0), (4, 0, 0), (5, 0, 0), (3, 1, 0), (2, 2, 0)], ids=str)
def test_versor_matrices_are_orthogonal_with_parity_determinant(sig):
    alg = Algebra(*sig)
    rng = np.random.default_rng(sum(sig) * 13)
    eta = np.diag(alg.metric)
    for k in range(1, alg.n + 2):
        V = random_pin(alg, k, rng, shape=(4,))
        M = versor_to_matrix(V)
        assert M.shape == (4, alg.n, alg.n)
        _close(np.swapaxes(M, -1, -2) @ eta @ M, np.broadcast_to(eta, M.shape), 1e-11)
        _close(np.linalg.det(M), np.full(4, (-1.0) ** k), 1e-10)
        _close(versor_to_matrix(-V), M, 1e-12)  # ρ(V) = ρ(−V)
        assert np.all(is_versor(V))
        U = random_pin(alg, 2, rng, shape=(4,))
        _close(versor_to_matrix(U * V), versor_to_matrix(U) @ M, 1e-11)  # homomorphism


@pytest.mark.parametrize("N", [2, 3, 4, 5])
def test_kernel_of_pin_to_orthogonal_group_is_plus_minus_one(N):
    """ρ(V) = Id means α(V) e_a = e_a V for all a. Solve that linear system on each parity."""
    alg = Algebra(N)
    E = alg.basis_vectors()
    for parity, sgn in ((0, 1.0), (1, -1.0)):  # even: V e = e V; odd: −V e = e V
        cols = np.flatnonzero(alg.grades % 2 == parity)
        A = np.concatenate([e.left_matrix() - sgn * e.right_matrix() for e in E])[:, cols]
        sv = np.linalg.svd(A, compute_uv=False)
        rank = int(np.sum(sv > 1e-10))
        if parity == 0:
            assert len(cols) - rank == 1  # only the scalars: unit solutions ±1
            assert np.allclose(A[:, 0], 0)  # ... and the scalar 1 is one
        else:
            assert len(cols) - rank == 0
    # sampled fibres: every rotor's rotation comes from exactly ±R
    rng = np.random.default_rng(N)
    for _ in range(5):
        R = random_spin(alg, rng)
        R = R / np.sqrt(R.norm2())
        R2 = versor_from_matrix(alg, versor_to_matrix(R))
        assert np.allclose(R2.coeffs, R.coeffs, atol=1e-10) or np.allclose(R2.coeffs, -R.coeffs, atol=1e-10)
    _close(versor_from_matrix(alg, np.eye(N)).coeffs, alg.scalar(1).coeffs)


@pytest.mark.parametrize("N", [3, 4, 5])
def test_spin_and_pin_are_onto_so_and_o(N):
    alg = Algebra(N)
    rng = np.random.default_rng(50 + N)
    for _ in range(4):
        Q, _ = np.linalg.qr(rng.standard_normal((N, N)))
        V = versor_from_matrix(alg, Q)
        parity = 0 if np.linalg.det(Q) > 0 else 1
        assert V.grades_present(1e-9) and {g % 2 for g in V.grades_present(1e-9)} == {parity}
        _close(versor_to_matrix(V), Q, 1e-11)
        _close(versor_to_matrix(-V), Q, 1e-11)


def test_pin_element_is_product_of_reflections():
    alg = Algebra(3)
    rng = np.random.default_rng(5)
    vs = rng.standard_normal((3, 3))
    V = pin_element(alg, vs)
    Hs = [np.eye(3) - 2 * np.outer(v, v) / (v @ v) for v in vs]
    _close(versor_to_matrix(V), Hs[0] @ Hs[1] @ Hs[2], 1e-13)
    _close(unit_vector(alg, vs[0] * 5).norm2(), 1.0, 1e-15)


def test_is_versor_rejects_non_versors():
    alg = Algebra(3)
    x = 1 + alg.blade("e123")  # x x~ = 2 is a scalar, but mixed parity: not a versor
    _close((x * ~x).coeffs, alg.scalar(2).coeffs)
    assert is_versor(x) is False
    with pytest.raises(ValueError, match="does not map vectors"):
        versor_to_matrix(x)
    assert is_versor(2 + alg.e(1)) is False
    assert is_versor(alg.e(1) + alg.blade("e12")) is False
    assert is_versor(alg.e(1) * alg.e(2) + 3) is True
    np.testing.assert_array_equal(is_versor(Multivector(alg, np.stack([x.coeffs, alg.e(2).coeffs]))), [False, True])


# ---------------------------------------------------------------------------------------------- inverses, stacks


def test_inverses():
    rng = np.random.default_rng(9)
    for sig in [(3, 0, 0), (1, 3, 0), (2, 2, 0)]:
        alg = Algebra(*sig)
        x = alg.random_multivector(rng, (6,))
        xi = x.general_inverse()
        _close((x * xi).coeffs, np.broadcast_to(alg.scalar(1).coeffs, (6, alg.dim)), 1e-9)
        _close((xi * x).coeffs, np.broadcast_to(alg.scalar(1).coeffs, (6, alg.dim)), 1e-9)
        V = random_pin(alg, 3, rng, shape=(6,))
        _close(V.inverse().coeffs, V.general_inverse().coeffs, 1e-10)
        _close((2.0 / V).coeffs, (V.inverse() * 2.0).coeffs)


def test_stacked_products_broadcast_like_loops():
    alg = Algebra(2, 1)
    rng = np.random.default_rng(4)
    x = alg.random_multivector(rng, (3, 1))
    y = alg.random_multivector(rng, (4,))
    z = x * y
    assert z.shape == (3, 4)
    for i, j in itertools.product(range(3), range(4)):
        _close(z[i, j].coeffs, (x[i, 0] * y[j]).coeffs, 1e-14)
    s = np.array([1.0, 2.0, 3.0, 4.0])
    _close((y * s).coeffs, y.coeffs * s[:, None], 0)
    _close((s * y).coeffs, y.coeffs * s[:, None], 0)
    _close((y + 1).coeffs[:, 0], y.coeffs[:, 0] + 1, 0)
    assert len(list(y)) == 4


# ---------------------------------------------------------------------------------------------- C and H


def test_even_cl2_is_the_complex_numbers():
    alg = Algebra(2)
    i = complex_to_even_cl2(1j)
    e1, e2 = alg.basis_vectors()
    np.testing.assert_array_equal(i.coeffs, (e2 * e1).coeffs)  # i = e2e1 = −e12
    np.testing.assert_array_equal(i.coeffs, -alg.blade("e12").coeffs)
    np.testing.assert_array_equal((i * i).coeffs, alg.scalar(-1).coeffs)
    # product table on the basis {1, i}
    for a, b in itertools.product([1, 1j], repeat=2):
        np.testing.assert_array_equal(
            (complex_to_even_cl2(a) * complex_to_even_cl2(b)).coeffs, complex_to_even_cl2(a * b).coeffs
        )
    rng = np.random.default_rng(2)
    z = rng.standard_normal(1000) + 1j * rng.standard_normal(1000)
    w = rng.standard_normal(1000) + 1j * rng.standard_normal(1000)
    _close((complex_to_even_cl2(z) * complex_to_even_cl2(w)).coeffs, complex_to_even_cl2(z * w).coeffs, 1e-12)
    np.testing.assert_array_equal(even_cl2_to_complex(complex_to_even_cl2(z)), z)
    assert even_cl2_to_complex(alg.scalar(2) + alg.e(2, 1) * 3) == 2 + 3j
    assert even_cl2_to_complex(alg.scalar(2) + alg.blade("e12") * 3) == 2 - 3j
    # vectors: φ(w) (x e1 + y e2) is the vector of w (x + i y): left multiplication turns by arg(w)
    v = alg.vector(np.stack([z.real, z.imag], axis=-1))
    rotated = (complex_to_even_cl2(w) * v).vector_coefficients()
    _close(rotated, np.stack([(w * z).real, (w * z).imag], axis=-1), 1e-12)


def test_i_is_e2e1_in_the_oracles():
    """The image of i is the product e2 e1 as the kingdon and clifford packages compute it."""
    alg = Algebra(2)
    i = complex_to_even_cl2(1j)
    k = KingdonOracle(alg)
    ke1, ke2 = k.k.vector([1.0, 0.0]), k.k.vector([0.0, 1.0])
    _close(k.back(ke2 * ke1, 1)[0], i.coeffs, 1e-15)
    c = CliffordOracle(alg)
    ce1, ce2 = c.to(alg.e(1).coeffs), c.to(alg.e(2).coeffs)
    _close(c.back(ce2 * ce1), i.coeffs, 1e-15)


@given(st.floats(-4 * np.pi, 4 * np.pi))
@settings(max_examples=60, deadline=None)
def test_cl2_rotor_is_part_one_half_angle_pair(theta):
    """exp(−e12 θ/2) ↦ e^{iθ/2} = a + ib of complex2d.from_angle(θ), and its sandwich (computed by kingdon)
    is Part I's frame R2(a, b)."""
    alg = Algebra(2)
    R = rotor(alg.blade("e12"), theta)
    a, b = complex2d.from_angle(theta)
    assert abs(even_cl2_to_complex(R) - (a + 1j * b)) < 1e-14
    _close(complex_to_even_cl2(a + 1j * b).coeffs, R.coeffs, 1e-14)
    k = KingdonOracle(alg)
    kR = k.to(complex_to_even_cl2(a + 1j * b))
    frame = np.stack([k.back(kR * k.k.vector(col) * ~kR, 1)[0, 1:3] for col in np.eye(2)], axis=-1)
    _close(frame, complex2d.frame_matrix([a, b]), 1e-14)
    _close(frame, complex2d.frame_matrix_from_angle(theta), 1e-14)


def test_cl2_is_the_k_plane_of_cl3(quaternion):
    """Under e1, e2 ⊂ Cl(3), the complex unit i = e2e1 is the quaternion k, and the Cl(2) rotor of θ is
    the quaternion (cos θ/2, 0, 0, sin θ/2), the rotation by θ about e3 (pipeline.algebra.quaternion)."""
    i2 = complex_to_even_cl2(1j)
    k3 = quaternion_to_even_cl3([0.0, 0.0, 0.0, 1.0])
    assert i2.coefficient("e12") == k3.coefficient("e12") == -1.0
    theta = 1.1
    z = even_cl2_to_complex(rotor(Algebra(2).blade("e12"), theta))
    q3 = even_cl3_to_quaternion(rotor(Algebra(3).blade("e12"), theta))
    _close(q3, [z.real, 0.0, 0.0, z.imag], 1e-15)
    _close(q3, quaternion.from_axis_angle([0.0, 0.0, 1.0], theta), 1e-15)


def _psi_units():
    a = Algebra(3)
    return a, a.e(3, 2), a.e(1, 3), a.e(2, 1)


def test_quaternion_units_in_cl3():
    a, i, j, k = _psi_units()
    np.testing.assert_array_equal(quaternion_to_even_cl3([0, 1, 0, 0]).coeffs, i.coeffs)
    np.testing.assert_array_equal(quaternion_to_even_cl3([0, 0, 1, 0]).coeffs, j.coeffs)
    np.testing.assert_array_equal(quaternion_to_even_cl3([0, 0, 0, 1]).coeffs, k.coeffs)
    for name, blade in QUATERNION_UNITS_IN_CL3.items():
        sign = -1.0 if blade.startswith("-") else 1.0
        unit = {"i": i, "j": j, "k": k}[name]
        np.testing.assert_array_equal(unit.coeffs, (a.blade(blade.lstrip("-")) * sign).coeffs)
    minus1 = a.scalar(-1).coeffs
    for x in (i * i, j * j, k * k, i * j * k):
        np.testing.assert_array_equal(x.coeffs, minus1)
    np.testing.assert_array_equal((i * j).coeffs, k.coeffs)
    np.testing.assert_array_equal((j * k).coeffs, i.coeffs)
    np.testing.assert_array_equal((k * i).coeffs, j.coeffs)


def test_even_cl3_multiplication_is_quaternion_multiplication(quaternion):
    rng = np.random.default_rng(1)
    q = rng.standard_normal((1000, 4))
    p = rng.standard_normal((1000, 4))
    got = even_cl3_to_quaternion(quaternion_to_even_cl3(q) * quaternion_to_even_cl3(p))
    np.testing.assert_allclose(got, qmul_ref(q, p), atol=1e-12, rtol=0)
    np.testing.assert_allclose(got, quaternion.multiply(q, p), atol=1e-12, rtol=0)
    np.testing.assert_array_equal(even_cl3_to_quaternion(quaternion_to_even_cl3(q)), q)
    np.testing.assert_array_equal(even_cl3_to_quaternion(quaternion_to_even_cl3(q).reverse()), quaternion.conjugate(q))


def test_even_cl3_sandwich_is_quaternion_rotation(quaternion):
    rng = np.random.default_rng(2)
    q = unit_quaternions(rng, 1000)
    v = rng.standard_normal((1000, 3))
    psi = quaternion_to_even_cl3(q)
    got = sandwich(psi, Algebra(3).vector(v))
    assert got.grades_present() == (1,)
    np.testing.assert_allclose(got.vector_coefficients(), quaternion.rotate(q, v), atol=1e-12, rtol=0)
    np.testing.assert_allclose(got.vector_coefficients(), rotate_ref(q, v), atol=1e-12, rtol=0)
    np.testing.assert_allclose(versor_to_matrix(psi), quaternion.to_matrix(q), atol=1e-12, rtol=0)


def test_axis_angle_quaternion_is_the_rotor_of_the_dual_plane(quaternion):
    alg = Algebra(3)
    I = alg.pseudoscalar()
    rng = np.random.default_rng(8)
    for _ in range(10):
        n = rng.standard_normal(3)
        n /= np.linalg.norm(n)
        theta = rng.uniform(-2 * np.pi, 2 * np.pi)
        q = quaternion.from_axis_angle(n, theta)
        np.testing.assert_allclose(q, axis_angle_ref(n, theta), atol=1e-14)
        # ψ(cos θ/2, n sin θ/2) = exp(−(I n) θ/2): the rotor of the plane I n ⟂ n
        _close(quaternion_to_even_cl3(q).coeffs, rotor(I * alg.vector(n), theta).coeffs, 1e-14)


def _naive(q):
    """The look-alike map i = e23, j = e13, k = e12."""
    a = Algebra(3)
    q = np.asarray(q, float)
    return a.scalar(q[..., 0]) + a.blade("e23") * q[..., 1] + a.blade("e13") * q[..., 2] + a.blade("e12") * q[..., 3]


def _naive_inverse(x):
    return np.stack([x.coefficient("1"), x.coefficient("e23"), x.coefficient("e13"), x.coefficient("e12")], -1)


def test_naive_map_is_a_homomorphism_but_rotates_x_and_z_the_wrong_way():
    """Result: i=e23, j=e13, k=e12 DOES satisfy ij = k, jk = i, ki = j, i² = j² = k² = −1: it is ψ composed with
    the inner automorphism q ↦ j q j⁻¹ (i ↦ −i, j ↦ j, k ↦ −k). So it multiplies correctly but its sandwich
    turns about (−n1, n2, −n3) instead of n: the wrong way about x and z, right about y."""
    a = Algebra(3)
    i, j, k = (_naive(u) for u in np.eye(4)[1:])
    minus1 = a.scalar(-1).coeffs
    for x in (i * i, j * j, k * k, i * j * k):
        np.testing.assert_array_equal(x.coeffs, minus1)
    np.testing.assert_array_equal((i * j).coeffs, k.coeffs)
    np.testing.assert_array_equal((j * k).coeffs, i.coeffs)
    np.testing.assert_array_equal((k * i).coeffs, j.coeffs)
    rng = np.random.default_rng(3)
    q, p = rng.standard_normal((2, 200, 4))
    np.testing.assert_allclose(_naive_inverse(_naive(q) * _naive(p)), qmul_ref(q, p), atol=1e-12)

    theta = 0.7
    ex, ey, ez = np.eye(3)
    for axis, probe, right_way in ((ex, ey, False), (ey, ez, True), (ez, ex, False)):
        qa = axis_angle_ref(axis, theta)
        got = sandwich(_naive(qa), a.vector(probe)).vector_coefficients()
        good = rotate_ref(qa, probe)
        backwards = rotate_ref(axis_angle_ref(axis, -theta), probe)
        assert np.allclose(got, good, atol=1e-12) is right_way
        assert np.allclose(got, backwards, atol=1e-12) is (not right_way)
    qs = unit_quaternions(rng, 200)
    v = rng.standard_normal((200, 3))
    got = sandwich(_naive(qs), a.vector(v)).vector_coefficients()
    assert np.abs(got - rotate_ref(qs, v)).max() > 0.1
    jq = np.array([0.0, 0.0, 1.0, 0.0])
    np.testing.assert_allclose(got, rotate_ref(qmul_ref(qmul_ref(jq, qs), qconj_ref(jq)), v), atol=1e-12)


def test_right_handed_dual_map_reverses_products():
    """The other look-alike, i = e23, j = e31, k = e12 (i = I e1, ...), gives ij = −k: it is ψ(q̄), an
    anti-homomorphism, and its sandwich rotates every axis backwards."""
    a = Algebra(3)
    i, j, k = a.blade("e23"), a.blade("e31"), a.blade("e12")
    np.testing.assert_array_equal((i * j).coeffs, (-k).coeffs)
    rng = np.random.default_rng(6)
    q = rng.standard_normal((50, 4))
    dual = a.scalar(q[:, 0]) + i * q[:, 1] + j * q[:, 2] + k * q[:, 3]
    _close(dual.coeffs, quaternion_to_even_cl3(qconj_ref(q)).coeffs, 0)


# ---------------------------------------------------------------------------------------------- errors


def test_malformed_inputs_raise_clear_errors():
    a3, a2 = Algebra(3), Algebra(2)
    with pytest.raises(ValueError, match="different algebras"):
        a3.vector([1, 0, 0]) * a2.vector([1, 0])
    with pytest.raises(ValueError, match="different algebras"):
        a3.vector([1, 0, 0]) + a2.vector([1, 0])
    with pytest.raises(ValueError, match="expected 3 coordinates"):
        a3.vector([1, 2])
    with pytest.raises(ValueError, match="needs 8 coefficients"):
        a3.multivector(np.zeros(4))
    for bad in ("e4", "x12", "e1a", "e0", "f", "e12345"):
        with pytest.raises(ValueError, match="unknown blade name"):
            a3.blade(bad)
    with pytest.raises(ValueError, match="repeated index"):
        a3.blade("e11")
    with pytest.raises(ValueError, match="unknown basis vector index"):
        a3.e(4)
    with pytest.raises(ValueError, match="not a versor"):
        (1 + a3.e(1)).inverse()
    with pytest.raises(ValueError, match="not invertible"):
        (1 + a3.e(1)).general_inverse()  # (1 + e1)(1 − e1) = 0
    with pytest.raises(ValueError, match="not invertible"):
        Algebra(3, 0, 1).e(4).inverse()  # null vector
    with pytest.raises(ValueError, match="expected a bivector"):
        rotor(a3.e(1), 0.3)
    with pytest.raises(ValueError, match="not simple"):
        rotor(Algebra(4).from_dict({"e12": 1, "e34": 1}), 0.3)
    with pytest.raises(ValueError, match="grade must be"):
        a3.e(1).grade(4)
    with pytest.raises(ValueError, match="p must be a non-negative integer"):
        Algebra(-1)
    with pytest.raises(ValueError, match="p\\+q\\+r"):
        Algebra(10)
    with pytest.raises(ValueError, match="null vector"):
        unit_vector(Algebra(1, 1), [1, 1])
    with pytest.raises(ValueError, match="shape \\(\\.\\.\\., 4\\)"):
        quaternion_to_even_cl3([1, 0, 0])
    with pytest.raises(ValueError, match="odd part"):
        even_cl3_to_quaternion(a3.e(1))
    with pytest.raises(ValueError, match="expected a multivector of Cl\\(3,0\\)"):
        even_cl3_to_quaternion(Algebra(4).scalar(1))
    with pytest.raises(ValueError, match="odd"):
        even_cl2_to_complex(a2.e(1))
    with pytest.raises(ValueError, match="not orthogonal"):
        versor_from_matrix(a3, np.diag([1.0, 2.0, 1.0]))
    with pytest.raises(ValueError, match="degenerate"):
        versor_from_matrix(Algebra(3, 0, 1), np.eye(4))
    with pytest.raises(ValueError, match="not a single scalar"):
        float(a3.e(1))


# ---------------------------------------------------------------------------------------------- properties

PROPERTY_SIGS = [(3, 0, 0), (1, 3, 0), (2, 0, 1), (0, 2, 0), (2, 2, 0)]
_ALGS = {s: Algebra(*s) for s in PROPERTY_SIGS}


@st.composite
def triples(draw):
    alg = _ALGS[draw(st.sampled_from(PROPERTY_SIGS))]
    coeff = st.floats(-3, 3, allow_nan=False, allow_infinity=False)
    mv = st.lists(coeff, min_size=alg.dim, max_size=alg.dim).map(lambda c: Multivector(alg, c))
    return draw(mv), draw(mv), draw(mv)


PROPS = settings(max_examples=60, deadline=None)


@PROPS
@given(triples())
def test_geometric_and_outer_products_are_associative(xyz):
    x, y, z = xyz
    _close(((x * y) * z).coeffs, (x * (y * z)).coeffs, 1e-12)
    _close(((x ^ y) ^ z).coeffs, (x ^ (y ^ z)).coeffs, 1e-12)
    _close(((x ^ y) | z).coeffs, (x | (y | z)).coeffs, 1e-12)  # (x∧y)⌋z = x⌋(y⌋z)


@PROPS
@given(triples())
def test_reversion_is_an_anti_automorphism_and_involution_an_automorphism(xyz):
    x, y, _ = xyz
    _close((~(x * y)).coeffs, ((~y) * (~x)).coeffs, 1e-12)
    _close((x * y).involute().coeffs, (x.involute() * y.involute()).coeffs, 1e-12)
    _close((x * y).conjugate().coeffs, (y.conjugate() * x.conjugate()).coeffs, 1e-12)
    np.testing.assert_array_equal((~~x).coeffs, x.coeffs)
    _close(sum((x.grade(k) for k in range(x.algebra.n + 1)), x.algebra.zero()).coeffs, x.coeffs, 0)


@PROPS
@given(triples())
def test_vector_times_multivector_is_contraction_plus_wedge(xyz):
    x, y, _ = xyz
    a = x.grade(1)
    _close((a * y).coeffs, ((a | y) + (a ^ y)).coeffs, 1e-12)
