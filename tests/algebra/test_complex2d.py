"""Tests of pipeline.algebra.complex2d: the 2D half-angle frames of Part I."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import fresnel

from pipeline.algebra import complex2d as C

PROPS = settings(max_examples=200, deadline=None, database=None)
TAU = 2 * np.pi
angles = st.floats(min_value=-3 * TAU, max_value=3 * TAU, allow_nan=False)
coords = st.floats(min_value=-10, max_value=10, allow_nan=False)


def R2(theta):
    """The seed's R2(theta) = [T N], typed in."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def clothoid(s):
    """Exact curve of kappa(s) = s from the origin along +x: Fresnel integrals."""
    S, Cf = fresnel(s / np.sqrt(np.pi))  # scipy: S(z) = int sin(pi t²/2), C(z) = int cos(pi t²/2)
    return np.sqrt(np.pi) * np.stack([Cf, S], axis=-1)


# ----------------------------------------------------------------------------------------------
# the frame and its half-angle form


def test_frame_matrix_from_angle_is_R2():
    for theta in np.linspace(-7, 7, 57):
        np.testing.assert_allclose(C.frame_matrix_from_angle(theta), R2(theta), atol=0)
        T, N = C.frame_matrix_from_angle(theta).T  # columns
        np.testing.assert_allclose(T, [np.cos(theta), np.sin(theta)], atol=0)
        np.testing.assert_allclose(N, [-np.sin(theta), np.cos(theta)], atol=0)


def test_half_angle_form_gives_the_same_frame():
    theta = np.linspace(-4 * TAU, 4 * TAU, 1001)
    ab = C.from_angle(theta)
    a, b = ab[:, 0], ab[:, 1]
    np.testing.assert_allclose(a, np.cos(theta / 2), atol=0)
    np.testing.assert_allclose(b, np.sin(theta / 2), atol=0)
    F = C.frame_matrix(ab)
    # the seed's half-angle matrix, typed in
    ch, sh = np.cos(theta / 2), np.sin(theta / 2)
    seed = np.stack([np.stack([ch**2 - sh**2, -2 * ch * sh], -1), np.stack([2 * ch * sh, ch**2 - sh**2], -1)], -2)
    np.testing.assert_allclose(F, seed, atol=1e-15)
    np.testing.assert_allclose(F, C.frame_matrix_from_angle(theta), atol=1e-14)
    # A = a² - b², B = 2ab satisfy the original R2(A, B) = [[A, -B], [B, A]]
    A, B = a**2 - b**2, 2 * a * b
    np.testing.assert_allclose(F[:, 0, 0], A, atol=0)
    np.testing.assert_allclose(F[:, 1, 0], B, atol=0)
    np.testing.assert_allclose(F[:, 0, 1], -B, atol=0)
    np.testing.assert_allclose(F[:, 1, 1], A, atol=0)


def test_ab_and_minus_ab_are_the_same_frame():
    rng = np.random.default_rng(1)
    ab = rng.normal(size=(1000, 2))
    assert np.array_equal(C.frame_matrix(ab), C.frame_matrix(-ab))
    d = (C.to_angle(ab) - C.to_angle(-ab)) / TAU
    np.testing.assert_allclose(np.abs(d), 1.0, atol=1e-14)  # angles differ by 2 pi
    xy = rng.normal(size=(1000, 2))
    assert np.array_equal(C.rotate_point(ab, xy), C.rotate_point(-ab, xy))


def test_orthonormality_means_unit_ab():
    # columns of R2(a, b) are orthogonal with squared length (a² + b²)²
    rng = np.random.default_rng(2)
    ab = rng.normal(size=(1000, 2)) * rng.uniform(0.1, 10, size=(1000, 1))
    F = C.frame_matrix(ab)
    gram = np.einsum("nki,nkj->nij", F, F)
    s2 = np.sum(ab * ab, axis=1) ** 2
    np.testing.assert_allclose(gram, s2[:, None, None] * np.eye(2), rtol=1e-13, atol=1e-13 * s2.max())
    u = C.normalize(ab)
    np.testing.assert_allclose(np.sum(u * u, axis=1), 1.0, atol=1e-15)
    np.testing.assert_allclose(np.linalg.det(C.frame_matrix(u)), 1.0, atol=1e-14)


