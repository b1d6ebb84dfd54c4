"""Projections of S³ into 3D (docs/design.md §4, Part II): ball, discs, stereographic, gnomonic, log map."""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from pipeline.algebra import projections as P
from pipeline.algebra import quaternion as Q

RNG = np.random.default_rng(20010812)


def random_unit(n, dim=4, rng=RNG):
    x = rng.normal(size=(n, dim))
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def random_axes(n):
    return random_unit(n, 3)


unit_quaternions = (
    st.tuples(*[st.floats(-1.0, 1.0, allow_nan=False) for _ in range(4)])
    .map(np.array)
    .filter(lambda v: np.linalg.norm(v) > 0.1)
    .map(lambda v: v / np.linalg.norm(v))
)


def circle_residual(points):
    """(planarity, roundness) of 3D points: relative distance from the best plane and from the best circle in it."""
    c = points.mean(axis=0)
    _, s, vt = np.linalg.svd(points - c)
    planarity = s[2] / s[0]
    uv = (points - c) @ vt[:2].T
    # x² + y² + D x + E y + F = 0
    a = np.column_stack([uv, np.ones(len(uv))])
    sol, *_ = np.linalg.lstsq(a, -(uv**2).sum(axis=1), rcond=None)
    centre = -sol[:2] / 2
    radius = np.sqrt(centre @ centre - sol[2])
    roundness = np.max(np.abs(np.linalg.norm(uv - centre, axis=1) - radius)) / radius
    return planarity, roundness


def line_residual(points):
    """Largest distance of the points from their best line, relative to their spread."""
    c = points.mean(axis=0)
    _, s, _ = np.linalg.svd(points - c)
    return s[1] / s[0]


# ----------------------------------------------------------------------------------------------
# spherical projection trick


def test_ball_maps_rotation_to_sin_half_angle_times_axis():
    n = random_axes(50)
    theta = RNG.uniform(0, 2 * np.pi, 50)
    x, sign = P.ball(Q.from_axis_angle(n, theta))
    np.testing.assert_allclose(x, np.sin(theta / 2)[:, None] * n, atol=1e-15)
    np.testing.assert_array_equal(sign, np.where(theta <= np.pi, 1.0, -1.0))


def test_ball_identity_at_centre_and_half_turns_on_boundary_sphere():
    x, sign = P.ball(Q.identity())
    np.testing.assert_array_equal(x, [0, 0, 0])
    assert sign == 1.0
    half_turns = Q.from_axis_angle(random_axes(20), np.pi)
    x, _ = P.ball(half_turns)
    np.testing.assert_allclose(np.linalg.norm(x, axis=-1), 1.0, atol=1e-15)


def test_ball_sends_q_and_minus_q_to_antipodes_of_opposite_balls():
    q = random_unit(30)
    x, s = P.ball(q)
    xm, sm = P.ball(-q)
    np.testing.assert_allclose(xm, -x, atol=0)
    assert np.all(sm == -s)


def test_one_parameter_rotation_0_to_4pi_traces_the_diameter_through_both_balls():
    n = np.array([1.0, 2.0, 2.0]) / 3.0
    theta = np.linspace(0.0, 4 * np.pi, 801)  # pi at 200, 2 pi at 400, 3 pi at 600
    x, sign = P.ball(Q.from_axis_angle(n, theta))
    along = x @ n
    # stays on the line through the centre along n
    np.testing.assert_allclose(x - along[:, None] * n, 0.0, atol=1e-15)
    np.testing.assert_allclose(along, np.sin(theta / 2), atol=1e-15)
    # centre -> +n surface -> centre of the southern ball -> -n surface -> centre of the northern ball
    np.testing.assert_allclose(x[[0, 200, 400, 600, 800]], [0 * n, n, 0 * n, -n, 0 * n], atol=1e-14)
    assert sign[0] == 1 and sign[400] == -1 and sign[800] == 1
    assert np.all(np.diff(along[:201]) > 0) and np.all(np.diff(along[200:601]) < 0) and np.all(np.diff(along[600:]) > 0)
    assert np.all(sign[:200] == 1) and np.all(sign[201:600] == -1) and np.all(sign[601:] == 1)


