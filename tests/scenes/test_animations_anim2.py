"""Issue 17 animations (part4/rotation_4d_motion, part3/frame_evolution_motion,
part3/optimal_closed_framing_motion): the drawn geometry at several t against independent mathematics
(closed-form 4×4 rotations and a Hamilton product written here, scipy ODE integration, quadrature)."""

import functools
import importlib

import numpy as np
import pytest

from pipeline.figures import discover

REG = discover()


def module(fig_id):
    return importlib.import_module("scenes." + fig_id.replace("/", "."))


def named(stage, name):
    return [s for s in stage.objects if s.name == name]


def centre(shape):
    return np.asarray(shape.mesh.vertices).mean(axis=0)


# --- part4/rotation_4d_motion ----------------------------------------------------------------------

R4 = module("part4/rotation_4d_motion")
R4_STILL = module("part4/rotation_4d")
R4_TS = [0.0, 0.05, 0.125, 0.3, 0.5, 0.71, 0.9, 1.0]


def hamilton(a, b):
    """The quaternion product a b, scalar first, written out (independent of pipeline.algebra)."""
    a0, a1, a2, a3 = a
    b0, b1, b2, b3 = b
    return np.array([a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
                     a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
                     a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
                     a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0])


def double_rotation(alpha, beta):
    """The closed form: turn the (1, i) plane by α (1 → i) and the (j, k) plane by β (j → k)."""
    m = np.zeros((4, 4))
    for k, ang in ((0, alpha), (2, beta)):
        c, s = np.cos(ang), np.sin(ang)
        m[k:k + 2, k:k + 2] = [[c, -s], [s, c]]
    return m


def tesseract_vertices():
    return np.array([[a, b, c, d] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1) for d in (-1, 1)], float)


def central(x4):
    """K x⃗ / (D − x₀), the still's projection (its docstring), written out."""
    return R4_STILL.K * x4[:, 1:] / (R4_STILL.D - x4[:, :1])


def expected_r4(t):
    alpha, beta = 2 * np.pi * R4.TURNS_1I * t, 2 * np.pi * R4.TURNS_JK * t
    return double_rotation(alpha, beta) @ tesseract_vertices().T


@pytest.mark.parametrize("t", R4_TS)
def test_rotation_4d_motion_is_p_x_qbar_the_double_rotation(t):
    """p(t) x q̄(t) (Hamilton products here) = the closed-form double rotation = L(p) R(q̄); the drawn vertex
    markers are the central projections of those points, in the tesseract's vertex order."""
    p, q = R4.pair(t)
    x = tesseract_vertices()
    want = expected_r4(t).T
    qbar = q * np.array([1, -1, -1, -1])
    np.testing.assert_allclose([hamilton(hamilton(p, v), qbar) for v in x], want, atol=1e-12)
    from pipeline.algebra import rotation4d

    m = rotation4d.left_isoclinic_matrix(p) @ rotation4d.right_isoclinic_matrix(q)
    np.testing.assert_allclose(x @ m.T, want, atol=1e-12)
    np.testing.assert_allclose(R4.rotated(t), want, atol=1e-12)
    st = REG.figures["part4/rotation_4d_motion"].load()(t=t)
    drawn = np.array([centre(s) for s in named(st, "vertex")])
    assert drawn.shape == (16, 3)
    np.testing.assert_allclose(drawn, central(want), atol=1e-9)


@pytest.mark.parametrize("t", R4_TS)
def test_rotation_4d_motion_preserves_edges_and_draws_them_between_projected_vertices(t):
    x4 = R4.rotated(t)
    _, edges = R4_STILL.tesseract()
    assert len(edges) == 32
    # the rotation is an isometry of R⁴: every edge keeps length 2, every vertex |x| = 2
    np.testing.assert_allclose(np.linalg.norm(x4[edges[:, 0]] - x4[edges[:, 1]], axis=1), 2.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(x4, axis=1), 2.0, atol=1e-12)
    # each of the 32 edges is drawn: a tube lies along the segment between its two projected vertices
    pts = central(x4)
    tubes = [np.asarray(s.mesh.vertices) for s in REG.figures["part4/rotation_4d_motion"].load()(t=t).objects
             if s.name == "curve_tube"]

    def along(v, a, b):
        d = b - a
        u = (v - a) @ d / (d @ d)
        dist = np.linalg.norm(v - a - np.clip(u, 0, 1)[:, None] * d, axis=1)
        return dist.max() < 0.06 and abs(u.min()) < 0.05 and abs(u.max() - 1) < 0.05

    for a, b, _ in edges:
        assert any(along(v, pts[a], pts[b]) for v in tubes), f"edge {a}-{b} not drawn at t = {t}"


