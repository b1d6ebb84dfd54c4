"""The Hopf fibration, its fibres and the Gauss linking number (docs/design.md §4, Part II)."""

import numpy as np
import pytest

from pipeline.algebra import hopf as H
from pipeline.algebra import projections as P
from pipeline.algebra import quaternion as Q

RNG = np.random.default_rng(1931)


def random_unit(n, dim, rng=RNG):
    x = rng.normal(size=(n, dim))
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def gauss_midpoint(a, b):
    """Independent check: the Gauss double integral by the midpoint rule over both closed polylines."""
    da, db = np.roll(a, -1, 0) - a, np.roll(b, -1, 0) - b
    ma, mb = a + da / 2, b + db / 2
    r = ma[:, None] - mb[None]
    integrand = np.einsum("ijk,ijk->ij", r, np.cross(da[:, None], db[None])) / np.linalg.norm(r, axis=-1) ** 3
    return integrand.sum() / (4 * np.pi)


def circle(centre, e1, e2, radius=1.0, n=200):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.asarray(centre) + radius * (np.cos(t)[:, None] * np.asarray(e1) + np.sin(t)[:, None] * np.asarray(e2))


# ----------------------------------------------------------------------------------------------
# Hopf map and fibres


def test_hopf_is_the_first_frame_column():
    q = random_unit(100, 4)
    np.testing.assert_allclose(H.hopf(q), Q.to_matrix(q)[..., :, 0], atol=1e-15)
    np.testing.assert_allclose(H.hopf(-q), H.hopf(q), atol=0)
    np.testing.assert_allclose(H.hopf(Q.identity()), [1, 0, 0], atol=0)
    np.testing.assert_allclose(np.linalg.norm(H.hopf(q), axis=-1), 1.0, atol=1e-15)


# base points including the section's awkward spots: -x̂ exactly and nearly, and x̂
SPECIAL = np.array([[-1.0, 0, 0], [-1.0, 1e-9, 0.0], [-1.0, 0.0, -1e-12], [1.0, 0, 0], [0, 1.0, 0], [0.3, -0.4, 0.5]])


def test_section_lies_over_its_point():
    p = np.vstack([SPECIAL, random_unit(200, 3)])
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    qp = H.section(p)
    np.testing.assert_allclose(np.linalg.norm(qp, axis=-1), 1.0, atol=1e-15)
    np.testing.assert_allclose(H.hopf(qp), p, atol=1e-12)
    np.testing.assert_array_equal(H.section([-1.0, 0, 0]), [0, 0, 0, 1])
    # minimal rotation: the rotation axis is perpendicular to both x̂ and p, the angle is their angle
    axis, angle = Q.to_axis_angle(H.section([0.0, 0.0, 2.0]))
    np.testing.assert_allclose(axis, [0, -1, 0], atol=1e-15)
    np.testing.assert_allclose(angle, np.pi / 2, atol=1e-15)


def test_hopf_is_constant_along_each_fibre():
    p = np.vstack([SPECIAL, random_unit(50, 3)])
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    f = H.fibre(p, 64)
    assert f.shape == (len(p), 64, 4)
    np.testing.assert_allclose(H.hopf(f), np.broadcast_to(p[:, None], (len(p), 64, 3)), atol=1e-12)


def test_fibre_is_a_great_circle_of_unit_quaternions():
    for p in np.vstack([SPECIAL, random_unit(10, 3)]):
        f = H.fibre(p, 64)
        np.testing.assert_allclose(np.linalg.norm(f, axis=-1), 1.0, atol=1e-15)
        s = np.linalg.svd(f, compute_uv=False)  # points of a 2-plane through the origin of R⁴: rank 2
        assert s[2] / s[0] < 1e-12
        np.testing.assert_allclose(s[:2], np.sqrt(32), rtol=1e-12)  # an evenly sampled circle of radius 1
        # evenly spaced along the circle by half the spin angle step, and closed after 4 pi
        steps = 2 * np.arctan2(np.linalg.norm(np.diff(f, axis=0), axis=1), np.linalg.norm(f[1:] + f[:-1], axis=1))
        np.testing.assert_allclose(steps, 2 * np.pi / 64, atol=1e-12)
    closed = H.fibre([0, 0, 1.0], 9, endpoint=True)
    np.testing.assert_allclose(closed[-1], closed[0], atol=1e-15)


