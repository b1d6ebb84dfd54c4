"""Part III figures: the geometry each scene builds agrees with the mathematics it shows."""

import importlib

import numpy as np
import pytest

from pipeline import palette
from pipeline.algebra import curves, frames, hopf, integrators, projections, quaternion, surface_frames
from pipeline.figures import discover

REG = discover()
PART3 = {
    "part3/frenet_vs_parallel": 2, "part3/tantrix": 1, "part3/gauss_map_rings": 3,
    "part3/optimal_closed_framing": 3, "part3/frame_evolution": 3, "part3/sphere_framing": 1,
    "part3/torus_framing": 1,
}
ASPECT = 16 / 9


def module(fig_id):
    return importlib.import_module("scenes." + fig_id.replace("/", "."))


def shapes(stage, material=None, name=None):
    """Shapes of a stage with this material (a palette name or the Material object) and/or name."""
    out = []
    for s in stage.objects:
        if material is not None and not (s.material is material or s.material == material):
            continue
        if name is not None and s.name != name:
            continue
        out.append(s)
    return out


def distances_to_polyline(vertices, points, closed=False):
    """Distance of each vertex (m, 3) to the polyline through points (n, 3)."""
    v = np.asarray(vertices, float)
    p = np.asarray(points, float)
    a = p if closed else p[:-1]
    b = np.roll(p, -1, axis=0) if closed else p[1:]
    best = np.full(len(v), np.inf)
    for k in range(0, len(a), 64):  # blocks of segments keep memory small
        sa, sb = a[k:k + 64], b[k:k + 64]
        d = sb - sa
        t = np.einsum("mkj,kj->mk", v[:, None, :] - sa[None], d) / np.sum(d * d, axis=1)
        t = np.clip(t, 0.0, 1.0)
        near = sa[None] + t[..., None] * d[None]
        best = np.minimum(best, np.linalg.norm(v[:, None, :] - near, axis=2).min(axis=1))
    return best


def is_tube_along(shape, points, radius, closed=False, rtol=0.02):
    """Every vertex within `radius` of the polyline, and the wall (most vertices) at `radius`."""
    d = distances_to_polyline(shape.mesh.vertices, points, closed)
    return d.max() <= radius * (1 + rtol) and abs(np.median(d) - radius) <= rtol * radius


def arrow_spans(shape, start, end, tol=1e-6):
    """Does the arrow shape run exactly from start (base) to end (tip) along the segment?"""
    start, end = np.asarray(start, float), np.asarray(end, float)
    d = end - start
    length = np.linalg.norm(d)
    d = d / length
    v = np.asarray(shape.mesh.vertices)
    t = (v - start) @ d
    radial = np.linalg.norm((v - start) - np.outer(t, d), axis=1)
    return abs(t.max() - length) < tol and abs(t.min()) < tol and radial.max() < 0.3 * length