@pytest.mark.parametrize("t", R4_TS)
def test_rotation_4d_motion_shades_the_same_cell_at_every_t(t):
    """The shaded solid's corners are the images of the 8 vertices with x₃ = +1 at rest (the same cell
    followed, not whichever cell is at x₃ = +1 now); its faces are flat quadrilaterals wound outward."""
    x4 = expected_r4(t).T
    rest = tesseract_vertices()
    want = central(x4[rest[:, 3] == 1])
    (solid,) = named(REG.figures["part4/rotation_4d_motion"].load()(t=t), "cell")
    v = np.asarray(solid.mesh.vertices)
    assert v.shape == (36, 3)
    # every corner of the solid is one of the cell's projected vertices, and all 8 are used
    d = np.linalg.norm(v[:, None] - want[None], axis=2)
    assert d.min(axis=1).max() < 1e-9
    assert set(d.argmin(axis=1)) == set(range(8))
    # outward winding: each triangle's normal points away from the cell's centroid; the normals agree
    tri = v.reshape(-1, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    assert np.all(np.einsum("ij,ij->i", n, tri[:, 0] - want.mean(axis=0)) > 0)
    shading = np.asarray(solid.normals).reshape(-1, 3, 3)[:, 0]
    np.testing.assert_allclose(shading, n / np.linalg.norm(n, axis=1, keepdims=True), atol=1e-9)
    # the two triangles of each square are coplanar (a central projection keeps the cube's faces flat)
    for k in range(0, 12, 2):
        a, b = n[k] / np.linalg.norm(n[k]), n[k + 1] / np.linalg.norm(n[k + 1])
        assert a @ b == pytest.approx(1.0, abs=1e-9)
    if 0 < t < 0.5:  # while moving, the followed cell is not the one sitting at x₃ = +1 now
        now = central(x4[x4[:, 3] > 1 - 1e-9]) if np.sum(x4[:, 3] > 1 - 1e-9) == 8 else None
        assert now is None or not np.allclose(np.sort(now, axis=0), np.sort(want, axis=0))


def test_rotation_4d_motion_is_even_and_loops():
    """Vertices move at an even pace frame to frame (max step ≤ 1.5× mean), the dial hands turn by the
    planes' angles, and the last frame is the first (both angles whole turns)."""
    n = REG.figures["part4/rotation_4d_motion"].frames
    ts = np.arange(n) / (n - 1)
    pos = np.array([central(expected_r4(t).T) for t in ts])
    step = np.linalg.norm(np.diff(pos, axis=0), axis=2).max(axis=1)
    assert step.max() <= 1.5 * step.mean()
    np.testing.assert_allclose(pos[-1], pos[0], atol=1e-9)
    for t in (0.0, 0.2, 0.6):
        st = REG.figures["part4/rotation_4d_motion"].load()(t=t)
        hands = named(st, "hand")
        for hand, ang, at in zip(hands, (4 * np.pi * t, 2 * np.pi * t), R4_STILL.DIALS_AT, strict=True):
            v = np.asarray(hand.mesh.vertices)
            tip = v[np.argmax(np.linalg.norm(v - at, axis=1))] - at
            want = np.cos(ang) * R4_STILL.RIGHT + np.sin(ang) * R4_STILL.UP
            np.testing.assert_allclose(tip / np.linalg.norm(tip), want, atol=1e-9)


# --- part3/frame_evolution_motion ------------------------------------------------------------------

FE = module("part3/frame_evolution_motion")
FE_TS = [0.0, 0.1, 0.37, 0.5, 0.52, 0.8, 1.0]


def frenet_serret(kappa, tau):
    """T' = κ N, N' = −κ T + τ B, B' = −τ N, x' = T as a first-order system of 12 unknowns."""
    def rhs(s, y):
        t, n, b = y[0:3], y[3:6], y[6:9]
        k, w = kappa(s), tau(s)
        return np.concatenate([k * n, -k * t + w * b, -w * n, t])
    return rhs


@functools.cache
def helix_ode():
    from scipy.integrate import solve_ivp

    y0 = np.concatenate([np.eye(3).T.ravel(), np.zeros(3)])  # T = x̂, N = ŷ, B = ẑ at the origin
    return solve_ivp(frenet_serret(lambda s: FE.KAPPA, lambda s: FE.TAU), (0.0, FE.S_END), y0,
                     method="DOP853", rtol=1e-12, atol=1e-13, dense_output=True)


def drawn_frame(stage):
    """(point, frame) of the travelling triad: its origin marker and its three arrows' tips."""
    (cur,) = named(stage, "current")
    p = centre(cur)
    cols = []
    for axis in "TNB":
        (arm,) = named(stage, f"triad.{axis}")
        v = np.asarray(arm.mesh.vertices)
        tip = v[np.argmax(np.linalg.norm(v - p, axis=1))]
        cols.append((tip - p) / FE.TRIAD)
    return p, np.array(cols).T


@pytest.mark.parametrize("t", FE_TS)
def test_frame_evolution_motion_frame_is_the_frenet_serret_solution(t):
    """The drawn frame and point at t are the placement (read off the t = 0 frame: a rigid motion) of
    scipy's DOP853 solution of the Frenet–Serret equations at s = t·S, to 1e-6."""
    from pipeline.geometry.motion import STUB

    sol = helix_ode().sol
    fig = REG.figures["part3/frame_evolution_motion"].load()
    # at t = 0 the drawn piece is STUB long: its frame is the solution's at s = STUB
    p_stub, f_stub = drawn_frame(fig(t=0.0))
    m = f_stub @ sol(STUB)[:9].reshape(3, 3)
    np.testing.assert_allclose(m.T @ m, np.eye(3), atol=1e-9)
    assert np.linalg.det(m) == pytest.approx(1.0, abs=1e-9)
    o = p_stub - m @ sol(STUB)[9:]
    y = sol(max(FE.S_END * t, STUB))
    p, f = drawn_frame(fig(t=t))
    np.testing.assert_allclose(f, m @ y[:9].reshape(3, 3).T, atol=1e-6)  # columns T, N, B
    np.testing.assert_allclose(p, o + m @ y[9:], atol=1e-6)


@pytest.mark.parametrize("t", [0.2, 0.55, 1.0])
def test_frame_evolution_motion_curve_is_the_integral_of_t(t):
    """Every drawn curve point is ∫₀ˢ T ds (vector quadrature of the ODE's T) placed, and the tube runs
    from the start to the frame; T is the drawn curve's tangent (finite differences)."""
    from scipy.integrate import quad_vec

    m, o = FE.placement()
    pts, frames = FE.grown_to(t)
    s = np.linspace(0.0, FE.S_END * t, len(pts))
    sol = helix_ode().sol
    for k in (len(pts) // 3, len(pts) - 1):
        integral, _ = quad_vec(lambda u: sol(u)[0:3], 0.0, s[k], epsabs=1e-12, epsrel=1e-12)
        np.testing.assert_allclose(pts[k], o + m @ integral, atol=1e-6)
    tangent = np.gradient(pts, s, axis=0, edge_order=2)
    np.testing.assert_allclose(tangent[1:-1], frames[1:-1, :, 0], atol=1e-3)
    p, _ = drawn_frame(REG.figures["part3/frame_evolution_motion"].load()(t=t))
    np.testing.assert_allclose(p, pts[-1], atol=1e-12)


def test_frame_evolution_motion_ends_as_the_still_and_moves_evenly():
    still = module("part3/frame_evolution")
    pts, frames = FE.grown_to(1.0)
    want, want_frames = still.placed(0)  # the helix
    np.testing.assert_allclose(pts[-1], want[-1], atol=1e-8)
    np.testing.assert_allclose(frames[-1], want_frames[-1], atol=1e-8)
    n = REG.figures["part3/frame_evolution_motion"].frames
    sol = helix_ode().sol
    ends = np.array([sol(FE.S_END * k / (n - 1))[9:] for k in range(n)])
    step = np.linalg.norm(np.diff(ends, axis=0), axis=1)
    assert step.max() <= 1.05 * step.mean()  # unit speed along the curve, even arc length per frame


# --- part3/optimal_closed_framing_motion -----------------------------------------------------------

OC = module("part3/optimal_closed_framing_motion")
OC_STILL = module("part3/optimal_closed_framing")
OC_TS = [0.0, 0.2, 0.5, 0.77, 1.0]


def knot_closed_form(u):
    """The (2, 3) torus knot of the still (R = 1, r = 0.42) from parameter SEAM, written out."""
    v = np.asarray(u) + OC_STILL.SEAM
    rho = 1.0 + 0.42 * np.cos(3 * v)
    return np.stack([rho * np.cos(2 * v), rho * np.sin(2 * v), 0.42 * np.sin(3 * v)], axis=-1)


@functools.cache
def knot_transport():
    """Independent parallel transport: the Bishop equation dN/du = −(N·dT/du) T integrated by scipy (DOP853)
    round the knot from the drawn N(0), with the accumulated curvature K(u) = ∫ κ |x'| du alongside."""
    from scipy.integrate import solve_ivp

    curve = OC_STILL.KNOT

    def tangent_and_rate(u):
        d1, d2 = curve.derivative(u, 1), curve.derivative(u, 2)
        speed = np.linalg.norm(d1)
        t = d1 / speed
        dt = (d2 - (d2 @ t) * t) / speed
        return t, dt, speed

    def rhs(u, y):
        t, dt, speed = tangent_and_rate(u)
        n = y[:3]
        return np.concatenate([-(n @ dt) * t, [np.linalg.norm(dt)]])  # |dT/du| = κ |x'|

    st = REG.figures["part3/optimal_closed_framing_motion"].load()(t=0.0)
    n0 = arrow_direction(st, "seam_start", knot_point(0.0))
    sol = solve_ivp(rhs, (0.0, curve.period), np.concatenate([n0, [0.0]]), method="DOP853", rtol=1e-12,
                    atol=1e-13, dense_output=True)
    return sol, tangent_and_rate


def knot_point(u):
    return OC_STILL.KNOT_AT + knot_closed_form(u)


def arrow_direction(stage, name, base, index=0):
    """The unit direction from `base` to the tip (the farthest vertex) of the index-th shape named `name`."""
    v = np.asarray(named(stage, name)[index].mesh.vertices)
    tip = v[np.argmax(np.linalg.norm(v - base, axis=1))]
    return (tip - base) / np.linalg.norm(tip - base)


def signed_angle(a, b, axis):
    return float(np.arctan2(np.cross(a, b) @ axis, a @ b))


def holonomy_oracle():
    """Δ: the angle about T(0) from N(0) to N transported once round (scipy), in (−π, π]."""
    sol, tr = knot_transport()
    t0 = tr(0.0)[0]
    return signed_angle(sol.y[:3, 0], sol.sol(OC_STILL.KNOT.period)[:3], t0)


def test_optimal_closed_framing_motion_holonomy_is_independent():
    """The transport ODE's Δ agrees with −∫τ ds (mod 2π, by quadrature) and with the seam gap at t = 0."""
    from scipy.integrate import quad

    curve = OC_STILL.KNOT
    u = np.linspace(0, 2 * np.pi, 9)[:-1]
    np.testing.assert_allclose(curve(u), knot_closed_form(u), atol=1e-12)  # the knot is the closed form

    def torsion_speed(s):
        d1, d2, d3 = (curve.derivative(s, k) for k in (1, 2, 3))
        c = np.cross(d1, d2)
        return (c @ d3) / (c @ c) * np.linalg.norm(d1)

    total_tau = quad(torsion_speed, 0.0, curve.period, limit=400, epsabs=1e-12, epsrel=1e-12)[0]
    delta = holonomy_oracle()
    assert np.angle(np.exp(1j * (delta + total_tau))) == pytest.approx(0.0, abs=1e-7)
    assert abs(delta) > 0.5  # a visible gap to close
    st = REG.figures["part3/optimal_closed_framing_motion"].load()(t=0.0)
    base = knot_point(0.0)
    t0 = knot_transport()[1](0.0)[0]
    gap = signed_angle(arrow_direction(st, "seam_start", base), arrow_direction(st, "seam_end", base), t0)
    assert gap == pytest.approx(delta, abs=1e-7)
    assert OC.gap(0.0) == pytest.approx(delta, abs=1e-7)


@pytest.mark.parametrize("t", OC_TS)
def test_optimal_closed_framing_motion_frames_are_the_twisted_transport(t):
    """At t the drawn N arrows are the scipy-transported N turned about T by −w Δ K(u)/K_tot, w = ease(t),
    K by the same ODE; the frames are orthonormal, right-handed, T the knot's tangent; the seam's gap is
    (1 − w) Δ and at t = 1 the framing closes: frame(L) = frame(0)."""
    sol, tr = knot_transport()
    k_tot = sol.sol(OC_STILL.KNOT.period)[3]
    delta = holonomy_oracle()
    w = 3 * t**2 - 2 * t**3
    o = OC_STILL.framing()
    q, fr = OC.morphed(t)
    np.testing.assert_allclose(np.einsum("nji,njk->nik", fr, fr), np.broadcast_to(np.eye(3), fr.shape), atol=1e-9)
    np.testing.assert_allclose(np.linalg.det(fr), 1.0, atol=1e-9)
    tangents = np.array([tr(u)[0] for u in o.t])
    np.testing.assert_allclose(fr[:-1, :, 0], tangents, atol=1e-9)
    st = REG.figures["part3/optimal_closed_framing_motion"].load()(t=t)
    for k, i in enumerate(OC_STILL.arrow_samples()):
        u = o.t[i]
        y = sol.sol(u)
        want = signed_angle(y[:3], arrow_direction(st, "n_arrow", knot_point(u), k), tr(u)[0])
        assert want == pytest.approx(-w * delta * y[3] / k_tot, abs=1e-7)
    base = knot_point(0.0)
    t0 = tr(0.0)[0]
    gap = signed_angle(arrow_direction(st, "seam_start", base), arrow_direction(st, "seam_end", base), t0)
    assert gap == pytest.approx((1 - w) * delta, abs=1e-7)
    if t == 1.0:
        np.testing.assert_allclose(fr[-1], fr[0], atol=1e-9)
        np.testing.assert_allclose(q[-1], q[0], atol=1e-9)  # the shortest class closes at +q(0)
        np.testing.assert_allclose(centre(named(st, "qL")[0]), centre(named(st, "q0")[0]), atol=1e-9)


def test_optimal_closed_framing_motion_s3_curve_and_pace():
    """The S³ curve drawn is the twisted framing's quaternions in the ball (R(q) = the frames), and the N
    arrow tips move at an eased, even pace (max per-frame step ≤ 1.6× the mean: smoothstep's peak is 1.5)."""
    from scipy.spatial.transform import Rotation

    for t in (0.3, 0.9):
        q, fr = OC.morphed(t)
        np.testing.assert_allclose(Rotation.from_quat(np.c_[q[:, 1:], q[:, :1]]).as_matrix(), fr, atol=1e-9)
        st = REG.figures["part3/optimal_closed_framing_motion"].load()(t=t)
        (s3,) = named(st, "s3_curve")
        v = np.asarray(s3.mesh.vertices)
        # each drawn tube vertex lies within the tube radius of the polyline of ball points
        ball = OC_STILL.BALL_AT + OC_STILL.BALL * q[:, 1:]
        d = np.linalg.norm(v[:, None] - ball[None], axis=2).min(axis=1)
        assert d.max() < 0.045 * 1.05 + np.linalg.norm(np.diff(ball, axis=0), axis=1).max()
    n = REG.figures["part3/optimal_closed_framing_motion"].frames
    tips = []
    for k in range(n):
        _, fr = OC.morphed(k / (n - 1))
        tips.append(fr[OC_STILL.arrow_samples(), :, 1])
    step = np.linalg.norm(np.diff(np.array(tips), axis=0), axis=2).max(axis=1)
    assert step.max() <= 1.6 * step.mean()