def test_unball_closed_form_and_round_trip():
    x = np.array([[0.0, 0.0, 0.0], [0.6, 0.0, 0.8], [0.3, -0.4, 0.0]])
    expected = [[1, 0, 0, 0], [0, 0.6, 0, 0.8], [-np.sqrt(0.75), 0.3, -0.4, 0]]
    np.testing.assert_allclose(P.unball(x, [1, -1, -1]), expected, atol=1e-15)
    q = random_unit(200)
    q = q[np.abs(q[:, 0]) > 1e-3]
    np.testing.assert_allclose(P.unball(*P.ball(q)), q, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(unit_quaternions)
def test_ball_unball_round_trip_property(q):
    back = P.unball(*P.ball(q))
    # the chart is singular on the boundary sphere: q0 = sqrt(1 - |x|²) loses ~eps/|q0|
    np.testing.assert_allclose(back, q, atol=1e-12 + 1e-15 / max(abs(q[0]), 1e-300))
    x, s = P.ball(q)
    np.testing.assert_allclose(P.ball(P.unball(x, s))[0], x, atol=1e-15)


def test_circle_as_interval_and_sphere_as_two_discs():
    phi = RNG.uniform(-np.pi, np.pi, 100)
    p = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    x, s = P.circle_to_interval(p)
    np.testing.assert_allclose(x, np.cos(phi), atol=1e-15)
    np.testing.assert_array_equal(s, np.where(np.sin(phi) >= 0, 1.0, -1.0))
    np.testing.assert_allclose(P.interval_to_circle(x, s), p, atol=1e-7)  # ill-conditioned near y = 0
    good = np.abs(np.sin(phi)) > 1e-2
    np.testing.assert_allclose(P.interval_to_circle(x, s)[good], p[good], atol=1e-13)

    p3 = random_unit(100, 3)
    xy, s3 = P.sphere_to_discs(p3)
    np.testing.assert_allclose(xy, p3[:, :2], atol=1e-15)
    np.testing.assert_array_equal(s3, np.where(p3[:, 2] >= 0, 1.0, -1.0))
    assert np.all(np.linalg.norm(xy, axis=-1) <= 1 + 1e-15)
    good = np.abs(p3[:, 2]) > 1e-2
    np.testing.assert_allclose(P.discs_to_sphere(xy, s3)[good], p3[good], atol=1e-13)


# ----------------------------------------------------------------------------------------------
# stereographic


def test_stereographic_maps_rotation_to_tan_quarter_angle_times_axis():
    n = random_axes(50)
    theta = RNG.uniform(0, 2 * np.pi - 1e-3, 50)
    np.testing.assert_allclose(P.stereographic(Q.from_axis_angle(n, theta)), np.tan(theta / 4)[:, None] * n,
                               rtol=1e-12, atol=1e-15)
    # close to the pole -1: large but accurate
    near = Q.from_axis_angle(n[0], 2 * np.pi - 1e-6)
    np.testing.assert_allclose(P.stereographic(near), np.tan((2 * np.pi - 1e-6) / 4) * n[0], rtol=1e-8)
    assert np.linalg.norm(P.stereographic(near)) > 1e6


def test_stereographic_identity_half_turns_unit_sphere():
    np.testing.assert_array_equal(P.stereographic(Q.identity()), [0, 0, 0])
    x = P.stereographic(Q.from_axis_angle(random_axes(10), np.pi))
    np.testing.assert_allclose(np.linalg.norm(x, axis=-1), 1.0, atol=1e-15)


def test_stereographic_round_trip():
    q = random_unit(500)
    np.testing.assert_allclose(P.inverse_stereographic(P.stereographic(q)), q, atol=1e-12)
    x = RNG.normal(size=(500, 3)) * 5
    np.testing.assert_allclose(P.stereographic(P.inverse_stereographic(x)), x, rtol=1e-12, atol=1e-14)


@settings(max_examples=200, deadline=None)
@given(unit_quaternions)
@example(np.array([-1.0, 0.0, 0.0, 5.63832857e-162]))  # |q_vec|² is subnormal: found by hypothesis
def test_stereographic_round_trip_property(q):
    vlen = np.hypot.reduce(q[1:])  # not linalg.norm: its squares underflow
    if q[0] < 0 and vlen < 2.0 / np.finfo(float).max:  # q = -1 to float64: image beyond the largest float
        with pytest.raises(ValueError, match="projection centre"):
            P.stereographic(q)
        return
    x = P.stereographic(q)
    assert np.all(np.isfinite(x))
    np.testing.assert_allclose(P.inverse_stereographic(x), q, rtol=1e-12, atol=1e-12)
    if q[0] < -1 + 1e-6:  # near the centre: the image is huge; the tiny q_vec comes back to rounding
        np.testing.assert_allclose(np.hypot.reduce(x), (1 - q[0]) / vlen, rtol=1e-13)
        np.testing.assert_allclose(P.inverse_stereographic(x)[1:], q[1:], rtol=1e-12, atol=0)


def test_stereographic_far_from_the_origin_does_not_overflow():
    for vlen in (1e-3, 1e-100, 1e-160, 1e-200, 1e-300):
        q = np.array([-np.sqrt(1 - vlen**2), 0.0, vlen * 0.6, vlen * 0.8])
        x = P.stereographic(q)
        np.testing.assert_allclose(np.hypot.reduce(x), (1 - q[0]) / vlen, rtol=1e-14)
        np.testing.assert_allclose(P.inverse_stereographic(x), q, rtol=1e-14, atol=0)
    back = P.inverse_stereographic([[1e308, 1e308, 0.0], [-1e200, 0.0, 0.0]])
    np.testing.assert_allclose(back[:, 0], -1.0, rtol=0, atol=0)
    np.testing.assert_allclose(back[0, 1:], [np.sqrt(2) / 1.4142135623730951e308] * 2 + [0], rtol=1e-14)
    np.testing.assert_allclose(back[1, 1:], [-2e-200, 0, 0], rtol=1e-14)
    with pytest.raises(ValueError, match="projection centre"):
        P.stereographic([-1.0, 0.0, 0.0, 1e-320])


@settings(max_examples=100, deadline=None)
@given(st.tuples(*[st.floats(-100, 100, allow_nan=False) for _ in range(3)]))
def test_inverse_stereographic_round_trip_property(x):
    x = np.array(x)
    q = P.inverse_stereographic(x)
    np.testing.assert_allclose(np.linalg.norm(q), 1.0, atol=1e-15)
    np.testing.assert_allclose(P.stereographic(q), x, rtol=1e-12, atol=1e-13)


def _tangent_pair(q, rng):
    """Two random unit tangent vectors of S³ at q (orthogonal to q), not orthogonal to each other."""
    u = rng.normal(size=4)
    w = rng.normal(size=4)
    u -= (u @ q) * q
    w -= (w @ q) * q
    return u / np.linalg.norm(u), w / np.linalg.norm(w)


def _image_derivative(f, q, u, h=1e-5):
    """Derivative of f along the great circle cos(s) q + sin(s) u at s = 0 (central difference)."""
    return (f(np.cos(h) * q + np.sin(h) * u) - f(np.cos(-h) * q + np.sin(-h) * u)) / (2 * h)


def test_stereographic_is_conformal():
    rng = np.random.default_rng(4)
    for q in random_unit(40, rng=rng):
        if q[0] < -0.5:
            continue
        u, w = _tangent_pair(q, rng)
        du = _image_derivative(P.stereographic, q, u)
        dw = _image_derivative(P.stereographic, q, w)
        angle_s3 = np.arccos(u @ w)
        angle_r3 = np.arccos(du @ dw / np.linalg.norm(du) / np.linalg.norm(dw))
        assert abs(angle_s3 - angle_r3) < 1e-7
        # conformal: the same stretch 1/(1+q0) in every direction
        np.testing.assert_allclose(np.linalg.norm(du), 1 / (1 + q[0]), rtol=1e-8)
        np.testing.assert_allclose(np.linalg.norm(dw), 1 / (1 + q[0]), rtol=1e-8)


def test_gnomonic_is_not_conformal_so_the_check_can_fail():
    rng = np.random.default_rng(5)
    q = Q.normalize([0.6, 0.5, 0.4, 0.3])
    u, w = _tangent_pair(q, rng)
    du = _image_derivative(P.gnomonic, q, u)
    dw = _image_derivative(P.gnomonic, q, w)
    angle_r3 = np.arccos(du @ dw / np.linalg.norm(du) / np.linalg.norm(dw))
    assert abs(np.arccos(u @ w) - angle_r3) > 1e-3


def test_stereographic_maps_circles_to_circles():
    rng = np.random.default_rng(6)
    alpha = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    for _ in range(10):
        # a great circle and a small circle (S³ ∩ a 2-plane not through the origin)
        c, a, b = np.linalg.qr(rng.normal(size=(4, 3)))[0].T
        great = np.cos(alpha)[:, None] * a + np.sin(alpha)[:, None] * b
        small = 0.6 * c + 0.8 * great
        for circle in (great, small):
            if np.min(circle[:, 0]) < -0.9:
                continue
            planarity, roundness = circle_residual(P.stereographic(circle))
            assert planarity < 1e-12
            assert roundness < 1e-10
    # a great circle through -1 (and so through +1) becomes a line through the origin
    v = random_unit(1, 3, rng)[0]
    s = np.linspace(0.05, 2 * np.pi - 0.05, 40)
    through_pole = np.column_stack([np.cos(s), np.sin(s)[:, None] * v])
    through_pole = through_pole[through_pole[:, 0] > -0.999]
    x = P.stereographic(through_pole)
    assert line_residual(np.vstack([x, [[0, 0, 0]]])) < 1e-12


def test_circle_check_can_fail_for_a_non_circle():
    t = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    ellipse = np.column_stack([2 * np.cos(t), np.sin(t), 0 * t])
    assert circle_residual(ellipse)[1] > 0.1


# ----------------------------------------------------------------------------------------------
# gnomonic


def test_gnomonic_maps_rotation_to_tan_half_angle_times_axis_and_ignores_sign():
    n = random_axes(50)
    theta = RNG.uniform(-np.pi + 1e-3, np.pi - 1e-3, 50)
    q = Q.from_axis_angle(n, theta)
    np.testing.assert_allclose(P.gnomonic(q), np.tan(theta / 2)[:, None] * n, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(P.gnomonic(-q), P.gnomonic(q), rtol=1e-15)
    np.testing.assert_allclose(P.inverse_gnomonic(P.gnomonic(q)), q * np.sign(q[:, :1]), atol=1e-12)


def test_gnomonic_near_the_plane_at_infinity_does_not_overflow():
    for w in (1e-3, 1e-100, 1e-200, 1e-300):
        q = np.array([w, 0.6 * np.sqrt(1 - w * w), -0.8 * np.sqrt(1 - w * w), 0.0])
        x = P.gnomonic(q)
        np.testing.assert_allclose(np.hypot.reduce(x), np.sqrt(1 - w * w) / w, rtol=1e-14)
        np.testing.assert_allclose(P.inverse_gnomonic(x), q, rtol=1e-14, atol=0)
    np.testing.assert_allclose(P.inverse_gnomonic([3e307, 4e307, 0.0]), [2e-308, 0.6, 0.8, 0.0], rtol=1e-14)
    for w in (0.0, 1e-320):
        with pytest.raises(ValueError, match="plane at infinity"):
            P.gnomonic([w, 0.0, 0.0, 1.0])


def test_gnomonic_maps_great_circles_to_straight_lines():
    rng = np.random.default_rng(7)
    alpha = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    for _ in range(10):
        a, b = np.linalg.qr(rng.normal(size=(4, 2)))[0].T
        circle = np.cos(alpha)[:, None] * a + np.sin(alpha)[:, None] * b
        circle = circle[np.abs(circle[:, 0]) > 0.05]
        x = P.gnomonic(circle)
        # distance of every point from the line through two of them, relative to the scale
        p0, d = x[0], x[len(x) // 3] - x[0]
        d /= np.linalg.norm(d)
        off = (x - p0) - np.outer((x - p0) @ d, d)
        assert np.max(np.linalg.norm(off, axis=1)) / np.max(np.linalg.norm(x, axis=1)) < 1e-12
    # while stereographic images of the same great circles are round, not straight
    assert line_residual(P.stereographic(circle[circle[:, 0] > -0.9])) > 1e-3


# ----------------------------------------------------------------------------------------------
# log map and rotation vectors


def test_log_ball_closed_form_radius_and_hemispheres():
    n = random_axes(200)
    theta = RNG.uniform(0, 2 * np.pi - 1e-9, 200)
    q = Q.from_axis_angle(n, theta)
    x = P.log_ball(q)
    np.testing.assert_allclose(x, (theta / 2)[:, None] * n, atol=1e-9)
    r = np.linalg.norm(x, axis=-1)
    assert np.all(r <= np.pi)
    north = q[:, 0] >= 0
    assert north.any() and (~north).any()
    assert np.all(r[north] <= np.pi / 2 + 1e-15) and np.all(r[~north] > np.pi / 2)
    # close to -1: close to the boundary sphere of radius pi, in the direction of the axis
    near = Q.from_axis_angle(n[0], 2 * np.pi - 2e-6)
    np.testing.assert_allclose(P.log_ball(near), (np.pi - 1e-6) * n[0], atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(P.log_ball([-1.0, 0, 0, 0])), np.pi, atol=0)


def test_exp_log_round_trip():
    q = random_unit(500)
    np.testing.assert_allclose(P.exp_ball(P.log_ball(q)), q, atol=1e-12)
    np.testing.assert_allclose(Q.exp(P.log_ball(q)), q, atol=1e-12)


def test_rotation_vector_fills_ball_of_radius_pi_and_ignores_sign():
    n = random_axes(200)
    theta = RNG.uniform(0, 2 * np.pi, 200)
    q = Q.from_axis_angle(n, theta)
    rv = Q.to_rotvec(q)
    np.testing.assert_allclose(np.linalg.norm(rv, axis=-1), np.minimum(theta, 2 * np.pi - theta), atol=1e-12)
    expected = np.where((theta <= np.pi)[:, None], theta[:, None] * n, (theta - 2 * np.pi)[:, None] * n)
    np.testing.assert_allclose(rv, expected, atol=1e-12)
    np.testing.assert_allclose(Q.to_rotvec(-q), rv, atol=1e-12)
    np.testing.assert_allclose(Q.to_matrix(Q.from_rotvec(rv)), Q.to_matrix(q), atol=1e-12)


def test_rotation_vector_ball_glues_antipodal_boundary_points():
    n = random_axes(20)
    plus = Q.from_rotvec(np.pi * n)
    minus = Q.from_rotvec(-np.pi * n)
    np.testing.assert_allclose(minus, -plus, atol=1e-15)  # opposite quaternions ...
    np.testing.assert_allclose(Q.to_matrix(minus), Q.to_matrix(plus), atol=1e-15)  # ... the same rotation
    np.testing.assert_allclose(P.antipode_on_boundary(np.pi * n), -np.pi * n, atol=0)
    inner = 0.5 * np.pi * n
    np.testing.assert_array_equal(P.antipode_on_boundary(inner), inner)
    # a half turn lands on the boundary; its glued partner is the same rotation
    rv = Q.to_rotvec(Q.from_axis_angle(n, np.pi))
    np.testing.assert_allclose(np.linalg.norm(rv, axis=-1), np.pi, atol=1e-14)
    np.testing.assert_allclose(Q.to_matrix(Q.from_rotvec(P.antipode_on_boundary(rv))),
                               Q.to_matrix(Q.from_rotvec(rv)), atol=1e-14)
    # a rotation by slightly less than pi is not glued to its antipode
    rv_in = 0.99 * np.pi * n[0]
    assert not np.allclose(Q.to_matrix(Q.from_rotvec(-rv_in)), Q.to_matrix(Q.from_rotvec(rv_in)))


def test_projections_broadcast_over_stacks():
    q = random_unit(24).reshape(2, 3, 4, 4)
    x, s = P.ball(q)
    assert x.shape == (2, 3, 4, 3) and s.shape == (2, 3, 4)
    for f in (P.stereographic, P.gnomonic, P.log_ball, Q.to_rotvec):
        assert f(q).shape == (2, 3, 4, 3)
    assert P.unball(x, s).shape == (2, 3, 4, 4)
    assert P.inverse_stereographic(P.stereographic(q)).shape == (2, 3, 4, 4)


# ----------------------------------------------------------------------------------------------
# malformed input


def test_wrong_shapes_raise():
    for f in (P.ball, P.stereographic, P.gnomonic, P.log_ball):
        with pytest.raises(ValueError, match=r"shape \(\.\.\., 4\)"):
            f([1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3\)"):
        P.unball([0.1, 0.2])
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3\)"):
        P.inverse_stereographic(1.0)
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 2\)"):
        P.circle_to_interval([1.0, 0.0, 0.0])


def test_non_unit_and_non_finite_input_raise():
    with pytest.raises(ValueError, match="must be unit"):
        P.ball([[1.0, 0, 0, 0], [1.0, 1.0, 0, 0]])
    with pytest.raises(ValueError, match="must be unit"):
        P.stereographic([0.5, 0, 0, 0])
    with pytest.raises(ValueError, match="must be unit"):
        P.sphere_to_discs([0.0, 0.0, 2.0])
    with pytest.raises(ValueError, match="non-finite"):
        P.ball([np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="non-finite"):
        P.inverse_stereographic([np.inf, 0, 0])
    # tiny drift is accepted and renormalized
    np.testing.assert_allclose(P.ball([1 + 1e-10, 0, 0, 0])[0], 0.0)


def test_points_outside_the_charts_raise():
    with pytest.raises(ValueError, match="outside the unit ball"):
        P.unball([0.8, 0.8, 0.0])
    with pytest.raises(ValueError, match="outside the unit ball"):
        P.interval_to_circle(1.5)
    with pytest.raises(ValueError, match="sign must be"):
        P.unball([0.1, 0.0, 0.0], sign=0.5)
    with pytest.raises(ValueError, match="projection centre"):
        P.stereographic([[1.0, 0, 0, 0], [-1.0, 0, 0, 0]])
    with pytest.raises(ValueError, match="plane at infinity"):
        P.gnomonic([0.0, 0.0, 1.0, 0.0])
    with pytest.raises(ValueError, match="outside the log ball"):
        P.exp_ball([4.0, 0, 0])
    with pytest.raises(ValueError, match="longer than pi"):
        P.antipode_on_boundary([0, 0, 3.5])
