"""Interpolation on S³: slerp chains, squad, spherical Bézier, Kim-Kim-Shin, lerp+normalize (docs/design.md §4)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.algebra import quaternion as Q
from pipeline.algebra import splines as S


def make_keys(k=6, seed=3, lo=0.6, hi=1.4):
    """Keys q_{i+1} = r_i q_i with rotations r_i by angles in [lo, hi] about random axes (sign-continuous)."""
    rng = np.random.default_rng(seed)
    axes = rng.normal(size=(k - 1, 3))
    r = Q.from_axis_angle(axes, rng.uniform(lo, hi, k - 1))
    keys = [Q.normalize(rng.normal(size=4))]
    for ri in r:
        keys.append(Q.multiply(ri, keys[-1]))
    return Q.make_continuous(np.array(keys))


KEYS = make_keys()
INTERPOLATING = [S.piecewise_slerp, S.squad, S.bezier_spline, S.lerp_normalize]
ALL = INTERPOLATING + [S.kim_kim_shin]


def arc_angle(a, b):
    """Angle between unit quaternions along S³, accurate for every angle."""
    return 2 * np.arctan2(np.linalg.norm(a - b, axis=-1), np.linalg.norm(a + b, axis=-1))


def one_sided_first(q, i, h):
    """Second-order one-sided first derivatives (left, right) of the samples q at index i."""
    right = (-3 * q[i] + 4 * q[i + 1] - q[i + 2]) / (2 * h)
    left = (3 * q[i] - 4 * q[i - 1] + q[i - 2]) / (2 * h)
    return left, right


def one_sided_second(q, i, h):
    """Second-order one-sided second derivatives (left, right) at index i."""
    right = (2 * q[i] - 5 * q[i + 1] + 4 * q[i + 2] - q[i + 3]) / h**2
    left = (2 * q[i] - 5 * q[i - 1] + 4 * q[i - 2] - q[i - 3]) / h**2
    return left, right


def jump(scheme, s, order):
    """Largest mismatch of the one-sided derivatives of `order` at the interior keys."""
    r = scheme(KEYS, s)
    f = one_sided_first if order == 1 else one_sided_second
    return max(np.max(np.abs(np.subtract(*f(r.q, i, 1.0 / s)))) for i in r.key_index[1:-1])


# ----------------------------------------------------------------------------------------------
# common contract


@pytest.mark.parametrize("scheme", ALL)
def test_uniform_return_shapes_unit_and_sign_continuous(scheme):
    r = scheme(KEYS, 10)
    k = len(KEYS)
    assert r.q.shape == ((k - 1) * 10 + 1, 4)
    np.testing.assert_allclose(r.t, np.arange(len(r.q)) / 10, atol=1e-15)
    np.testing.assert_array_equal(r.key_index, np.arange(k) * 10)
    np.testing.assert_allclose(r.t[r.key_index], np.arange(k), atol=0)
    np.testing.assert_allclose(np.linalg.norm(r.q, axis=1), 1.0, atol=1e-14)
    assert np.all(np.einsum("ij,ij->i", r.q[1:], r.q[:-1]) > 0)


@pytest.mark.parametrize("scheme", INTERPOLATING)
def test_interpolating_schemes_pass_through_their_keys(scheme):
    r = scheme(KEYS, 16)
    np.testing.assert_allclose(r.q[r.key_index], KEYS, atol=1e-12)


@pytest.mark.parametrize("scheme", ALL)
def test_keys_are_made_sign_continuous_first(scheme):
    flipped = KEYS * np.array([1, -1, -1, 1, -1, 1])[:, None]
    np.testing.assert_allclose(scheme(flipped, 8).q, scheme(KEYS, 8).q, atol=1e-15)


@settings(max_examples=50, deadline=None)
@given(st.integers(2, 7), st.integers(0, 10_000), st.integers(1, 9))
def test_interpolation_property_for_random_keys(k, seed, s):
    keys = make_keys(k, seed, lo=0.05, hi=2.0)
    for scheme in (S.piecewise_slerp, S.squad, S.bezier_spline):
        r = scheme(keys, s)
        np.testing.assert_allclose(r.q[r.key_index], keys, atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(r.q, axis=1), 1.0, atol=1e-13)
    r = S.kim_kim_shin(keys, s)
    np.testing.assert_allclose(r.q[[0, -1]], keys[[0, -1]], atol=1e-12)


# ----------------------------------------------------------------------------------------------
# slerp chains


def test_slerp_segments_have_equal_angular_steps():
    s = 25
    r = S.piecewise_slerp(KEYS, s)
    steps = arc_angle(r.q[1:], r.q[:-1]).reshape(len(KEYS) - 1, s)
    omega = arc_angle(KEYS[1:], KEYS[:-1])
    np.testing.assert_allclose(steps, np.broadcast_to(omega[:, None] / s, steps.shape), atol=1e-12)


def test_projected_slerp_arc_is_an_ellipse_arc_centred_at_the_origin():
    r = S.piecewise_slerp(KEYS[:2], 64)
    v = r.q[:, 1:]  # vector parts
    # in the plane through the origin spanned by the two keys' vector parts
    for i, j, m in [(0, 20, 64), (5, 17, 64), (10, 33, 50)]:
        assert abs(np.linalg.det(np.stack([v[i], v[j], v[m]]))) < 1e-15
    # (the determinant test can fail: three points of a Bézier curve through the same keys are not coplanar)
    w = S.bezier_slerp(np.stack([KEYS[0], KEYS[2], KEYS[1]]), np.array([0.0, 0.3, 0.8]))[:, 1:]
    assert abs(np.linalg.det(w)) > 1e-4
    e1 = v[0] / np.linalg.norm(v[0])
    e2 = v[-1] - (v[-1] @ e1) * e1
    e2 /= np.linalg.norm(e2)
    xy = np.column_stack([v @ e1, v @ e2])
    np.testing.assert_allclose(xy @ np.stack([e1, e2]), v, atol=1e-15)
    # general conic A x² + B xy + C y² + D x + E y = 1: no linear terms (centred) and elliptic
    x, y = xy.T
    design = np.column_stack([x * x, x * y, y * y, x, y])
    (a, b, c, d, e), *_ = np.linalg.lstsq(design, np.ones_like(x), rcond=None)
    assert np.max(np.abs(design @ [a, b, c, d, e] - 1)) < 1e-9
    assert abs(d) < 1e-8 and abs(e) < 1e-8
    assert b * b - 4 * a * c < 0


def test_lerp_normalize_has_non_constant_speed_while_slerp_is_constant():
    wide = np.array([Q.identity(), Q.from_axis_angle([0, 1, 1], 2.8)])  # 1.4 rad apart on S³
    lerp = S.lerp_normalize(wide, 40)
    slerp = S.piecewise_slerp(wide, 40)
    speed_lerp = arc_angle(lerp.q[1:], lerp.q[:-1])
    speed_slerp = arc_angle(slerp.q[1:], slerp.q[:-1])
    assert speed_lerp.max() / speed_lerp.min() > 1.01
    assert speed_slerp.max() / speed_slerp.min() < 1 + 1e-9
    # the same path: every lerp sample is on the great circle of the keys
    basis = np.linalg.svd(wide)[2][:2]
    np.testing.assert_allclose(lerp.q - (lerp.q @ basis.T) @ basis, 0.0, atol=1e-15)


# ----------------------------------------------------------------------------------------------
# squad


def test_squad_tangents_closed_form_for_coaxial_keys():
    n = np.array([0.0, 0.6, 0.8])
    theta = np.array([0.0, 0.5, 1.5, 1.9])
    keys = Q.from_axis_angle(n, theta)
    s = S.squad_tangents(keys)
    d_plus, d_minus = theta[2:] - theta[1:-1], theta[1:-1] - theta[:-2]
    np.testing.assert_allclose(s[1:-1], Q.from_axis_angle(n, theta[1:-1] - (d_plus - d_minus) / 4), atol=1e-15)
    np.testing.assert_array_equal(s[[0, -1]], keys[[0, -1]])


def test_squad_of_evenly_spaced_coaxial_keys_is_slerp():
    keys = Q.from_axis_angle([1.0, 2.0, 0.5], 0.7 * np.arange(5))
    np.testing.assert_allclose(S.squad(keys, 12).q, S.piecewise_slerp(keys, 12).q, atol=1e-14)


def test_squad_segment_ends_and_broadcast():
    s = S.squad_tangents(KEYS)
    t = np.linspace(0, 1, 7)
    seg = S.squad_segment(KEYS[1], KEYS[2], s[1], s[2], t)
    assert seg.shape == (7, 4)
    np.testing.assert_array_equal(seg[0], KEYS[1])
    np.testing.assert_allclose(seg[-1], KEYS[2], atol=1e-15)


def test_squad_is_c1_at_the_keys_and_piecewise_slerp_is_not():
    coarse, fine = jump(S.squad, 100, 1), jump(S.squad, 1000, 1)
    assert fine < 1e-4
    assert fine < coarse / 20  # second-order differences: the mismatch is discretization error
    assert jump(S.piecewise_slerp, 1000, 1) > 0.05


def test_squad_is_not_c2_so_the_c2_check_can_fail():
    assert jump(S.squad, 400, 2) > 0.05


# ----------------------------------------------------------------------------------------------
# Bézier / De Casteljau with slerp


def test_bezier_slerp_two_points_is_slerp_and_ends_are_exact():
    t = np.linspace(0, 1, 11)
    np.testing.assert_allclose(S.bezier_slerp(KEYS[:2], t), Q.slerp(KEYS[0], KEYS[1], t), atol=1e-15)
    q = S.bezier_slerp(KEYS[:4], t)
    np.testing.assert_array_equal(q[0], KEYS[0])
    np.testing.assert_allclose(q[-1], KEYS[3], atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-15)


def test_de_casteljau_with_slerp_is_symmetric_under_reversal():
    t = np.linspace(0, 1, 33)
    for ctrl in (KEYS[:4], KEYS[1:6], KEYS[:3]):
        np.testing.assert_allclose(S.bezier_slerp(ctrl[::-1], t), S.bezier_slerp(ctrl, 1 - t), atol=1e-12)


def test_bezier_slerp_initial_velocity_is_degree_times_arc_to_second_point():
    ctrl = KEYS[:4]
    h = 1e-4
    q = S.bezier_slerp(ctrl, np.array([0, h, 2 * h]))
    velocity = (-3 * q[0] + 4 * q[1] - q[2]) / (2 * h)
    lg = Q.log(Q.multiply(Q.conjugate(ctrl[0]), ctrl[1]))
    expected = 3 * Q.multiply(ctrl[0], np.concatenate([[0.0], lg]))  # d/dt q0 exp(t L) = q0 L
    np.testing.assert_allclose(velocity, expected, atol=1e-6)


def test_bezier_slerp_broadcasts_stacks_of_polygons():
    ctrl = np.stack([KEYS[:4], KEYS[2:6]])
    q = S.bezier_slerp(ctrl, np.array([0.25, 0.75]))
    np.testing.assert_allclose(q[1], S.bezier_slerp(KEYS[2:6], 0.75), atol=1e-15)
    assert S.bezier_slerp(KEYS[:4], np.zeros((2, 3))).shape == (2, 3, 4)


def test_bezier_controls_are_c1_arranged():
    ctrl = S.bezier_controls(KEYS)
    assert ctrl.shape == (len(KEYS) - 1, 4, 4)
    # b_i -> q_i -> a_i: one great circle with equal steps at every interior key
    b, q, a = ctrl[:-1, 2], ctrl[1:, 0], ctrl[1:, 1]
    np.testing.assert_allclose(arc_angle(b, q), arc_angle(q, a), atol=1e-12)
    for triple in np.stack([b, q, a], axis=1):  # the three points span a 2-plane through the origin of R⁴
        sv = np.linalg.svd(triple, compute_uv=False)
        assert sv[2] / sv[0] < 1e-12
    np.testing.assert_allclose(ctrl[0, 1], Q.slerp(KEYS[0], KEYS[1], 1 / 3), atol=1e-15)


def test_bezier_spline_is_c1_at_the_keys():
    coarse, fine = jump(S.bezier_spline, 100, 1), jump(S.bezier_spline, 1000, 1)
    assert fine < 1e-4
    assert fine < coarse / 20


# ----------------------------------------------------------------------------------------------
# Kim-Kim-Shin


def test_kim_kim_shin_coaxial_keys_reduce_to_the_scalar_cubic_b_spline():
    n = np.array([2.0, -1.0, 2.0]) / 3
    theta = np.array([0.0, 0.4, 1.5, 1.7, 2.5])
    s = 10
    r = S.kim_kim_shin(Q.from_axis_angle(n, theta), s)
    ext = np.concatenate([[2 * theta[0] - theta[1]], theta, [2 * theta[-1] - theta[-2]]])  # reflected phantoms
    seg = np.minimum(np.arange(len(r.q)) // s, len(theta) - 2)
    u = r.t - seg
    basis = np.stack([(1 - u) ** 3, 3 * u**3 - 6 * u**2 + 4, -3 * u**3 + 3 * u**2 + 3 * u + 1, u**3]) / 6
    angle = np.einsum("jm,mj->m", basis, np.stack([ext[seg + j] for j in range(4)], axis=1))
    np.testing.assert_allclose(r.q, Q.from_axis_angle(n, angle), atol=1e-14)


def test_kim_kim_shin_passes_end_keys_but_approximates_the_interior_ones():
    r = S.kim_kim_shin(KEYS, 16)
    np.testing.assert_allclose(r.q[[0, -1]], KEYS[[0, -1]], atol=1e-12)
    assert np.all(arc_angle(r.q[r.key_index[1:-1]], KEYS[1:-1]) > 1e-3)
    np.testing.assert_allclose(np.linalg.norm(r.q, axis=1), 1.0, atol=1e-14)


def test_kim_kim_shin_is_c2_at_the_joins():
    coarse, fine = jump(S.kim_kim_shin, 100, 2), jump(S.kim_kim_shin, 400, 2)
    assert fine < 1e-3
    assert fine < coarse / 8
    assert jump(S.kim_kim_shin, 1000, 1) < 1e-5


# ----------------------------------------------------------------------------------------------
# malformed input


@pytest.mark.parametrize("scheme", ALL)
def test_bad_keys_raise(scheme):
    with pytest.raises(ValueError, match=r"shape \(k, 4\)"):
        scheme(np.zeros((3, 3)), 4)
    with pytest.raises(ValueError, match=r"shape \(k, 4\)"):
        scheme(KEYS[0], 4)
    with pytest.raises(ValueError, match="at least 2 keys"):
        scheme(KEYS[:1], 4)
    with pytest.raises(ValueError, match="must be unit"):
        scheme(2 * KEYS, 4)
    with pytest.raises(ValueError, match="non-finite"):
        scheme(np.where(np.eye(6, 4, dtype=bool), np.nan, KEYS), 4)
    for bad in (0, 2.5, True):
        with pytest.raises(ValueError, match="samples_per_segment"):
            scheme(KEYS, bad)


def test_bad_bezier_and_squad_input_raises():
    with pytest.raises(ValueError, match="at least 2 points"):
        S.bezier_slerp(KEYS[:1], 0.5)
    with pytest.raises(ValueError, match="shape"):
        S.bezier_slerp(KEYS[0], 0.5)
    with pytest.raises(ValueError, match="must be unit"):
        S.bezier_slerp(KEYS[:3] * 1.1, 0.5)
    with pytest.raises(ValueError, match="non-finite"):
        S.bezier_slerp(KEYS[:3], np.nan)
    with pytest.raises(ValueError, match="must be unit"):
        S.squad_segment(KEYS[0], 2 * KEYS[1], KEYS[0], KEYS[1], 0.5)