def test_fibre_contains_every_frame_with_that_tangent():
    q = random_unit(200, 4)
    p = H.hopf(q)
    # q_p⁻¹ q is a rotation about x̂ ...
    r = Q.multiply(Q.conjugate(H.section(p)), q)
    np.testing.assert_allclose(r[:, 2:], 0.0, atol=1e-12)
    # ... so q is the fibre point at the spin angle read off from it
    alpha = 2 * np.arctan2(r[:, 1], r[:, 0])
    n = np.arange(len(q))
    on_fibre = H.fibre(p, alpha)[n, n]  # (200, 200, 4): every base point with every angle; take the pairs
    np.testing.assert_allclose(on_fibre, q, atol=1e-12)


def test_fibre_is_the_set_of_all_frames_with_tangent_p():
    """Every frame spun about its tangent p stays over p, and frames over other points are not on the fibre."""
    p = np.array([0.2, -0.6, 0.3])
    p /= np.linalg.norm(p)
    f = H.fibre(p, 16)
    np.testing.assert_allclose(Q.to_matrix(f)[..., :, 0], np.broadcast_to(p, (16, 3)), atol=1e-12)
    basis = np.linalg.svd(f)[2][:2]  # orthonormal basis of the fibre's 2-plane
    other = H.fibre([0.2, -0.6, 0.31], 5)
    residual = other - (other @ basis.T) @ basis
    assert np.min(np.linalg.norm(residual, axis=1)) > 1e-3


def test_fibre_angles_array_shape():
    f = H.fibre(random_unit(3, 3), np.zeros((2, 5)))
    assert f.shape == (3, 2, 5, 4)


# ----------------------------------------------------------------------------------------------
# linking numbers


def test_linking_number_matches_gauss_integral_for_a_hopf_link():
    a = circle([0, 0, 0], [1, 0, 0], [0, 1, 0])
    b = circle([1, 0, 0], [1, 0, 0], [0, 0, 1])
    lk = H.linking_number(a, b)
    assert abs(abs(lk) - 1) < 1e-10
    assert abs(lk - gauss_midpoint(a, b)) < 1e-3  # the same sign convention as the Gauss integral
    assert abs(H.linking_number(a[::-1], b) + lk) < 1e-10  # orientation reversal flips the sign
    assert abs(H.linking_number(b, a) - lk) < 1e-10  # symmetric
    # exact for polygons: coarse sampling gives the same integer
    coarse = H.linking_number(circle([0, 0, 0], [1, 0, 0], [0, 1, 0], n=5),
                              circle([1, 0, 0], [1, 0, 0], [0, 0, 1], n=7))
    assert abs(coarse - lk) < 1e-10
    # an explicit closing vertex is accepted
    assert abs(H.linking_number(np.vstack([a, a[:1]]), b) - lk) < 1e-10


def test_linking_number_of_torus_link_and_unlinked_circles():
    t = np.linspace(0, 2 * np.pi, 300, endpoint=False)

    def torus_curve(shift):
        phi, theta = t, 2 * t + shift  # winds once around and twice through the hole: the (2,4) torus link
        rho = 2 + np.cos(theta)
        return np.column_stack([rho * np.cos(phi), rho * np.sin(phi), np.sin(theta)])

    a, b = torus_curve(0.0), torus_curve(np.pi)
    lk = H.linking_number(a, b)
    assert abs(abs(lk) - 2) < 1e-9
    assert abs(lk - gauss_midpoint(a, b)) < 1e-2
    far = circle([10, 10, 10], [1, 0, 0], [0, 1, 0], radius=0.1, n=50)
    assert abs(H.linking_number(a, far)) < 1e-9
    side_by_side = circle([3, 0, 0], [1, 0, 0], [0, 1, 0])
    assert abs(H.linking_number(circle([0, 0, 0], [1, 0, 0], [0, 1, 0]), side_by_side)) < 1e-10


