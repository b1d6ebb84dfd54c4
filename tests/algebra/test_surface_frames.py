"""pipeline.algebra.surface_frames: surface frames [e1, e2, N] and their quaternion maps."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.algebra import frames as F
from pipeline.algebra import quaternion as Q
from pipeline.algebra import surface_frames as S


def skew(w):
    z = np.zeros(w.shape[:-1])
    w1, w2, w3 = np.moveaxis(w, -1, 0)
    return np.stack([np.stack([z, -w3, w2], -1), np.stack([w3, z, -w1], -1), np.stack([-w2, w1, z], -1)], -2)


def assert_rotations(f, atol=1e-13):
    gram = np.einsum("...ki,...kj->...ij", f, f)
    np.testing.assert_allclose(gram, np.broadcast_to(np.eye(3), gram.shape), atol=atol)
    np.testing.assert_allclose(np.linalg.det(f), 1.0, atol=atol)


# --- sphere ---------------------------------------------------------------------------


def test_sphere_map_is_the_unit_disc_in_the_q1_q2_plane():
    sp = S.sphere_geodesic_reference(33, 65)
    assert sp.q.shape == (33, 65, 4) and sp.frames.shape == (33, 65, 3, 3)
    assert_rotations(sp.frames)
    np.testing.assert_allclose(np.linalg.norm(sp.q, axis=-1), 1.0, atol=1e-15)
    np.testing.assert_allclose(sp.frames[..., 2], sp.points, atol=1e-15)  # N = the point
    np.testing.assert_array_equal(sp.q[..., 3], 0.0)  # q3 ≡ 0
    radius = np.hypot(sp.q[..., 1], sp.q[..., 2])
    np.testing.assert_allclose(radius, np.sin(sp.u / 2)[:, None] * np.ones(65), atol=1e-15)
    assert radius.max() == pytest.approx(1.0)  # fills the disc out to its rim
    np.testing.assert_allclose(sp.q[0], np.tile([1.0, 0, 0, 0], (65, 1)), atol=0)  # north pole -> q = 1


def test_sphere_map_is_the_geodesic_reference_frame_and_the_rim_is_the_singular_south_pole():
    sp = S.sphere_geodesic_reference(17, 33)
    inner = F.geodesic_reference(sp.points[:-1], column=2)
    np.testing.assert_allclose(inner.q, sp.q[:-1], atol=1e-14)
    with pytest.raises(ValueError, match="singular"):
        F.geodesic_reference(sp.points[-1], column=2)
    rim = sp.frames[-1]
    np.testing.assert_allclose(sp.points[-1], np.tile([0, 0, -1.0], (33, 1)), atol=1e-15)
    np.testing.assert_allclose(rim[:, :, 2], np.tile([0, 0, -1.0], (33, 1)), atol=1e-15)
    np.testing.assert_allclose(sp.q[-1, :, 0], 0.0, atol=1e-15)  # the rim circle: q0 = 0
    # one point, but a whole circle of frames: e1 turns twice as phi goes round once
    e1 = rim[:, :, 0]
    ang = np.unwrap(np.arctan2(e1[:, 1], e1[:, 0]))
    assert ang[-1] - ang[0] == pytest.approx(4 * np.pi, abs=1e-12)


def test_sphere_rates_and_the_quaternion_frame_equations():
    sp = S.sphere_geodesic_reference(41, 81, theta_max=3.0)
    T, P = np.meshgrid(sp.u, sp.v, indexing="ij")
    wt, wp = S.sphere_rates(T, P)
    ft, fp = S.body_rates(sp.q, sp.u, sp.v)
    np.testing.assert_allclose(ft, wt, atol=3e-3)  # second-order finite differences
    np.testing.assert_allclose(fp, wp, atol=6e-3)
    # q_u = 1/2 q (0, w_u) exactly: the derivative of the closed form
    h = 1e-6
    dq = np.gradient(sp.q, sp.u, axis=0, edge_order=2)
    pure = np.concatenate([np.zeros(wt.shape[:-1] + (1,)), wt], -1)
    np.testing.assert_allclose(dq, 0.5 * Q.multiply(sp.q, pure), atol=2e-3)
    # the 3x3 equation R_phi = R [w_phi]x, from finite differences of the matrices
    def frame(theta, phi):
        c, s = np.cos(theta / 2), np.sin(theta / 2)
        return Q.to_matrix(np.stack([c, -s * np.sin(phi), s * np.cos(phi), 0 * c], -1))

    dR = (frame(T, P + h) - frame(T, P - h)) / (2 * h)
    np.testing.assert_allclose(dR, sp.frames @ skew(wp), atol=1e-8)
    dR = (frame(T + h, P) - frame(T - h, P)) / (2 * h)
    np.testing.assert_allclose(dR, sp.frames @ skew(wt), atol=1e-8)
    # the connection: ∮ w_phi·e3 dphi round a latitude = -(enclosed area) = -2 pi (1 - cos theta)
    loop = np.trapezoid(wp[..., 2], sp.v, axis=1)
    np.testing.assert_allclose(loop, -2 * np.pi * (1 - np.cos(sp.u)), atol=1e-12)


# --- torus ------------------------------------------------------------------------------


def test_torus_frames_are_the_coordinate_frames():
    R, r = 1.0, 0.4
    tor = S.torus_coordinate_frames(R, r, 49, 25)
    U, V = np.meshgrid(tor.u, tor.v, indexing="ij")
    xu = np.stack([-(R + r * np.cos(V)) * np.sin(U), (R + r * np.cos(V)) * np.cos(U), 0 * U], -1)
    xv = np.stack([-r * np.sin(V) * np.cos(U), -r * np.sin(V) * np.sin(U), r * np.cos(V)], -1)
    cf = S.coordinate_frames(xu, xv)
    np.testing.assert_allclose(tor.frames, cf, atol=1e-14)
    assert_rotations(tor.frames)
    np.testing.assert_allclose(tor.frames[..., 2] * r, tor.points - R * np.stack([np.cos(U), np.sin(U), 0 * U], -1),
                               atol=1e-14)  # N is the outward normal
    np.testing.assert_allclose(tor.frames[..., 1], xv / r, atol=1e-14)  # e2 = x_v/|x_v| (orthogonal coords)
    # the grid quaternions agree with those recovered from the matrices (up to sign, continuous)
    qg = S.quaternion_grid(cf)
    np.testing.assert_allclose(np.abs(np.sum(qg * tor.q, -1)), 1.0, atol=1e-13)


def test_torus_map_is_a_clifford_torus_in_s3():
    tor = S.torus_coordinate_frames(n_u=97, n_v=49, full=True)
    q = tor.q
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-15)
    q0, q1, q2, q3 = np.moveaxis(q, -1, 0)
    np.testing.assert_allclose(q1 * q3, q0 * q2, atol=1e-15)  # the Hopf image e1 is horizontal
    np.testing.assert_allclose(Q.rotate(q, [1, 0, 0])[..., 2], 0.0, atol=1e-15)
    z1, z2 = S.clifford_coordinates(q)
    np.testing.assert_allclose(np.abs(z1), 2**-0.5, atol=1e-15)
    np.testing.assert_allclose(np.abs(z2), 2**-0.5, atol=1e-15)
    # angle coordinates on the torus: arg z1 = pi/2 + (u - v)/2, arg z2 = -(u + v)/2
    U, V = np.meshgrid(tor.u, tor.v, indexing="ij")
    np.testing.assert_allclose(np.exp(1j * np.angle(z1)), np.exp(1j * (np.pi / 2 + (U - V) / 2)), atol=1e-14)
    np.testing.assert_allclose(np.exp(1j * np.angle(z2)), np.exp(-1j * (U + V) / 2), atol=1e-14)
    # one turn in u gives -q: the half-torus of u in [0, 2 pi] and its negative make up the whole
    np.testing.assert_allclose(q[48], -q[0], atol=1e-15)
    np.testing.assert_allclose(q[:, -1], -q[:, 0], atol=1e-15)


def test_torus_rates_satisfy_the_quaternion_frame_equations():
    tor = S.torus_coordinate_frames(n_u=129, n_v=65)
    U, V = np.meshgrid(tor.u, tor.v, indexing="ij")
    wu, wv = S.torus_rates(U, V)
    fu, fv = S.body_rates(tor.q, tor.u, tor.v)
    np.testing.assert_allclose(fu, wu, atol=4e-4)
    np.testing.assert_allclose(fv, wv, atol=2e-3)
    # second order: doubling the grid quarters the error
    fine = S.torus_coordinate_frames(n_u=257, n_v=129)
    gu, _ = S.body_rates(fine.q, fine.u, fine.v)
    ratio = np.abs(fu - wu).max() / np.abs(gu - S.torus_rates(*np.meshgrid(fine.u, fine.v, indexing="ij"))[0]).max()
    assert 3.5 < ratio < 4.5
    # exact check of q_u = 1/2 q w_u, q_v = 1/2 q w_v on the closed form
    h = 1e-6
    a = S.torus_coordinate_frames(n_u=129, n_v=65)
    pu = np.concatenate([np.zeros(U.shape + (1,)), wu], -1)
    pv = np.concatenate([np.zeros(U.shape + (1,)), wv], -1)

    def qf(u, v):
        au = np.stack([np.cos(u / 2), 0 * u, 0 * u, np.sin(u / 2)], -1)
        bv = np.stack([np.cos(v / 2), 0 * v, -np.sin(v / 2), 0 * v], -1)
        return Q.multiply(Q.multiply(au, bv), [0.5, 0.5, 0.5, 0.5])

    np.testing.assert_allclose(qf(U, V), a.q, atol=1e-15)
    np.testing.assert_allclose((qf(U + h, V) - qf(U - h, V)) / (2 * h), 0.5 * Q.multiply(a.q, pu), atol=1e-9)
    np.testing.assert_allclose((qf(U, V + h) - qf(U, V - h)) / (2 * h), 0.5 * Q.multiply(a.q, pv), atol=1e-9)


def test_validation():
    with pytest.raises(ValueError, match="parallel or zero"):
        S.coordinate_frames(np.array([[1.0, 0, 0]]), np.array([[2.0, 0, 0]]))
    with pytest.raises(ValueError, match="0 < r < R"):
        S.torus_coordinate_frames(1.0, 1.0)
    with pytest.raises(ValueError, match="theta_max"):
        S.sphere_geodesic_reference(theta_max=4.0)
    with pytest.raises(ValueError, match="at least 3"):
        S.body_rates(np.ones((2, 5, 4)), np.arange(2.0), np.arange(5.0))
