"""pipeline.algebra.frames, Part III: Frenet, parallel transport and geodesic reference as quaternions."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.linalg import expm

from pipeline.algebra import curves as C
from pipeline.algebra import frames as F
from pipeline.algebra import integrators as I
from pipeline.algebra import quaternion as Q

RNG = np.random.default_rng(20240611)
X = np.array([1.0, 0.0, 0.0])


def skew(w):
    w1, w2, w3 = w
    return np.array([[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0.0]])


def total_torsion(curve):
    """∫ tau ds over one period, by adaptive quadrature."""
    def f(s):
        return float(curve.torsion(np.array([s]))[0] * curve.speed(np.array([s]))[0])

    return quad(f, 0.0, curve.period, limit=500, epsabs=1e-13, epsrel=1e-13)[0]


def wrap(a):
    return float(np.angle(np.exp(1j * a)))


def assert_rotations(frames, atol=1e-12):
    gram = np.einsum("...ki,...kj->...ij", frames, frames)
    np.testing.assert_allclose(gram, np.broadcast_to(np.eye(3), gram.shape), atol=atol)
    np.testing.assert_allclose(np.linalg.det(frames), 1.0, atol=atol)


# --- the 4x4 quaternion frame equation --------------------------------------------


def test_frame_equation_matrix_is_the_square_root_of_the_3x3_system():
    w = RNG.normal(size=(20, 3))
    A = I.quaternion_frame_equation_matrix(w)
    assert A.shape == (20, 4, 4)
    np.testing.assert_array_equal(A, -np.swapaxes(A, 1, 2))  # antisymmetric
    w2 = np.sum(w * w, axis=1)
    np.testing.assert_allclose(A @ A, -0.25 * w2[:, None, None] * np.eye(4), atol=1e-14)
    q = Q.normalize(RNG.normal(size=(20, 4)))
    pure = np.concatenate([np.zeros((20, 1)), w], axis=1)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", A, q), 0.5 * Q.multiply(q, pure), atol=1e-15)
    for i in range(3):
        # the flow exp(tA) preserves |q| and is right multiplication by exp(t w/2)
        t = 0.7
        qt = expm(t * A[i]) @ q[i]
        assert np.linalg.norm(qt) == pytest.approx(1.0, abs=1e-14)
        np.testing.assert_allclose(qt, Q.multiply(q[i], Q.exp(0.5 * t * w[i])), atol=1e-14)
        # R(q)' = R(q) [w]x
        e = 1e-6
        dR = (Q.to_matrix(expm(e * A[i]) @ q[i]) - Q.to_matrix(expm(-e * A[i]) @ q[i])) / (2 * e)
        np.testing.assert_allclose(dR, Q.to_matrix(q[i]) @ skew(w[i]), atol=1e-8)


def test_frame_equation_matrix_validates_shape():
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3\)"):
        I.quaternion_frame_equation_matrix([1.0, 2.0])


# --- the Magnus integrator -----------------------------------------------------------


def omega_test(t):
    t = np.asarray(t)
    return np.stack([np.sin(t) + 0.3, 0.5 * np.cos(2 * t), 1.0 + 0.2 * t], axis=-1)


@pytest.mark.parametrize("frame", ["body", "world"])
def test_integrate_rates_matches_solve_ivp_to_fourth_order(frame):
    q0 = Q.normalize(np.array([0.3, -0.2, 0.9, 0.1]))
    t = np.linspace(0.0, 3.0, 31)

    def rhs(s, q):
        p = np.concatenate([[0.0], omega_test(s)])
        return 0.5 * (Q.multiply(q, p) if frame == "body" else Q.multiply(p, q))

    ref = solve_ivp(rhs, (0, 3), q0, t_eval=t, rtol=1e-13, atol=1e-14, method="DOP853").y.T
    errs = []
    for sub in (2, 4):
        q = I.integrate_rates(omega_test, t, q0, substeps=sub, frame=frame)
        np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
        errs.append(np.abs(q - ref).max())
    assert errs[1] < 1e-8
    assert 12 < errs[0] / errs[1] < 20  # fourth order


def test_integrate_rates_exact_for_constant_rate():
    w = np.array([0.4, -1.1, 2.0])
    t = np.linspace(0, 5, 11)
    q = I.integrate_rates(lambda s: np.broadcast_to(w, (len(s), 3)), t, [1, 0, 0, 0], substeps=1)
    np.testing.assert_allclose(q, Q.exp(0.5 * t[:, None] * w), atol=1e-14)


def test_integrate_rates_validates():
    with pytest.raises(ValueError, match="strictly increasing"):
        I.integrate_rates(omega_test, [0.0, 1.0, 1.0], [1, 0, 0, 0])
    with pytest.raises(ValueError, match="frame must be"):
        I.integrate_rates(omega_test, [0.0, 1.0], [1, 0, 0, 0], frame="space")
    with pytest.raises(ValueError, match="not finite at t"):
        I.integrate_rates(lambda s: np.full((len(s), 3), np.nan), [0.0, 1.0], [1, 0, 0, 0])


# --- Frenet ---------------------------------------------------------------------------


def helix_frenet(t, a, b):
    c = np.hypot(a, b)
    T = np.stack([-a * np.sin(t), a * np.cos(t), np.full_like(t, b)], axis=1) / c
    N = np.stack([-np.cos(t), -np.sin(t), np.zeros_like(t)], axis=1)
    return np.stack([T, N, np.cross(T, N)], axis=2)


def test_frenet_frames_of_helix_are_the_closed_form():
    a, b = 1.0, 0.4
    t = np.linspace(0, 4 * np.pi, 101)
    f = F.frenet_frames(C.helix(a, b), t)
    np.testing.assert_allclose(f, helix_frenet(t, a, b), atol=1e-14)
    assert_rotations(f)


def test_frenet_ode_reproduces_helix_frenet_frames():
    """Acceptance: the quaternion Frenet ODE gives the analytic helix frames to 1e-8."""
    a, b = 1.0, 0.4
    t = np.linspace(0, 4 * np.pi, 401)
    fr = F.frenet_ode(C.helix(a, b), t, substeps=4)
    err = np.abs(fr.frames - helix_frenet(t, a, b)).max()
    assert err < 1e-8
    np.testing.assert_allclose(fr.frames, Q.to_matrix(fr.q), atol=1e-15)
    assert np.all(np.sum(fr.q[1:] * fr.q[:-1], axis=1) > 0)  # sign-continuous


def test_frenet_ode_on_a_torus_knot_matches_analytic_frenet():
    knot = C.torus_knot(2, 3)
    t = np.linspace(0, 2 * np.pi, 801)
    fr = F.frenet_ode(knot, t, substeps=4)
    assert np.abs(fr.frames - F.frenet_frames(knot, t)).max() < 1e-9
    # the Frenet quaternion closes up to sign after one period
    assert abs(abs(fr.q[-1] @ fr.q[0]) - 1.0) < 1e-9


def test_frenet_quaternion_speed():
    """|q'| = (v/2) sqrt(kappa² + tau²), from finite differences of the integrated curve."""
    knot = C.torus_knot(2, 3)
    t = np.linspace(0, 2 * np.pi, 20001)
    fr = F.frenet_ode(knot, t, substeps=1)
    dq = np.gradient(fr.q, t, axis=0, edge_order=2)
    want = 0.5 * knot.speed(t) * np.hypot(knot.curvature(t), knot.torsion(t))
    np.testing.assert_allclose(np.linalg.norm(dq, axis=1), want, rtol=1e-5)
    w = I.angular_velocity(fr.q, t)
    np.testing.assert_allclose(w[:, 1], 0.0, atol=1e-4)  # no rotation about N


