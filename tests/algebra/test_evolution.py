"""pipeline.algebra.evolution: curves grown from curvature and torsion."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pipeline.algebra import curves as C
from pipeline.algebra import evolution as E
from pipeline.algebra import frames as F
from pipeline.algebra import quaternion as Q


def frenet_serret_reference(kappa, tau, speed, s, x0=None, frame0=None):
    """The 3x3 Frenet–Serret system (x, T, N, B) by scipy's DOP853 at tight tolerances."""
    x0 = np.zeros(3) if x0 is None else x0
    frame0 = np.eye(3) if frame0 is None else frame0

    def rhs(u, y):
        _, T, N, B = y.reshape(4, 3)
        v, k, t = speed(u), kappa(u), tau(u)
        return np.concatenate([v * T, v * k * N, v * (-k * T + t * B), -v * t * N])

    y0 = np.concatenate([x0, frame0[:, 0], frame0[:, 1], frame0[:, 2]])
    sol = solve_ivp(rhs, (s[0], s[-1]), y0, t_eval=s, rtol=1e-12, atol=1e-13, method="DOP853")
    y = sol.y.T.reshape(-1, 4, 3)
    return y[:, 0], np.swapaxes(y[:, 1:], 1, 2)  # points, frames with columns T, N, B


@pytest.mark.parametrize("kappa, tau", [(1.0, 0.5), (2.0, -0.7), (0.3, 1.2)])
def test_constant_curvature_and_torsion_grow_a_helix(kappa, tau):
    c2 = kappa**2 + tau**2
    c = np.sqrt(c2)
    s = np.linspace(0, 2 * np.pi / c, 301)  # exactly one turn
    ev = E.evolve(kappa, tau, s)
    axis = np.array([tau, 0.0, kappa]) / c  # the Darboux vector tau T + kappa B at s = 0
    radius = kappa / c2
    centre = radius * np.array([0.0, 1.0, 0.0])  # the axis passes through x0 + r N0
    rel = ev.points - centre
    along = rel @ axis
    dist = np.linalg.norm(rel - along[:, None] * axis, axis=1)
    np.testing.assert_allclose(dist, radius, atol=1e-12)
    assert along[-1] - along[0] == pytest.approx(2 * np.pi * tau / c2, abs=1e-12)  # the pitch
    np.testing.assert_allclose(np.diff(along), np.diff(s) * tau / c, atol=1e-12)  # uniform rise
    # frames are exact: the analytic Frenet frames of the same helix
    a, b = radius, tau / c2
    helix = C.helix(a, b)
    ang = c * s  # helix parameter (its speed is sqrt(a² + b²) = 1/c)
    want = F.frenet_frames(helix, ang)
    # align: helix frame at 0 is R0; ours starts at identity
    R0 = want[0]
    np.testing.assert_allclose(np.einsum("ij,njk->nik", R0.T, want), ev.frames, atol=1e-12)


def test_zero_torsion_grows_a_planar_circle():
    kappa = 2.5
    s = np.linspace(0, 2 * np.pi / kappa, 201)
    ev = E.evolve(kappa, 0.0, s, q0=Q.from_axis_angle([1, 1, 0], 0.8), x0=[1.0, -2.0, 0.5])
    B0 = ev.frames[0, :, 2]
    np.testing.assert_allclose(ev.frames[:, :, 2], np.broadcast_to(B0, (len(s), 3)), atol=1e-14)
    np.testing.assert_allclose((ev.points - ev.points[0]) @ B0, 0.0, atol=1e-14)  # planar
    centre = ev.points[0] + ev.frames[0, :, 1] / kappa
    np.testing.assert_allclose(np.linalg.norm(ev.points - centre, axis=1), 1 / kappa, atol=1e-13)
    np.testing.assert_allclose(ev.points[-1], ev.points[0], atol=1e-13)  # closes after 2 pi / kappa
    np.testing.assert_allclose(ev.q[-1], -ev.q[0], atol=1e-13)  # a 2 pi turn: q -> -q


def test_variable_profiles_match_the_frenet_serret_system_to_fourth_order():
    def kappa(s):
        return 1 + 0.5 * np.sin(s)

    def tau(s):
        return 0.3 * np.cos(2 * s)

    def speed(s):
        return 1 + 0.2 * np.cos(s)

    s = np.linspace(0, 10, 201)
    q0 = Q.from_axis_angle([0.2, -1, 0.4], 1.1)
    x0 = np.array([0.5, 0.0, -1.0])
    ref_x, ref_f = frenet_serret_reference(kappa, tau, speed, s, x0, Q.to_matrix(q0))
    errs = []
    for sub in (2, 4):
        ev = E.evolve(kappa, tau, s, speed=speed, q0=q0, x0=x0, substeps=sub)
        errs.append(max(np.abs(ev.points - ref_x).max(), np.abs(ev.frames - ref_f).max()))
    assert errs[1] < 1e-9
    assert 12 < errs[0] / errs[1] < 20
    np.testing.assert_allclose(np.linalg.norm(ev.q, axis=1), 1.0, atol=1e-15)
    # the grown curve has the prescribed curvature and torsion
    d = C.finite_difference_derivatives(ev.points, s)
    inner = slice(5, -5)
    np.testing.assert_allclose(C.curvature(d[0], d[1])[inner], kappa(s)[inner], atol=1e-5)
    np.testing.assert_allclose(C.torsion(d[0], d[1], d[2])[inner], tau(s)[inner], atol=1e-3)


def test_sampled_profiles_are_interpolated_to_fourth_order():
    s = np.linspace(0, 6, 121)

    def kappa(x):
        return 1 + 0.4 * np.cos(x)

    def tau(x):
        return 0.5 * np.sin(x)

    ref_x, _ = frenet_serret_reference(kappa, tau, lambda x: np.ones_like(x), s)
    ev = E.evolve(kappa(s), tau(s), s)
    assert np.abs(ev.points - ref_x).max() < 1e-6
    coarse = E.evolve(kappa(s[::2]), tau(s[::2]), s[::2])
    ratio = np.abs(coarse.points - ref_x[::2]).max() / np.abs(ev.points[::2] - ref_x[::2]).max()
    assert ratio > 10


def test_profile_helper():
    s = np.linspace(0, 1, 11)
    f = E.profile(s**3, s)
    x = np.linspace(0, 1, 37)
    np.testing.assert_allclose(f(x), x**3, atol=1e-14)  # cubic Lagrange is exact on cubics
    np.testing.assert_array_equal(E.profile(2.0, s)(x), 2.0)
    np.testing.assert_allclose(E.profile(np.sin, s)(x), np.sin(x))
    with pytest.raises(ValueError, match="shape of s"):
        E.profile(np.ones(3), s)


def test_evolve_validates():
    with pytest.raises(ValueError, match="strictly increasing"):
        E.evolve(1.0, 0.0, [0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="x0"):
        E.evolve(1.0, 0.0, [0.0, 1.0], x0=[0.0, 1.0])
    with pytest.raises(ValueError, match="finite"):
        E.evolve(np.nan, 0.0, [0.0, 1.0])
