"""pipeline.algebra.frames: tangents and discrete parallel transport (double reflection)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.algebra.frames import (
    closing_twist,
    discrete_parallel_transport,
    perpendicular,
    tangents,
    twist_frames,
)


def helix_frenet(t, a, b):
    """Closed-form Frenet frame, curvature and torsion of (a cos t, a sin t, b t)."""
    c = np.hypot(a, b)
    T = np.stack([-a * np.sin(t), a * np.cos(t), np.full_like(t, b)], axis=1) / c
    N = np.stack([-np.cos(t), -np.sin(t), np.zeros_like(t)], axis=1)
    return T, N, np.cross(T, N), a / c**2, b / c**2, c


def angle_in(v, n, b):
    """Unwrapped angle of rows of v in the bases (n, b)."""
    return np.unwrap(np.arctan2(np.sum(v * b, axis=1), np.sum(v * n, axis=1)))


def assert_frames(frames):
    gram = np.einsum("nki,nkj->nij", frames, frames)
    np.testing.assert_allclose(gram, np.broadcast_to(np.eye(3), gram.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(frames), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.cross(frames[:, :, 0], frames[:, :, 1]), frames[:, :, 2], atol=1e-12)


# --- tangents -------------------------------------------------------------------


def test_tangents_central_and_one_sided():
    p = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 2]])
    t = tangents(p)
    np.testing.assert_allclose(t[0], [1, 0, 0])
    np.testing.assert_allclose(t[1], np.array([1, 1, 0]) / np.sqrt(2))
    np.testing.assert_allclose(t[2], np.array([0, 1, 2]) / np.sqrt(5))
    np.testing.assert_allclose(t[3], [0, 0, 1])


def test_tangents_wrap_when_closed():
    p = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    t = tangents(p, closed=True)
    np.testing.assert_allclose(t[0], np.array([1, -1, 0]) / np.sqrt(2))
    np.testing.assert_allclose(t[3], np.array([-1, -1, 0]) / np.sqrt(2))


def test_tangents_of_helix_converge_to_closed_form(make_helix):
    p = make_helix(400, 1.0, 0.4)
    t = np.linspace(0, 4 * np.pi, 400)
    T = helix_frenet(t, 1.0, 0.4)[0]
    err = np.linalg.norm(tangents(p) - T, axis=1)
    assert err[1:-1].max() < 1e-3  # central differences: O(h^2)
    assert err[[0, -1]].max() < 0.05  # one-sided: O(h)


# --- frames ------------------------------------------------------------------------


def test_frames_orthonormal_right_handed_and_tangent(make_helix):
    p = make_helix()
    f = discrete_parallel_transport(p)
    assert f.shape == (len(p), 3, 3)
    assert_frames(f)
    np.testing.assert_allclose(f[:, :, 0], tangents(p), atol=1e-12)


@settings(max_examples=25, deadline=None)
@given(
    coeffs=st.lists(st.floats(-1.0, 1.0), min_size=18, max_size=18),
    closed=st.booleans(),
)
def test_frames_orthonormal_on_random_smooth_curves(coeffs, closed):
    c = np.asarray(coeffs).reshape(3, 3, 2)
    u = np.linspace(0, 2 * np.pi, 150, endpoint=not closed)
    k = np.arange(1, 4)[:, None]
    p = np.stack([(c[i, :, :1] * np.cos(k * u) + c[i, :, 1:] * np.sin(k * u)).sum(0) for i in range(3)], axis=1)
    p += np.stack([3 * np.cos(u), 3 * np.sin(u), np.zeros_like(u)], axis=1)  # never stalls
    f = discrete_parallel_transport(p, closed=closed)
    assert_frames(f)
    np.testing.assert_allclose(f[:, :, 0], tangents(p, closed), atol=1e-12)


def test_initial_normal_is_projected_and_used(make_helix):
    p = make_helix()
    t0 = tangents(p)[0]
    f = discrete_parallel_transport(p, initial_normal=[0.3, 0.2, 5.0])
    want = np.array([0.3, 0.2, 5.0]) - (np.array([0.3, 0.2, 5.0]) @ t0) * t0
    np.testing.assert_allclose(f[0, :, 1], want / np.linalg.norm(want), atol=1e-12)
    default = discrete_parallel_transport(p)
    np.testing.assert_allclose(default[0, :, 1], perpendicular(t0), atol=1e-12)


def test_rotation_minimizing_second_order(make_helix):
    """N turns with no component about T: N_{i+1}·B_i = O(h^2), unlike a twisting frame."""
    a, b = 1.0, 0.4
    coarse, fine = (discrete_parallel_transport(make_helix(n, a, b)) for n in (200, 400))

    def leak(f):
        return np.abs(np.sum(f[1:, :, 1] * f[:-1, :, 2], axis=1)).max()

    ratio = leak(coarse) / leak(fine)
    assert 3.5 < ratio < 4.5  # halving h quarters it
    # The Frenet frame of the helix twists at rate tau: its leak is ~ tau h, first order.
    t = np.linspace(0, 4 * np.pi, 400)
    T, N, B, kappa, tau, c = helix_frenet(t, a, b)
    h = c * (t[1] - t[0])
    frenet_leak = np.abs(np.sum(N[1:] * B[:-1], axis=1)).max()
    assert frenet_leak == pytest.approx(tau * h, rel=0.01)
    # Taylor: N_{i+1}·B_i = h^2/2 N''·B = -h^2/2 k1 k2, so at most (κ h)^2 / 2.
    assert leak(fine) <= 1.01 * (kappa * h) ** 2 / 2
    assert leak(fine) < 0.05 * frenet_leak


def test_planar_curve_keeps_binormal_constant():
    u = np.linspace(0, 2 * np.pi, 300)
    e1 = np.array([1.0, 2.0, 0.5]) / np.linalg.norm([1.0, 2.0, 0.5])
    normal = perpendicular(e1)
    e2 = np.cross(normal, e1)
    # A wavy planar curve with inflections (the Frenet frame would flip there).
    x, y = u, 0.6 * np.sin(2 * u)
    p = x[:, None] * e1 + y[:, None] * e2 + np.array([0.2, -1.0, 3.0])
    f = discrete_parallel_transport(p, initial_normal=e2)
    np.testing.assert_allclose(f[:, :, 2], np.broadcast_to(f[0, :, 2], (len(p), 3)), atol=1e-12)
    np.testing.assert_allclose(np.abs(f[0, :, 2] @ normal), 1.0, atol=1e-12)
    g = discrete_parallel_transport(p, initial_normal=normal)
    np.testing.assert_allclose(g[:, :, 1], np.broadcast_to(normal, (len(p), 3)), atol=1e-12)


@pytest.mark.parametrize("n", [200, 400, 800])
def test_helix_twist_matches_closed_form(make_helix, n):
    """Relative to the Frenet frame, the PT normal turns by -∫τ ds (θ' = vτ for Frenet in PT)."""
    a, b = 1.0, 0.4
    t = np.linspace(0, 4 * np.pi, n)
    f = discrete_parallel_transport(make_helix(n, a, b))
    _, N, B, _, tau, c = helix_frenet(t, a, b)
    phi = angle_in(f[:, :, 1], N, B)
    expected = -tau * c * t  # -∫ τ ds, s = c t
    err = np.abs((phi - phi[0]) - expected).max()
    h = c * (t[1] - t[0])
    assert err < 2.0 * h**2
    assert abs(expected[-1]) > 1.0  # the twist being checked is not small


@pytest.mark.parametrize("normal", [(0, 0, 1), (1, 2, 3)])
def test_circle_closes_exactly(normal):
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    e1 = perpendicular(n)
    e2 = np.cross(n, e1)
    u = 2 * np.pi * np.arange(100) / 100
    p = 2.0 * (np.cos(u)[:, None] * e1 + np.sin(u)[:, None] * e2)
    f = discrete_parallel_transport(p, closed=True, initial_normal=e1 + n)
    assert abs(closing_twist(p, f)) < 1e-12


def test_closed_knot_holonomy_is_minus_total_torsion(make_trefoil):
    u = 2 * np.pi * np.arange(4000) / 4000
    d1 = np.stack([np.cos(u) + 4 * np.cos(2 * u), -np.sin(u) + 4 * np.sin(2 * u), -3 * np.cos(3 * u)], 1)
    d2 = np.stack([-np.sin(u) - 8 * np.sin(2 * u), -np.cos(u) + 8 * np.cos(2 * u), 9 * np.sin(3 * u)], 1)
    d3 = np.stack([-np.cos(u) - 16 * np.cos(2 * u), np.sin(u) - 16 * np.sin(2 * u), 27 * np.cos(3 * u)], 1)
    cr = np.cross(d1, d2)
    tau_v = np.sum(cr * d3, axis=1) / np.sum(cr * cr, axis=1) * np.linalg.norm(d1, axis=1)
    total = tau_v.mean() * 2 * np.pi  # periodic trapezoid rule: spectrally accurate
    expected = np.angle(np.exp(-1j * total))
    p = make_trefoil(400)
    alpha = closing_twist(p, discrete_parallel_transport(p, closed=True))
    assert abs(alpha) > 0.5
    assert alpha == pytest.approx(expected, abs=2e-3)


def test_twist_frames_rotates_about_tangent_and_can_close(make_trefoil):
    p = make_trefoil()
    f = discrete_parallel_transport(p, closed=True)
    g = twist_frames(f, 0.3)
    np.testing.assert_allclose(g[:, :, 0], f[:, :, 0])
    np.testing.assert_allclose(g[:, :, 1], np.cos(0.3) * f[:, :, 1] + np.sin(0.3) * f[:, :, 2])
    assert_frames(g)
    seg = np.linalg.norm(np.diff(p, axis=0, append=p[:1]), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)[:-1]])
    alpha = closing_twist(p, f)
    spread = twist_frames(f, -alpha * s / seg.sum())
    # Every segment, the closing one included, now carries the same share of the twist.
    assert closing_twist(p, spread) == pytest.approx(alpha * seg[-1] / seg.sum(), abs=1e-9)


# --- errors -----------------------------------------------------------------------


@pytest.mark.parametrize(
    "points, closed, match",
    [
        ([[0, 0, 0]], False, "at least 2 points"),
        ([[0, 0, 0], [1, 0, 0]], True, "at least 3 points"),
        ([[0, 0], [1, 0]], False, r"shape \(n, 3\)"),
        ([[0, 0, 0], [1, np.nan, 0], [2, 0, 0]], False, "finite; point 1"),
        ([[0, 0, 0], [1, 0, 0], [1, 0, 0], [2, 0, 0]], False, "zero speed: points 1 and 2"),
        ([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 0, 0]], True, "must not repeat its first point"),
        ([[0, 0, 0], [1, 0, 0], [0, 0, 0]], False, "doubles back on itself at|at point 1"),
    ],
)
def test_bad_curves_raise(points, closed, match):
    with pytest.raises(ValueError, match=match):
        discrete_parallel_transport(np.asarray(points, dtype=float), closed=closed)


def test_initial_normal_parallel_to_tangent_raises(make_helix):
    p = make_helix()
    with pytest.raises(ValueError, match="parallel to the first tangent"):
        discrete_parallel_transport(p, initial_normal=tangents(p)[0] * 3)