def test_frenet_zero_curvature_raises_naming_the_parameter():
    t = np.linspace(-1, 1, 41)  # contains t = 0 exactly
    with pytest.raises(ValueError, match=r"t = 0 \(sample 20\): zero curvature"):
        F.frenet_frames(C.cubic(), t)
    d1 = np.tile([1.0, 2.0, 0.0], (5, 1))
    with pytest.raises(ValueError, match="sample 0"):  # a straight line raises even with hold
        F.frenet_frames(d1, np.zeros((5, 3)), on_zero_curvature="hold")
    with pytest.raises(ValueError, match="zero speed"):
        F.frenet_frames(np.zeros((2, 3)), np.ones((2, 3)))


def test_frenet_flips_at_an_inflection_but_parallel_transport_does_not():
    cubic = C.cubic()
    t = np.linspace(-1, 1, 41)
    i0 = 20
    fren = F.frenet_framing(cubic, t, on_zero_curvature="hold")
    assert np.isfinite(fren.frames).all()
    N, B = fren.frames[:, :, 1], fren.frames[:, :, 2]
    # the hold rule: at the inflection N is the previous sample's normal
    T0 = fren.frames[i0, :, 0]
    held = N[i0 - 1] - (N[i0 - 1] @ T0) * T0
    np.testing.assert_allclose(N[i0], held / np.linalg.norm(held), atol=1e-14)
    # the Frenet flip: N and B change sign across t = 0
    assert N[i0 + 1] @ N[i0 - 1] < -0.95
    assert B[i0 - 1] @ [0, 0, 1] == pytest.approx(-1.0) and B[i0 + 1] @ [0, 0, 1] == pytest.approx(1.0)
    # on the quaternion curve the flip is a half turn about T: q_i . q_{i+1} ≈ 0 there
    dots = np.abs(np.sum(fren.q[1:] * fren.q[:-1], axis=1))
    assert dots.min() < 0.1 and np.sort(dots)[1] > 0.99
    # parallel transport (ODE and discrete) is smooth through the inflection
    pt = F.parallel_transport_ode(cubic, t, initial_normal=[0, 1, 0])
    ptd = F.parallel_transport_framing(cubic(t), initial_normal=[0, 1, 0])
    for fr in (pt, ptd):
        assert np.sum(fr.q[1:] * fr.q[:-1], axis=1).min() > 0.99
        np.testing.assert_allclose(fr.frames[:, :, 2], np.tile([0, 0, 1.0], (len(t), 1)), atol=1e-12)