@PROPS
@given(angles)
def test_prop_angle_round_trip(theta):
    ab = C.from_angle(theta)
    back = C.to_angle(ab)
    assert -TAU < back <= TAU
    assert abs(np.cos((back - theta) / 2) - 1) < 1e-14  # equal mod 4 pi
    np.testing.assert_allclose(C.from_angle(back), ab, atol=1e-14)
    np.testing.assert_allclose(C.to_angle(3.7 * ab), back, atol=1e-14)  # norm ignored


@PROPS
@given(angles, angles)
def test_prop_complex_multiplication_adds_angles(t1, t2):
    p, q = C.from_angle(t1), C.from_angle(t2)
    pq = C.multiply(p, q)
    np.testing.assert_allclose(pq, C.from_angle(t1 + t2), atol=1e-14)
    np.testing.assert_allclose(C.multiply(q, p), pq, atol=0)  # commutative
    # seed: R(theta') R(theta) = R(theta' + theta) = [[A²-B², -2AB], [2AB, A²-B²]]
    np.testing.assert_allclose(C.frame_matrix(pq), C.frame_matrix(p) @ C.frame_matrix(q), atol=1e-14)
    np.testing.assert_allclose(C.frame_matrix(pq), R2(t1 + t2), atol=1e-13)
    # and it is numpy's complex product
    z = (p[0] + 1j * p[1]) * (q[0] + 1j * q[1])
    np.testing.assert_allclose(pq, [z.real, z.imag], atol=1e-15)


@PROPS
@given(st.tuples(coords, coords), st.tuples(coords, coords), st.tuples(coords, coords))
def test_prop_multiply_associative_and_norm(a, b, c):
    a, b, c = (np.array(x) for x in (a, b, c))
    np.testing.assert_allclose(C.multiply(C.multiply(a, b), c), C.multiply(a, C.multiply(b, c)),
                               rtol=1e-12, atol=1e-11)
    # |ab1 ab2| = |ab1| |ab2| (hypot: no underflow of the squares of tiny parts)
    np.testing.assert_allclose(np.hypot(*C.multiply(a, b)), np.hypot(*a) * np.hypot(*b), rtol=1e-13, atol=1e-300)


@PROPS
@given(angles, st.tuples(coords, coords))
def test_prop_rotate_point(theta, xy):
    ab = C.from_angle(theta)
    xy = np.array(xy)
    got = C.rotate_point(ab, xy)
    np.testing.assert_allclose(got, C.frame_matrix(ab) @ xy, rtol=1e-14, atol=1e-13)
    z = np.exp(1j * theta) * (xy[0] + 1j * xy[1])  # multiplication by (a + ib)² = e^{i theta}
    np.testing.assert_allclose(got, [z.real, z.imag], rtol=1e-12, atol=1e-12)


def test_broadcasting():
    ab = C.from_angle(np.linspace(0, 1, 5))
    assert C.multiply(ab, ab[0]).shape == (5, 2)
    assert C.multiply(ab[:, None], ab[None]).shape == (5, 5, 2)
    assert C.rotate_point(ab[0], np.ones((7, 2))).shape == (7, 2)
    assert C.frame_matrix(ab.reshape(5, 1, 2)).shape == (5, 1, 2, 2)
    assert C.ode_rhs(ab, np.arange(5.0)).shape == (5, 2)
    assert C.from_angle(0.3).shape == (2,)
    assert C.to_angle(ab).shape == (5,)


# ----------------------------------------------------------------------------------------------
# frame evolution


def test_ode_rhs_is_the_seed_matrix_equation_and_derivative_of_from_angle():
    rng = np.random.default_rng(3)
    ab = rng.normal(size=(500, 2))
    kappa = rng.normal(size=500)
    rhs = C.ode_rhs(ab, kappa)
    seed = 0.5 * np.einsum("nij,nj->ni", np.array([[0, -1], [1, 0]]) * kappa[:, None, None], ab)
    np.testing.assert_allclose(rhs, seed, atol=1e-15)
    # d/dt from_angle(theta(t)) with theta' = kappa
    theta, h = rng.uniform(-7, 7, 500), 1e-5
    fd = (C.from_angle(theta + kappa * h) - C.from_angle(theta - kappa * h)) / (2 * h)
    np.testing.assert_allclose(C.ode_rhs(C.from_angle(theta), kappa), fd, atol=1e-9)