def unit_rows(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


# ----------------------------------------------------------------------------------------------
# every figure


@pytest.mark.parametrize("fig_id,steps", sorted(PART3.items()))
def test_every_part3_figure_exists_builds_and_frames_its_labels(fig_id, steps):
    spec = REG.figures[fig_id]
    assert spec.steps == steps and spec.title
    for k in range(steps):
        stage = spec.stage(k)
        assert stage.objects and stage.labels and stage.caption
        for shape in stage.objects:
            assert np.all(np.isfinite(shape.mesh.vertices))
        cam = stage.placed_camera(ASPECT)
        w, h = 960, 540
        uv = cam.project(np.array([lab.at for lab in stage.labels]), w, h)
        assert np.all(uv[:, 2] > 0)
        # label anchors inside the frame and clear of the title/caption bands
        assert np.all((uv[:, 0] > 0.02 * w) & (uv[:, 0] < 0.98 * w)), fig_id
        assert np.all((uv[:, 1] > 0.1 * h) & (uv[:, 1] < 0.9 * h)), fig_id


# ----------------------------------------------------------------------------------------------
# Frenet versus parallel transport


@pytest.mark.parametrize("step", range(2))
def test_frenet_normal_flips_at_the_inflection_and_transport_is_continuous(step):
    m = module("part3/frenet_vs_parallel")
    pts, fr, pt, i0 = m.framings(step)
    tangent = frames.tangents(pts)
    for f in (fr, pt):  # both are frames of this curve: T is its tangent, right-handed, orthonormal
        np.testing.assert_allclose(f[1:-1, :, 0], tangent[1:-1], atol=1e-3)
        np.testing.assert_allclose(np.linalg.det(f), 1.0, atol=1e-9)
    dots_f = np.sum(fr[1:, :, 1] * fr[:-1, :, 1], axis=1)
    flips = np.flatnonzero(dots_f < 0)
    assert list(flips) == [i0]  # exactly one flip, right after the zero-curvature sample
    assert dots_f[i0] < -0.99  # a half turn: N -> -N
    dots_p = np.sum(pt[1:, :, 1] * pt[:-1, :, 1], axis=1)
    assert dots_p.min() > 0.995
    # parallel transport does not spin about T: N_{i+1} has no component along B_i (to O(h²))
    spin_p = np.abs(np.sum(pt[1:, :, 1] * pt[:-1, :, 2], axis=1))
    assert spin_p.max() < 2e-3
    # the two start from the same frame; on the plane curve they agree all the way to the inflection
    np.testing.assert_allclose(pt[0], fr[0], atol=0.02)  # T: the discrete end tangent, to O(h)
    assert abs(np.arctan2(fr[0][:, 1] @ pt[0][:, 2], fr[0][:, 1] @ pt[0][:, 1])) < 1e-9  # no turn about T
    if step == 0:
        np.testing.assert_allclose(pt[: i0 + 1], fr[: i0 + 1], atol=1e-3)


def test_frenet_vs_parallel_reads_off_the_angle_tau_s_before_the_inflection():
    m = module("part3/frenet_vs_parallel")
    stage = REG.figures["part3/frenet_vs_parallel"].stage(1)
    back, front, fr, pt, i0 = m.placed(1)
    shown = [lab for lab in stage.labels if lab.text.endswith("°")]
    before = [i for i in m.arrow_samples(len(back)) if i < i0]
    assert len(shown) == len(before) >= 3
    for lab, i in zip(shown, before, strict=True):
        # the angle about T from the transported N to the Frenet N, from the frames themselves ...
        n_f, n_p, b_p = fr[i][:, 1], pt[i][:, 1], pt[i][:, 2]
        angle = np.degrees(np.arctan2(n_f @ b_p, n_f @ n_p))
        # ... is tau s (the frames start together at s = 0), and that is what the label says
        assert abs(angle - np.degrees(m.TAU * m.SPACE_S[i])) < 0.5
        assert lab.text == f"{np.degrees(m.TAU * m.SPACE_S[i]):.0f}°" or abs(float(lab.text[:-1]) - angle) <= 0.5
    # the same angle drawn along the curve: a fin, at each sample before κ = 0 the fan from the transported
    # N to the Frenet N about T, at a fixed distance from the tube's axis; its outer edge is the Frenet N
    (fin,) = [s for s in stage.objects if s.name == "frenet turn"]
    v = np.asarray(fin.mesh.vertices).reshape(i0, -1, 3) - back[:i0, None, :]
    T = pt[:i0, :, 0]  # (the transported frames' T: the Frenet T to O(h) at the ends)
    assert np.abs(np.einsum("nkj,nj->nk", v, T)).max() < 1e-12  # each fan in the plane ⊥ T
    np.testing.assert_allclose(np.linalg.norm(v, axis=2), m.FIN_RADIUS, atol=1e-12)
    np.testing.assert_allclose(v[:, 0] / m.FIN_RADIUS, pt[:i0, :, 1], atol=1e-12)  # from the transported N
    np.testing.assert_allclose(v[1:, -1] / m.FIN_RADIUS, fr[1:i0, :, 1], atol=1e-2)  # to the Frenet N (inside)
    # the fan's angle is τs (rodrigues about T from the transported N, an independent construction)
    s_ = m.SPACE_S[:i0]
    n_p, b_p = pt[:i0, :, 1], pt[:i0, :, 2]
    expect = np.cos(m.TAU * s_)[:, None] * n_p + np.sin(m.TAU * s_)[:, None] * b_p
    assert np.abs(v[:, -1] / m.FIN_RADIUS - expect).max() < 1e-2


def test_frenet_frames_follow_the_torsion_on_the_space_curve():
    m = module("part3/frenet_vs_parallel")
    pts, fr, pt, i0 = m.framings(1)
    ds = np.diff(m.SPACE_S)
    # the Frenet frame spins about T at rate tau relative to the transported one
    rel = np.arctan2(np.sum(fr[:, :, 1] * pt[:, :, 2], axis=1), np.sum(fr[:, :, 1] * pt[:, :, 1], axis=1))
    before = np.unwrap(rel[:i0])  # up to the inflection (sample i0 holds the frame before it)
    np.testing.assert_allclose(np.diff(before) / ds[: i0 - 1], m.TAU, atol=2e-3)
    # the Frenet N points to the centre of curvature: x'' = kappa N with kappa = |kappa(s)|
    d2 = np.gradient(np.gradient(pts, m.SPACE_S, axis=0), m.SPACE_S, axis=0)
    k = np.abs(m.space_kappa(m.SPACE_S))
    inner = slice(5, -5)
    np.testing.assert_allclose(np.sum(d2 * fr[:, :, 1], axis=1)[inner], k[inner], atol=5e-3)


@pytest.mark.parametrize("step", range(2))
def test_frenet_vs_parallel_tubes_carry_their_frames(step):
    m = module("part3/frenet_vs_parallel")
    stage = REG.figures["part3/frenet_vs_parallel"].stage(step)
    back, front, fr, pt, i0 = m.placed(step)
    # the drawn curves are rigid motions of the framed one
    orig, fr0, pt0, _ = m.framings(step)
    for drawn in (back, front):
        np.testing.assert_allclose(np.linalg.norm(np.diff(drawn, axis=0), axis=1),
                                   np.linalg.norm(np.diff(orig, axis=0), axis=1), atol=1e-12)
    np.testing.assert_allclose(np.sum(fr[:, :, 1] * pt[:, :, 1], axis=1), np.sum(fr0[:, :, 1] * pt0[:, :, 1], axis=1),
                               atol=1e-12)
    (frenet,) = shapes(stage, "frenet")
    (parallel,) = shapes(stage, "parallel")
    assert is_tube_along(frenet, back, m.RADIUS)
    assert is_tube_along(parallel, front, m.RADIUS)
    stripes = shapes(stage, m.STRIPE)
    assert len(stripes) == 2
    r = 0.3 * m.RADIUS
    # one stripe runs along the Frenet N of the back tube, the other along the transported N in front
    assert any(is_tube_along(s, back + m.RADIUS * fr[:, :, 1], r) for s in stripes)
    assert any(is_tube_along(s, front + m.RADIUS * pt[:, :, 1], r) for s in stripes)
    assert not any(is_tube_along(s, back + m.RADIUS * pt[:, :, 1], r) for s in stripes)
    # N arrows stand off each tube along its own N; slate arrows repeat the transported N on the Frenet tube
    arrows = shapes(stage, "N", name="arrow")
    assert len(arrows) == 2 * m.ARROWS
    slate = shapes(stage, "curve", name="arrow")
    assert len(slate) == m.ARROWS
    for curve, f, drawn in ((back, fr, arrows), (front, pt, arrows), (back, pt, slate)):
        for i in m.arrow_samples(len(curve)):
            n = f[i][:, 1]
            assert any(arrow_spans(a, curve[i] + 0.8 * m.RADIUS * n, curve[i] + (m.RADIUS + m.ARROW) * n)
                       for a in drawn)
    # kappa = 0 is named on both tubes
    assert sum(lab.text == r"$\kappa = 0$" for lab in stage.labels) == 2
    if step == 0:  # the plane S-curve: Frenet N ends up on the other side, transported N on the same
        first, last = m.arrow_samples(len(back))[[0, -1]]
        assert fr[first][:, 1] @ fr[last][:, 1] < -0.99
        assert pt[first][:, 1] @ pt[last][:, 1] > 0.99


# ----------------------------------------------------------------------------------------------
# tantrix


def test_tantrix_is_the_unit_tangent_on_the_sphere():
    m = module("part3/tantrix")
    t = m.tantrix()
    np.testing.assert_allclose(np.linalg.norm(t, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(t, frames.tangents(m.knot_points(), closed=True), atol=5e-4)
    d1 = m.KNOT.derivative(m.T, 1)
    np.testing.assert_allclose(t, unit_rows(d1), atol=1e-14)
    stage = REG.figures["part3/tantrix"].stage(0)
    (curve,) = shapes(stage, "T", name="sphere_curve")
    r = np.linalg.norm(curve.mesh.vertices - m.SPHERE_AT, axis=1)
    assert np.all(np.abs(r - 1.002) <= 0.025 + 1e-9)  # on the unit sphere, within the tube radius
    assert is_tube_along(curve, m.SPHERE_AT + 1.002 * t, 0.025, closed=True)
    (knot,) = shapes(stage, "curve", name="curve_tube")
    assert is_tube_along(knot, m.knot_points(), 0.06, closed=True)
    # the arrow on the sphere is the same tangent as the arrow on the knot
    t0 = m.KNOT.tangent(m.S0)
    arrows = shapes(stage, "T", name="arrow")
    assert any(arrow_spans(a, m.SPHERE_AT, m.SPHERE_AT + 0.97 * t0) for a in arrows)
    x0 = m.KNOT_AT + m.KNOT(m.S0)
    assert any(arrow_spans(a, x0, x0 + 0.8 * t0) for a in arrows)


# ----------------------------------------------------------------------------------------------
# Gauss map and rings


def test_gauss_map_is_a_sign_continuous_parallel_transport_lift_of_the_tantrix():
    m = module("part3/gauss_map_rings")
    g = m.gauss_map()
    q = g.q
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    assert np.min(np.sum(q[1:] * q[:-1], axis=1)) > 0.99  # sign-continuous
    np.testing.assert_allclose(q[0], [1, 0, 0, 0], atol=1e-12)  # starts at the identity: ball centre
    # Hopf image R(q) x̂ = T: the tantrix of the helix
    np.testing.assert_allclose(hopf.hopf(q), m.HELIX.tangent(m.S), atol=1e-9)
    # parallel transport: no body angular velocity about T
    omega = integrators.angular_velocity(q, m.S, frame="body")
    kappa = m.HELIX.curvature(m.S) * m.HELIX.speed(m.S)
    assert np.max(np.abs(omega[:, 0])) < 1e-3
    np.testing.assert_allclose(np.linalg.norm(omega, axis=1)[2:-2], kappa[2:-2], rtol=1e-3)


@pytest.mark.parametrize("step", range(3))
def test_rings_are_fibres_of_frames_with_one_tangent(step):
    m = module("part3/gauss_map_rings")
    g = m.gauss_map()
    i = m.RING_AT[step]
    r = m.ring(step)
    np.testing.assert_allclose(np.linalg.norm(r, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(hopf.hopf(r), np.broadcast_to(g.frames[i][:, 0], (len(r), 3)), atol=1e-12)
    np.testing.assert_allclose(r[0], g.q[i], atol=1e-15)  # the ring passes through q(s)
    assert np.linalg.matrix_rank(r, tol=1e-9) == 2  # a great circle: a 2-plane through 0 in R⁴
    # the frames on a ring differ only by a spin about T
    spun = quaternion.to_matrix(r)
    np.testing.assert_allclose(spun[:, :, 0], np.broadcast_to(g.frames[i][:, 0], (len(r), 3)), atol=1e-12)
    stage = REG.figures["part3/gauss_map_rings"].stage(step)
    ring_tubes = [s for s in shapes(stage, "angle", name="curve_tube")]
    assert len(ring_tubes) == 1
    assert is_tube_along(ring_tubes[0], m.BALL_AT + m.BALL * r[:, 1:], 0.016, closed=True)


@pytest.mark.parametrize("step", range(3))
def test_gauss_map_rings_are_seen_obliquely_and_the_frame_is_named(step):
    m = module("part3/gauss_map_rings")
    stage = REG.figures["part3/gauss_map_rings"].stage(step)
    g = m.gauss_map()
    i = m.RING_AT[step]
    cam = stage.placed_camera(ASPECT)
    view = np.asarray(cam.origin) - np.asarray(cam.target)
    view /= np.linalg.norm(view)
    r = m.ring(step)[:, 1:]
    # the ring's plane: neither face-on (it would trace the ball's outline) nor edge-on
    normal = np.linalg.svd(r - r.mean(axis=0))[2][2]
    assert 0.25 <= abs(view @ normal) <= 0.8
    # the frame at the marked point: three labelled arms, none pointing at the camera
    pts = m.CURVE_AT + m.HELIX(m.S) - m.HELIX(m.S).mean(axis=0)
    names = {lab.text: lab for lab in stage.labels}
    for col, name in enumerate(("T", "N", "B")):
        arm = g.frames[i][:, col]
        lab = names[rf"$\hat{{\mathbf{{{name}}}}}$"]
        np.testing.assert_allclose(lab.at, pts[i] + 1.2 * m.TRIAD * arm, atol=1e-12)
        assert np.sqrt(1 - (view @ arm) ** 2) >= 0.5
    # both ends of the Gauss map are named: q(0) = 1 at the centre, q(L) where the curve ends
    np.testing.assert_allclose(names[r"$q(L)$"].at, m.BALL_AT + m.BALL * g.q[-1, 1:], atol=1e-12)
    np.testing.assert_allclose(g.q[0], [1, 0, 0, 0], atol=1e-12)


def test_gauss_map_curve_in_the_ball_is_coloured_by_hemisphere():
    m = module("part3/gauss_map_rings")
    g = m.gauss_map()
    stage = REG.figures["part3/gauss_map_rings"].stage(0)
    (curve,) = [s for s in shapes(stage, "curve", name="curve_tube") if s.colours is not None]
    x, sign = projections.ball(g.q)
    assert is_tube_along(curve, m.BALL_AT + m.BALL * x, 0.045)
    assert (sign < 0).any() and (sign > 0).any()  # it crosses q0 = 0
    # each vertex's colour is its nearest sample's hemisphere
    v = np.asarray(curve.mesh.vertices)
    nearest = np.argmin(np.linalg.norm(v[:, None, :] - (m.BALL_AT + m.BALL * x)[None], axis=2), axis=1)
    expect = np.where(sign[nearest, None] > 0, palette.NORTH, palette.SOUTH)
    agree = np.all(np.isclose(curve.colours, expect), axis=1)
    assert agree.mean() > 0.97  # all but vertices at a colour change


# ----------------------------------------------------------------------------------------------
# optimal framing of a closed curve


def test_parallel_transport_misses_closure_by_the_defect():
    m = module("part3/optimal_closed_framing")
    from scipy.integrate import quad

    o = m.framing()
    _, q, _ = m.shown(0)
    f0, f_end = quaternion.to_matrix(q[0]), quaternion.to_matrix(q[-1])
    np.testing.assert_allclose(f_end[:, 0], f0[:, 0], atol=1e-9)  # same tangent at the seam
    miss = np.arctan2(f_end[:, 1] @ f0[:, 2], f_end[:, 1] @ f0[:, 1])
    assert np.isclose(miss, o.defect, atol=1e-7)
    assert abs(o.defect) > 0.5  # a visible mismatch
    torsion_integral = quad(lambda s: m.KNOT.torsion(s) * m.KNOT.speed(s), 0, 2 * np.pi, limit=200)[0]
    assert np.isclose(np.angle(np.exp(1j * (o.defect + torsion_integral))), 0.0, atol=1e-7)  # Δ ≡ −∫τ ds
    # the transported end is not ±q(0)
    assert min(np.linalg.norm(q[-1] - q[0]), np.linalg.norm(q[-1] + q[0])) > 0.3


@pytest.mark.parametrize("step,sign", [(1, 1), (2, -1)])
def test_optimal_classes_close_at_plus_and_minus_q0(step, sign):
    m = module("part3/optimal_closed_framing")
    o = m.framing()
    _, q, cls = m.shown(step)
    assert cls.sign == sign
    # transport once round arrives at q(0) h; the twist there, phi(L) = -delta, lands on ±q(0)
    untwist = [np.cos(-cls.delta / 2), np.sin(-cls.delta / 2), 0.0, 0.0]
    end = quaternion.multiply(o.parallel.q[0], quaternion.multiply(o.holonomy, untwist))
    np.testing.assert_allclose(end, sign * o.parallel.q[0], atol=1e-9)
    np.testing.assert_allclose(q[-1], sign * q[0], atol=1e-15)
    assert np.min(np.sum(q[1:] * q[:-1], axis=1)) > 0.95  # a continuous loop, no jump at the seam
    np.testing.assert_allclose(cls.twist, -cls.delta * o.K / o.K_total, atol=1e-12)
    assert np.isclose(cls.length, 0.5 * np.hypot(o.K_total, cls.delta))
    from pipeline.algebra.optimal import discrete_s3_length

    assert np.isclose(discrete_s3_length(q), cls.length, rtol=2e-3)
    assert np.isclose(np.angle(np.exp(1j * (cls.delta - o.defect))), 0.0, atol=1e-9)  # delta = Δ + 2πn


def test_optimal_closed_framing_stripes_show_the_seam():
    m = module("part3/optimal_closed_framing")
    for step in range(3):
        stage = REG.figures["part3/optimal_closed_framing"].stage(step)
        _, q, _ = m.shown(step)
        fr = quaternion.to_matrix(q)
        (stripe,) = shapes(stage, m.STRIPE)
        pts = m.KNOT_AT + m.framing().points
        loop = np.vstack([pts, pts[:1]])
        assert is_tube_along(stripe, loop + m.RADIUS * fr[:, :, 1], 0.3 * m.RADIUS)
        gap = np.linalg.norm(fr[-1][:, 1] - fr[0][:, 1]) * m.RADIUS
        if step == 0:
            assert np.isclose(gap, 2 * m.RADIUS * abs(np.sin(m.framing().defect / 2)), atol=1e-9)
        else:
            assert gap < 1e-9
        (tube,) = shapes(stage, "parallel" if step == 0 else "optimal", name="frame_tube")
        assert is_tube_along(tube, pts, m.RADIUS, closed=True)


# ----------------------------------------------------------------------------------------------
# frame evolution


def test_constant_curvature_and_torsion_grow_the_closed_form_helix():
    m = module("part3/frame_evolution")
    ev = m.grown(0)
    k, t = m.HELIX_KAPPA, m.HELIX_TAU
    w = np.hypot(k, t)
    radius, rise = k / w**2, t / w**2  # radius, rise per radian about the Darboux axis
    axis = np.array([t, 0.0, k]) / w  # tau T0 + kappa B0 for the identity start frame
    centre = radius * np.array([0.0, 1.0, 0.0])  # x0 + radius N0
    rel = ev.points - centre
    along = rel @ axis
    off = np.linalg.norm(rel - np.outer(along, axis), axis=1)
    np.testing.assert_allclose(off, radius, atol=1e-10)
    np.testing.assert_allclose(along, rise * w * ev.s, atol=1e-10)  # pitch 2π tau/(kappa² + tau²) per turn
    np.testing.assert_allclose(np.linalg.norm(ev.q, axis=1), 1.0, atol=1e-13)


def test_linear_curvature_without_torsion_grows_the_euler_spiral():
    from scipy.special import fresnel

    m = module("part3/frame_evolution")
    ev = m.grown(1)
    np.testing.assert_allclose(ev.points[:, 2], 0.0, atol=1e-12)  # planar
    c, s = m.SPIRAL_RATE, ev.s
    s0 = s[0]
    # theta(s) = c (s² - s0²)/2; x + iy = ∫ exp(i theta) = exp(-i c s0²/2) ∫_{s0}^{s} exp(i c u²/2) du
    scale = np.sqrt(np.pi / c)
    S1, C1 = fresnel(s / scale)
    S0, C0 = fresnel(s0 / scale)
    z = np.exp(-0.5j * c * s0**2) * scale * ((C1 - C0) + 1j * (S1 - S0))
    np.testing.assert_allclose(ev.points[:, 0], z.real, atol=1e-8)
    np.testing.assert_allclose(ev.points[:, 1], z.imag, atol=1e-8)


def test_tendril_has_the_prescribed_curvature_and_torsion():
    m = module("part3/frame_evolution")
    ev = m.grown(2)
    d1, d2, d3 = curves.finite_difference_derivatives(ev.points, ev.s)
    inner = slice(10, -10)
    np.testing.assert_allclose(curves.curvature(d1, d2)[inner], m.TENDRIL_KAPPA, atol=1e-5)
    np.testing.assert_allclose(curves.torsion(d1, d2, d3)[inner], m.tendril_tau(ev.s)[inner], atol=1e-4)
    # the torsion really changes sign: left-handed, then right-handed
    assert m.tendril_tau(ev.s[0]) < -0.9 * m.TENDRIL_TAU and m.tendril_tau(ev.s[-1]) > 0.9 * m.TENDRIL_TAU


@pytest.mark.parametrize("step", range(3))
def test_frame_evolution_stage_shows_the_grown_frames(step):
    m = module("part3/frame_evolution")
    ev = m.grown(step)
    pts, fr = m.placed(step)
    # placed = a rigid motion of the grown curve and its frames
    d_grown = np.linalg.norm(ev.points[:, None] - ev.points[None, ::40], axis=2)
    np.testing.assert_allclose(np.linalg.norm(pts[:, None] - pts[None, ::40], axis=2), d_grown, atol=1e-9)
    np.testing.assert_allclose(np.einsum("nji,njk->nik", fr, fr), np.broadcast_to(np.eye(3), fr.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(fr), 1.0, atol=1e-12)
    stage = REG.figures["part3/frame_evolution"].stage(step)
    (tube,) = shapes(stage, "frenet", name="frame_tube")
    assert is_tube_along(tube, pts, m.RADIUS)
    tips = shapes(stage, "T", name="triad.T")
    assert len(tips) == m.TRIADS
    cam = stage.placed_camera(ASPECT)
    view = np.asarray(cam.origin) - np.asarray(cam.target)
    view /= np.linalg.norm(view)
    for i in m.triad_samples(fr):  # triads at curve points, along the grown frame there, none end-on
        for col, mat in enumerate("TNB"):
            assert any(arrow_spans(a, pts[i], pts[i] + m.TRIAD * fr[i][:, col]) for a in shapes(stage, mat))
            assert np.sqrt(1 - (view @ fr[i][:, col]) ** 2) >= m.MIN_FACE_ON - 0.05
    # the frames are Frenet frames of the drawn points: T along the tangent
    np.testing.assert_allclose(fr[1:-1, :, 0], frames.tangents(pts)[1:-1], atol=1e-3)
    # "s = 0" marks the sample where the parameter is zero
    (s0,) = [lab for lab in stage.labels if lab.text == r"$s = 0$"]
    np.testing.assert_allclose(s0.at, pts[np.argmin(np.abs(ev.s))] - (0.0, 0.0, 0.3), atol=1e-12)  # just below it
    assert abs(ev.s[np.argmin(np.abs(ev.s))]) < 0.02


@pytest.mark.parametrize("fig_id", sorted(f for f, n in PART3.items() if n > 1))
def test_part3_multi_step_figures_keep_one_camera(fig_id):
    spec = REG.figures[fig_id]
    cams = [spec.stage(k).placed_camera(ASPECT) for k in range(spec.steps)]
    for c in cams[1:]:
        assert c.origin == cams[0].origin and c.direction == cams[0].direction and c.target == cams[0].target


# ----------------------------------------------------------------------------------------------
# surfaces


def test_sphere_map_is_the_unit_disc_in_the_q1_q2_plane():
    m = module("part3/sphere_framing")
    g = m.GRID
    np.testing.assert_allclose(g.q[..., 3], 0.0, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(g.q, axis=-1), 1.0, atol=1e-14)
    np.testing.assert_allclose(g.frames[..., :, 2], g.points, atol=1e-14)  # N is the point
    th = g.u[:, None]
    np.testing.assert_allclose(np.linalg.norm(g.q[..., 1:3], axis=-1), np.sin(th / 2) + 0 * g.v, atol=1e-14)
    np.testing.assert_allclose(g.q[-1, :, 0], 0.0, atol=1e-15)  # the south pole: the whole rim, q0 = 0
    # the core's general geodesic reference frame agrees away from the south pole
    inner = g.points[:-1]
    np.testing.assert_allclose(frames.geodesic_reference(inner, column=2).q, g.q[:-1], atol=1e-12)
    stage = REG.figures["part3/sphere_framing"].stage(0)
    circles = shapes(stage, "geodesic", name="great_circle")
    radii = sorted(np.median(np.linalg.norm((c.mesh.vertices - m.DISC_AT)[:, :2], axis=1)) for c in circles)
    np.testing.assert_allclose(radii, m.DISC * np.sin(g.u[list(m.LATITUDES)] / 2), atol=1e-3)
    for c in circles:
        np.testing.assert_allclose(c.mesh.vertices[:, 2], 0.0, atol=0.0121)  # in the q3 = 0 plane
    # the disc markers are the map's points
    dots = shapes(stage, "geodesic", name="marker")
    centres = np.array([d.mesh.vertices.mean(axis=0) for d in dots])
    expect = np.concatenate([m.DISC_AT + m.DISC * g.q[i, ::m.EVERY_PHI][:-1, 1:] for i in m.LATITUDES])
    assert len(centres) == len(expect)
    assert np.max(np.min(np.linalg.norm(centres[:, None] - expect[None], axis=2), axis=1)) < 1e-3


def test_torus_map_lies_on_the_clifford_torus():
    m = module("part3/torus_framing")
    q = m.MAP.q
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-14)
    np.testing.assert_allclose(q[..., 1] * q[..., 3], q[..., 0] * q[..., 2], atol=1e-14)
    z1, z2 = surface_frames.clifford_coordinates(q)
    np.testing.assert_allclose(np.abs(z1), 1 / np.sqrt(2), atol=1e-14)
    np.testing.assert_allclose(np.abs(z2), 1 / np.sqrt(2), atol=1e-14)
    # the frames are the torus's coordinate frames [x_u/|x_u|, x_v/|x_v|, outward normal]
    s = m.SURFACE
    U, V = np.meshgrid(s.u, s.v, indexing="ij")
    xu = np.stack([-(m.R_MAJOR + m.R_MINOR * np.cos(V)) * np.sin(U),
                   (m.R_MAJOR + m.R_MINOR * np.cos(V)) * np.cos(U), 0 * U], axis=-1)
    xv = np.stack([-m.R_MINOR * np.sin(V) * np.cos(U), -m.R_MINOR * np.sin(V) * np.sin(U),
                   m.R_MINOR * np.cos(V)], axis=-1)
    np.testing.assert_allclose(s.frames[..., :, 0], unit_rows(xu), atol=1e-13)
    np.testing.assert_allclose(s.frames[..., :, 1], unit_rows(xv), atol=1e-13)
    core = np.stack([np.cos(U), np.sin(U), 0 * U], axis=-1) * m.R_MAJOR
    np.testing.assert_allclose(s.frames[..., :, 2], unit_rows(s.points - core), atol=1e-13)
    # the projection from the pole is the round torus with radii √2 and 1 (scaled), upright
    x = (m.project(q) - m.MAP_AT) / m.MAP_SCALE
    rho = np.hypot(x[..., 0], x[..., 1])
    np.testing.assert_allclose((rho - np.sqrt(2)) ** 2 + x[..., 2] ** 2, 1.0, atol=1e-10)


def test_torus_coordinate_circles_map_to_great_circles():
    m = module("part3/torus_framing")
    for a in m.QUARTERS:
        for loop in (m.u_circle(a), m.v_circle(a)):
            assert np.linalg.matrix_rank(loop, tol=1e-9) == 2  # a 2-plane through 0: a great circle
            assert np.min(np.sum(loop * np.roll(loop, -1, axis=0), axis=1)) > 0.99  # closed, continuous
        # along a v-circle e1 stays put: it is the Hopf fibre of all frames with that first column
        fib = hopf.hopf(m.v_circle(a))
        np.testing.assert_allclose(fib, np.broadcast_to(fib[0], fib.shape), atol=1e-12)
        np.testing.assert_allclose(fib[0], [-np.sin(a), np.cos(a), 0.0], atol=1e-12)
    stage = REG.figures["part3/torus_framing"].stage(0)
    (image,) = [s for s in stage.objects if s.colours is not None]
    qq = m.MAP.q[:-1, :-1].reshape(-1, 4)
    expect = np.where(qq[:, :1] >= 0, palette.NORTH, palette.SOUTH)
    np.testing.assert_allclose(image.colours, expect)
    np.testing.assert_allclose(image.mesh.vertices, m.project(qq), atol=1e-12)


# ----------------------------------------------------------------------------------------------
# the slide's parity rule (scenes/part3.md, "Closing the frame at least cost")


@pytest.mark.parametrize("name,closes_untwisted", [("circle", -1), ("viviani", +1)])
def test_closing_class_follows_the_lifted_holonomy_not_delta(name, closes_untwisted):
    """Both curves have Δ = 0; with Δₙ = 0 (no twist) the circle's frame comes back to −q(0) (its
    transport is a 2π turn about the plane's normal: q(s) = (cos s/2, 0, 0, sin s/2) q(0)), Viviani's
    to +q(0).  The class that optimal_framing reports for Δₙ = 0 is where transport really ends."""
    from pipeline.algebra import optimal

    curve = curves.circle() if name == "circle" else curves.viviani()
    o = optimal.optimal_framing(curve, 400)
    assert abs(o.defect) < 1e-8
    (untwisted,) = [c for c in o.classes if abs(c.delta) < 1e-8]
    assert untwisted.sign == closes_untwisted
    # the transported end, integrated once round on its own
    t = np.linspace(0.0, curve.period, 2001)
    pt = frames.parallel_transport_ode(curve, t)
    np.testing.assert_allclose(pt.q[-1], closes_untwisted * pt.q[0], atol=1e-6)
    if name == "circle":  # the closed form
        half = t[-1] / 2
        expect = quaternion.multiply([np.cos(half), 0.0, 0.0, np.sin(half)], pt.q[0])
        np.testing.assert_allclose(pt.q[-1], expect, atol=1e-6)


def test_sphere_frames_near_the_south_pole_show_its_singularity():
    """Round the ring 15° from the south pole, e1 (seen from below, in the x̂, ŷ directions) turns
    twice as φ goes once round, against not at all near the north pole: the frame at the pole
    depends on the direction of approach.  The drawn triads there are face-on to the camera."""
    m = module("part3/sphere_framing")
    assert 11 in m.LATITUDES and np.isclose(np.degrees(m.GRID.u[11]), 165.0)
    fine = surface_frames.sphere_geodesic_reference(n_theta=13, n_phi=73)
    for i, turns in ((1, 0.0), (11, 2.0)):
        e1 = fine.frames[i, :, :, 0]
        a = np.unwrap(np.arctan2(e1[:, 1], e1[:, 0]))
        assert abs((a[-1] - a[0]) / (2 * np.pi) - turns) < 1e-9
    stage = REG.figures["part3/sphere_framing"].stage(0)
    cam = stage.placed_camera(ASPECT)
    view = np.asarray(cam.origin) - np.asarray(cam.target)
    view /= np.linalg.norm(view)
    south = [a for a in shapes(stage, "T", name="triad.T") if a.mesh.vertices[:, 2].min() < m.SPHERE_AT[2] - 0.9]
    assert len(south) >= 3  # frames round the south pole are in the picture
    arms = [a for k in "TNB" for a in shapes(stage, k, name=f"triad.{k}")]
    for a in arms:
        v = np.asarray(a.mesh.vertices)
        axis = v[np.argmax(np.linalg.norm(v - v.mean(axis=0), axis=1))] - v.mean(axis=0)
        axis /= np.linalg.norm(axis)
        assert np.sqrt(1 - (view @ axis) ** 2) >= m.MIN_FACE_ON - 0.1


def test_torus_map_projection_draws_the_southern_half_small_as_the_label_says():
    m = module("part3/torus_framing")
    q = m.MAP.q[:-1, :-1].reshape(-1, 4)
    r = np.linalg.norm(m.project(q) - m.MAP_AT, axis=1)
    assert r[q[:, 0] < 0].mean() < 0.7 * r[q[:, 0] >= 0].mean()
    stage = REG.figures["part3/torus_framing"].stage(0)
    assert any("q_0 < 0" in lab.text and "small" in lab.text for lab in stage.labels)
    z1, z2 = surface_frames.clifford_coordinates(q)  # the caption's z1, z2
    np.testing.assert_allclose(z1, ((q[:, 0] - q[:, 2]) + 1j * (q[:, 1] + q[:, 3])) / np.sqrt(2), atol=1e-15)
    np.testing.assert_allclose(z2, ((q[:, 0] + q[:, 2]) + 1j * (q[:, 1] - q[:, 3])) / np.sqrt(2), atol=1e-15)