def test_frenet_hold_on_a_sine_wave_flips_at_every_inflection():
    s = C.sine_wave(0.8, 1.0, periods=1.0)
    t = np.linspace(0, 2 * np.pi, 201)  # inflections at 0, pi, 2 pi (samples 0, 100, 200)
    f = F.frenet_frames(s, t, on_zero_curvature="hold")
    b = f[:, 2, 2]
    assert np.isfinite(f).all()
    assert np.all(b[1:100] < 0) and np.all(b[101:200] > 0)
    np.testing.assert_allclose(f[[0, 100, 200]], f[[1, 99, 199]], atol=0.05)  # held (up to the turn of T)
    np.testing.assert_allclose(b[[0, 100, 200]], b[[1, 99, 199]], rtol=1e-15)


# --- parallel transport ---------------------------------------------------------------


@pytest.mark.parametrize("curve", [C.torus_knot(2, 3), C.torus_knot(3, 5, 1.0, 0.5), C.viviani()],
                         ids=lambda c: c.name)
def test_parallel_transport_misses_closure_by_minus_total_torsion(curve):
    """Acceptance: Delta ≡ -∫tau ds (mod 2 pi), to 1e-6 (ODE and discrete double reflection).

    Viviani's curve lies on a sphere, so its total torsion is 0 and transport closes."""
    want = wrap(-total_torsion(curve))
    t = np.linspace(0, curve.period, 801)
    pt = F.parallel_transport_ode(curve, t, substeps=2)
    h = Q.multiply(Q.conjugate(pt.q[0]), pt.q[-1])
    assert np.abs(h[2:]).max() < 1e-9  # a rotation about T only
    assert abs(wrap(2 * np.arctan2(h[1], h[0]) - want)) < 1e-6
    pts = curve(curve.parameters(2000))
    alpha = F.closing_twist(pts, F.discrete_parallel_transport(pts, closed=True))
    assert abs(wrap(alpha - want)) < 1e-6
    if "viviani" in curve.name:
        assert abs(want) < 1e-9
    else:
        assert abs(want) > 0.3  # the check is not vacuous


def test_parallel_transport_ode_agrees_with_discrete_transport():
    knot = C.torus_knot(2, 3)
    t = knot.parameters(3000)
    pt = F.parallel_transport_ode(knot, t, initial_normal=[0, 0, 1])
    d = F.discrete_parallel_transport(knot(t), closed=True, initial_normal=[0, 0, 1])
    assert np.abs(pt.frames - d).max() < 1e-5
    assert_rotations(pt.frames)