def test_ode_contains_both_frame_equations():
    # T' = 2 [[a, -b], [b, a]] (a', b') equals kappa N, and N' equals -kappa T (the seed's algebra)
    rng = np.random.default_rng(4)
    ab = C.normalize(rng.normal(size=(500, 2)))
    kappa = rng.normal(size=500)
    a, b = ab.T
    da, db = C.ode_rhs(ab, kappa).T
    F = C.frame_matrix(ab)
    T, N = F[:, :, 0], F[:, :, 1]
    dT = 2 * np.stack([a * da - b * db, a * db + b * da], -1)
    dN = 2 * np.stack([-(a * db + b * da), a * da - b * db], -1)  # N = (-2ab, a² - b²)
    np.testing.assert_allclose(dT, kappa[:, None] * N, atol=1e-14)
    np.testing.assert_allclose(dN, -kappa[:, None] * T, atol=1e-14)


def test_integrated_frames_obey_frenet_equations_by_finite_differences():
    s = np.linspace(0.0, 6.0, 6001)

    def kappa(x):
        return 1.5 * np.sin(x) + 0.3 * x

    res = C.integrate_frames(kappa, s, theta0=0.4, origin=(1.0, -2.0))
    h = s[1] - s[0]
    T, N = res.frames[:, :, 0], res.frames[:, :, 1]
    dT = (T[2:] - T[:-2]) / (2 * h)
    dN = (N[2:] - N[:-2]) / (2 * h)
    k = kappa(s[1:-1])[:, None]
    np.testing.assert_allclose(dT, k * N[1:-1], atol=2e-6)  # T' = kappa N
    np.testing.assert_allclose(dN, -k * T[1:-1], atol=2e-6)  # N' = -kappa T
    dX = (res.points[2:] - res.points[:-2]) / (2 * h)
    np.testing.assert_allclose(dX, T[1:-1], atol=2e-6)  # x' = v T with v = 1
    # and the (a, b) themselves obey (a, b)' = (kappa/2)(-b, a)
    dab = (res.ab[2:] - res.ab[:-2]) / (2 * h)
    np.testing.assert_allclose(dab, C.ode_rhs(res.ab[1:-1], k[:, 0]), atol=2e-6)
    np.testing.assert_allclose(res.points[0], [1.0, -2.0], atol=0)
    np.testing.assert_allclose(res.ab[0], C.from_angle(0.4), atol=0)
    np.testing.assert_allclose(np.linalg.norm(res.ab, axis=1), 1.0, atol=1e-15)
    np.testing.assert_allclose(res.ab, C.from_angle(res.theta), atol=1e-12)
    assert res.t is s or np.array_equal(res.t, s)
    assert res.frames.shape == (6001, 2, 2) and res.points.shape == (6001, 2)


def test_circle_is_exact_and_a_full_turn_flips_ab():
    s = np.linspace(0, TAU * 2.0, 37)  # coarse on purpose: arcs are exact
    res = C.integrate_frames(0.5, s)  # radius 2, one full turn
    R = 2.0
    exact = np.stack([R * np.sin(s / R), R * (1 - np.cos(s / R))], -1)
    np.testing.assert_allclose(res.points, exact, atol=1e-13)
    np.testing.assert_allclose(res.frames, C.frame_matrix_from_angle(s / R), atol=1e-14)
    # after a 2 pi turn the frame is back but (a, b) -> -(a, b): the double cover
    np.testing.assert_allclose(res.frames[-1], np.eye(2), atol=1e-14)
    np.testing.assert_allclose(res.ab[-1], -res.ab[0], atol=1e-14)
    # continuous: steps of (a, b) are the chords of half-angle steps, 2 sin(dtheta/4)
    chord = 2 * np.sin((s[1] - s[0]) / R / 4)
    np.testing.assert_allclose(np.linalg.norm(np.diff(res.ab, axis=0), axis=1), chord, atol=1e-14)