def test_two_fibres_link_once_after_stereographic_projection():
    rng = np.random.default_rng(8)
    signs = []
    for _ in range(6):
        p1, p2 = random_unit(2, 3, rng)
        if max(p1[0], p2[0]) > 0.9:  # fibres near the one through -1 are huge: skip
            continue
        lk = H.linking_number(P.stereographic(H.fibre(p1, 200)), P.stereographic(H.fibre(p2, 200)))
        assert abs(abs(lk) - 1) < 1e-3
        signs.append(np.sign(lk))
    assert len(signs) >= 3 and len(set(signs)) == 1  # the Hopf fibration links every pair the same way


def test_a_fibre_and_a_far_small_circle_do_not_link():
    f = P.stereographic(H.fibre([0.0, 0.6, 0.8], 200))
    far = circle([5.0, -3.0, 2.0], [0, 1, 0], [0, 0, 1], radius=0.2, n=40)
    assert abs(H.linking_number(f, far)) < 1e-3


# ----------------------------------------------------------------------------------------------
# torus of fibres


@pytest.mark.parametrize("latitude", [-1.0, 0.0, 0.4, 1.2])
def test_fibres_over_a_latitude_fill_a_round_torus(latitude):
    pts = H.torus_of_fibres(latitude, n_fibres=8, samples=100)
    assert pts.shape == (8, 100, 3)
    # back on S³ the points lie over the latitude circle
    back = H.hopf(P.inverse_stereographic(pts))
    np.testing.assert_allclose(back[..., 0], np.sin(latitude), atol=1e-12)
    # closed form: q0² + q1² = a², q2² + q3² = b² is a torus of revolution about the x-axis with
    # centre-line radius 1/b and tube radius a/b
    a, b = np.sqrt((1 + np.sin(latitude)) / 2), np.sqrt((1 - np.sin(latitude)) / 2)
    rho = np.hypot(pts[..., 1], pts[..., 2])
    np.testing.assert_allclose((rho - 1 / b) ** 2 + pts[..., 0] ** 2, (a / b) ** 2, rtol=1e-12, atol=1e-14)


def test_fibres_of_a_torus_link_pairwise_once():
    pts = H.torus_of_fibres(0.0, n_fibres=5, samples=150)
    lks = [H.linking_number(pts[i], pts[j]) for i in range(5) for j in range(i + 1, 5)]
    np.testing.assert_allclose(np.abs(lks), 1.0, atol=1e-3)
    assert len(set(np.sign(lks))) == 1


def test_latitude_circle_points():
    p = H.latitude_circle(0.5, 12)
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), 1.0, atol=1e-15)
    np.testing.assert_allclose(p[:, 0], np.sin(0.5), atol=0)


# ----------------------------------------------------------------------------------------------
# malformed input


def test_bad_input_raises():
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 4\)"):
        H.hopf([1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="must be unit"):
        H.hopf([2.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="p = 0"):
        H.fibre([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="p = 0"):
        H.section([[1.0, 0, 0], [0.0, 0, 0]])
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3\)"):
        H.fibre([1.0, 0.0])
    with pytest.raises(ValueError, match=">= 1"):
        H.fibre([1.0, 0, 0], 0)
    with pytest.raises(ValueError, match="non-finite"):
        H.fibre([1.0, 0, 0], [0.0, np.nan])
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        H.linking_number(np.zeros((10, 2)), np.zeros((10, 3)))
    with pytest.raises(ValueError, match="at least 3"):
        H.linking_number([[0, 0, 0], [1, 0, 0]], circle([0, 0, 0], [1, 0, 0], [0, 1, 0]))
    with pytest.raises(ValueError, match="non-finite"):
        H.linking_number(np.full((4, 3), np.inf), circle([0, 0, 0], [1, 0, 0], [0, 1, 0]))
    with pytest.raises(ValueError, match="stereographic pole"):
        H.torus_of_fibres(np.pi / 2, 4, 10)
    with pytest.raises(ValueError, match="latitude must lie"):
        H.torus_of_fibres(-2.0, 4, 10)
    with pytest.raises(ValueError, match="samples"):
        H.torus_of_fibres(0.0, 4, 0)
    with pytest.raises(ValueError, match="positive int"):
        H.latitude_circle(0.0, 2.5)