def test_parallel_transport_is_the_bishop_equation():
    """Body rates of the transported quaternion are v (0, -k2, k1), k1 = kappa cos theta,
    k2 = kappa sin theta, with theta (Frenet N in the PT basis) obeying theta' = v tau."""
    knot = C.torus_knot(2, 3)
    t = np.linspace(0, 2 * np.pi, 4001)
    pt = F.parallel_transport_ode(knot, t, substeps=2)
    _, d1, d2, _ = knot.derivatives(t)
    v, kappa = knot.speed(t), knot.curvature(t)
    k1, k2 = F.bishop_curvatures(pt.frames, d1, d2)
    np.testing.assert_allclose(np.hypot(k1, k2), kappa, rtol=1e-10)
    N = F.frenet_frames(knot, t)[:, :, 1]
    theta = np.unwrap(np.arctan2(np.sum(N * pt.frames[:, :, 2], 1), np.sum(N * pt.frames[:, :, 1], 1)))
    np.testing.assert_allclose(k1, kappa * np.cos(theta), atol=1e-10)
    # theta(t) - theta(0) = ∫ v tau (composite 4-point Gauss-Legendre on each sample interval)
    x, wq = np.polynomial.legendre.leggauss(4)
    mid, half = 0.5 * (t[1:] + t[:-1]), 0.5 * np.diff(t)
    nodes = (mid[:, None] + half[:, None] * x).ravel()
    vt = (knot.speed(nodes) * knot.torsion(nodes)).reshape(-1, 4)
    integral = np.concatenate([[0.0], np.cumsum(half * (vt @ wq))])
    np.testing.assert_allclose(theta - theta[0], integral, atol=1e-9)
    w = I.angular_velocity(pt.q, t)
    want = v[:, None] * np.stack([np.zeros_like(k1), -k2, k1], axis=1)
    np.testing.assert_allclose(w, want, atol=2e-5 * np.abs(want).max())


def test_parallel_transport_quaternion_length_is_half_total_curvature():
    """Acceptance: |q'| = v kappa / 2, so the S³ length is K_tot / 2."""
    knot = C.torus_knot(2, 3)
    t = np.linspace(0, 2 * np.pi, 20001)
    pt = F.parallel_transport_ode(knot, t, substeps=1)
    dq = np.gradient(pt.q, t, axis=0, edge_order=2)
    v, kappa = knot.speed(t), knot.curvature(t)
    np.testing.assert_allclose(np.linalg.norm(dq, axis=1), 0.5 * v * kappa, rtol=5e-6)  # FD-limited
    steps = 2 * np.arctan2(np.linalg.norm(np.diff(pt.q, axis=0), axis=1),
                           np.linalg.norm(pt.q[1:] + pt.q[:-1], axis=1))
    k_tot = quad(lambda s: float(knot.speed(np.array([s]))[0] * knot.curvature(np.array([s]))[0]),
                 0, 2 * np.pi, limit=200, epsabs=1e-12)[0]
    assert steps.sum() == pytest.approx(0.5 * k_tot, rel=1e-6)


def test_hopf_image_of_the_quaternion_gauss_map_is_the_tantrix():
    for curve in (C.torus_knot(2, 3), C.viviani()):
        t = curve.parameters(500)
        for fr in (F.parallel_transport_ode(curve, t), F.parallel_transport_framing(curve(t), closed=True)):
            tan = fr.frames[:, :, 0]
            np.testing.assert_allclose(Q.rotate(fr.q, X), tan, atol=1e-13)
        np.testing.assert_allclose(Q.rotate(F.parallel_transport_ode(curve, t).q, X), curve.tangent(t), atol=1e-11)


def test_tangent_fibre_is_a_great_circle_of_frames_with_the_same_tangent():
    knot = C.torus_knot(2, 3)
    t = knot.parameters(7)
    pt = F.parallel_transport_ode(knot, t)
    a = np.linspace(0, 4 * np.pi, 25)
    ring = F.tangent_fibre(pt.q, a)
    assert ring.shape == (7, 25, 4)
    np.testing.assert_allclose(Q.rotate(ring, X), np.broadcast_to(pt.frames[:, None, :, 0], (7, 25, 3)), atol=1e-14)
    # in the plane of q and q*i: a great circle
    qi = Q.multiply(pt.q, [0, 1, 0, 0])
    recon = np.cos(a / 2)[None, :, None] * pt.q[:, None] + np.sin(a / 2)[None, :, None] * qi[:, None]
    np.testing.assert_allclose(ring, recon, atol=1e-15)