def test_speed_scales_the_parameter_not_the_shape():
    t = np.linspace(0, np.pi, 201)
    fast = C.integrate_frames(1.0, t, speed=2.0)
    s = np.linspace(0, TAU, 201)
    slow = C.integrate_frames(1.0, s)
    np.testing.assert_allclose(fast.points, slow.points, atol=1e-13)
    np.testing.assert_allclose(fast.frames, slow.frames, atol=1e-14)
    # variable speed: s(t) = t², kappa(s) = s -> the same clothoid
    t = np.linspace(0, np.sqrt(3.0), 161)
    res = C.integrate_frames(lambda x: x**2, t, speed=lambda x: 2 * x)
    np.testing.assert_allclose(res.points, clothoid(t**2), atol=1e-6)


def test_clothoid_against_fresnel_and_fourth_order_convergence():
    errs = []
    for n in (21, 41, 81, 161):
        s = np.linspace(0, 3.0, n)
        a = C.integrate_frames(lambda x: x, s)
        b = C.integrate_frames(s.copy(), s)  # the same curvature as samples
        np.testing.assert_allclose(a.points, b.points, atol=1e-14)
        errs.append(np.abs(a.points - clothoid(s)).max())
        np.testing.assert_allclose(a.frames, C.frame_matrix_from_angle(s**2 / 2), atol=1e-13)
    assert errs[-1] < 1e-8
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(rates > 3.7), rates


def test_nonuniform_grid_and_samples():
    rng = np.random.default_rng(5)
    s = np.sort(np.concatenate([[0.0, 4.0], rng.uniform(0, 4, 3000)]))
    res = C.integrate_frames(np.cos(s), s)  # kappa samples; theta = sin(s)
    np.testing.assert_allclose(res.theta, np.sin(s), atol=1e-5)
    np.testing.assert_allclose(res.frames, C.frame_matrix_from_angle(np.sin(s)), atol=1e-5)


# ----------------------------------------------------------------------------------------------
# malformed input


def test_errors():
    with pytest.raises(ValueError, match=r"zero \(a, b\)"):
        C.to_angle([0.0, 0.0])
    with pytest.raises(ValueError, match=r"zero \(a, b\)"):
        C.normalize(np.array([[1.0, 0.0], [0.0, 0.0]]))
    for fn in (C.to_angle, C.normalize, C.frame_matrix):
        with pytest.raises(ValueError, match=r"shape \(\.\.\., 2\)"):
            fn(np.ones(3))
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 2\)"):
        C.multiply(np.ones(2), np.ones((4, 3)))
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 2\)"):
        C.rotate_point(np.ones(2), np.ones(3))
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 2\)"):
        C.ode_rhs(1.0, 1.0)
    t = np.linspace(0, 1, 10)
    with pytest.raises(ValueError, match="strictly increasing"):
        C.integrate_frames(1.0, t[::-1])
    with pytest.raises(ValueError, match="strictly increasing"):
        C.integrate_frames(1.0, np.array([0.0, 1.0, 1.0, 2.0]))
    with pytest.raises(ValueError, match="1-D"):
        C.integrate_frames(1.0, t.reshape(2, 5))
    with pytest.raises(ValueError, match="at least 2"):
        C.integrate_frames(1.0, [0.0])
    with pytest.raises(ValueError, match="non-finite"):
        C.integrate_frames(1.0, np.array([0.0, np.nan, 1.0]))
    with pytest.raises(ValueError, match=r"kappa has shape \(5,\).*\(10,\)"):
        C.integrate_frames(np.ones(5), t)
    with pytest.raises(ValueError, match=r"speed has shape \(3,\)"):
        C.integrate_frames(1.0, t, speed=np.ones(3))
    with pytest.raises(ValueError, match=r"kappa\(t\) must return"):
        C.integrate_frames(lambda x: np.ones(3), t)
    with pytest.raises(ValueError, match="kappa has non-finite"):
        C.integrate_frames(np.full(10, np.inf), t)
    with pytest.raises(ValueError, match="origin"):
        C.integrate_frames(1.0, t, origin=(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="theta0"):
        C.integrate_frames(1.0, t, theta0=np.nan)