def test_parallel_transport_ode_validates():
    with pytest.raises(ValueError, match="parallel to the first tangent"):
        F.parallel_transport_ode(C.helix(), [0.0, 1.0], initial_normal=C.helix().tangent(0.0))
    with pytest.raises(ValueError, match="need a Curve"):
        F.parallel_transport_ode(np.zeros((5, 3)), [0.0, 1.0])


# --- geodesic reference ------------------------------------------------------------------


def test_geodesic_reference_first_column_is_the_tangent():
    knot = C.torus_knot(2, 3)
    t = knot.parameters(400)
    T = knot.tangent(t)
    g = F.geodesic_reference(T)
    np.testing.assert_allclose(g.frames[:, :, 0], T, atol=1e-14)
    assert_rotations(g.frames)
    np.testing.assert_allclose(g.frames, Q.to_matrix(g.q), atol=0)
    assert np.sum(g.q[1:] * g.q[:-1], axis=1).min() > 0.9  # continuous without flips
    # the convention: minimal rotation z -> T, after the fixed x -> z, y -> x, z -> y
    zq = np.concatenate([1 + T[:, 2:], np.cross([0, 0, 1.0], T)], axis=1)
    np.testing.assert_allclose(g.q, Q.multiply(Q.normalize(zq), [0.5, -0.5, -0.5, -0.5]), atol=1e-14)
    np.testing.assert_allclose(F.geodesic_reference([0, 0, 1.0]).frames, [[0, 1, 0], [0, 0, 1], [1, 0, 0]], atol=0)


def test_geodesic_reference_for_surfaces_and_other_references():
    d = RNG.normal(size=(200, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    g2 = F.geodesic_reference(d, column=2)
    np.testing.assert_allclose(g2.frames[:, :, 2], d, atol=1e-14)
    np.testing.assert_allclose(g2.q[:, 3], 0.0, atol=0)  # normalize(1 + z.d, z x d): q3 = 0
    np.testing.assert_allclose(g2.q, Q.normalize(np.concatenate([1 + d[:, 2:], np.cross([0, 0, 1.0], d)], 1)),
                               atol=1e-14)
    for ref in ([1.0, 2.0, -0.5], [0, 0, -1.0]):
        for col in (0, 1, 2):
            g = F.geodesic_reference(d, ref=ref, column=col)
            np.testing.assert_allclose(g.frames[:, :, col], d, atol=1e-13)
            r = np.asarray(ref) / np.linalg.norm(ref)
            np.testing.assert_allclose(F.geodesic_reference(r, ref=ref, column=col).frames[:, col], r, atol=1e-15)


def test_geodesic_reference_singular_direction_raises_and_near_it_stays_accurate():
    T = np.array([[1.0, 0, 0], [0, 0.6, -0.8], [0, 0, -1.0]])
    with pytest.raises(ValueError, match=r"singular at index \(2,\)"):
        F.geodesic_reference(T)
    e = 1e-7
    near = np.array([e, 0.0, -np.sqrt(1 - e * e)])
    g = F.geodesic_reference(near)
    np.testing.assert_allclose(g.frames[:, 0], near, atol=1e-12)
    assert_rotations(g.frames[None], atol=1e-12)
    # approached from x and from y, the frames differ by a half turn about the pole
    g2 = F.geodesic_reference(np.array([0.0, e, -np.sqrt(1 - e * e)]))
    np.testing.assert_allclose(g.frames[:, 0], g2.frames[:, 0], atol=1e-6)
    assert g.frames[:, 1] @ g2.frames[:, 1] == pytest.approx(-1.0, abs=1e-6)
    with pytest.raises(ValueError, match="column"):
        F.geodesic_reference(T[:2], column=3)


def test_framing_from_frames_is_sign_continuous():
    knot = C.torus_knot(2, 3)
    fr = F.framing_from_frames(F.discrete_parallel_transport(knot(knot.parameters(300)), closed=True))
    assert np.sum(fr.q[1:] * fr.q[:-1], axis=1).min() > 0.99
    np.testing.assert_allclose(Q.to_matrix(fr.q), fr.frames, atol=1e-12)
    with pytest.raises(ValueError, match=r"shape \(n, 3, 3\)"):
        F.framing_from_frames(np.eye(3))
