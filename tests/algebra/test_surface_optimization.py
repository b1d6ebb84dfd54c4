"""Surface frame optimization: energy, gradient, optimum and normals against independent oracles."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pipeline.algebra import surface_optimization as S

OFF = (np.sin(1.0), 0.0, np.cos(1.0))  # a cap centred 57° from the reference direction ẑ


def cap_energy(angle):
    """Closed form ∫|∇q|² dA of the geodesic reference on the cap of polar radius `angle` round ẑ:
    |∇q|² = (2 + tan²(θ/2))/4, integrated with dA = 2π sin θ dθ."""
    c = np.cos(angle)
    return np.pi / 2 * ((1 - c) + 2 * np.log(2 / (1 + c)))


def test_cotangent_energy_is_the_p1_dirichlet_energy():
    # oracle: a linear function on a flat grid has |∇f|² constant, so E = |∇f|² · area exactly
    s = np.linspace(0, 2.0, 7)
    X, Y = np.meshgrid(s, s ** 1.3, indexing="ij")  # a non-uniform flat grid, tilted into 3D
    rot = Rotation.from_rotvec([0.3, -0.5, 0.2]).as_matrix()
    pts = np.stack([X, Y, np.zeros_like(X)], -1) @ rot.T
    f = (3.0 * X - 2.0 * Y)[..., None]
    area = 2.0 * 2.0 ** 1.3
    assert S.dirichlet_energy(f, pts) == pytest.approx(13.0 * area, rel=1e-12)


def test_energy_matches_direct_quaternion_differences_and_gradient_matches_finite_differences():
    P = S.sphere_cap(OFF, 0.7, 9)
    rng = np.random.default_rng(3)
    theta = rng.normal(scale=0.8, size=(9, 9))
    E, g = S.energy_and_gradient(theta, P.q_ref, P.points)
    assert E == pytest.approx(S.dirichlet_energy(S.twist_about_normal(P.q_ref, theta), P.points), rel=1e-12)
    h = 1e-6
    for idx in [(0, 0), (4, 4), (8, 3), (2, 7)]:
        d = np.zeros_like(theta)
        d[idx] = h
        fd = (S.energy_and_gradient(theta + d, P.q_ref, P.points)[0]
              - S.energy_and_gradient(theta - d, P.q_ref, P.points)[0]) / (2 * h)
        assert g[idx] == pytest.approx(fd, rel=1e-6, abs=1e-9)
    assert abs(g.sum()) < 1e-12  # a global twist changes nothing


def saddle_normal(points, k):
    """x_u × x_v of (u, v, k (u² - v²)/2), normalized: an independent normal."""
    x, y = points[..., 0], points[..., 1]
    n = np.cross(np.stack([np.ones_like(x), 0 * x, k * x], -1), np.stack([0 * x, np.ones_like(x), -k * y], -1))
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def test_frames_keep_the_surface_normal():
    cap = S.sphere_cap(OFF, 0.8, 9)
    sad = S.saddle(1.5, 0.8, 9)
    for P, normal in ((cap, cap.points / np.linalg.norm(cap.points, axis=-1, keepdims=True)),
                      (sad, saddle_normal(sad.points, 1.5))):
        o = S.optimize_surface_framing(P)
        assert np.abs(o.frames[..., :, 2] - normal).max() < 1e-12
        assert np.abs(np.linalg.det(o.frames) - 1).max() < 1e-12
        # the lift is continuous: neighbouring quaternions never face away from each other
        assert np.min(np.sum(o.q[1:] * o.q[:-1], -1)) > 0.9 and np.min(np.sum(o.q[:, 1:] * o.q[:, :-1], -1)) > 0.9
        assert o.energy <= o.reference_energy + 1e-12


def test_the_optimum_beats_the_reference_and_converges_under_refinement():
    E = {n: S.optimize_surface_framing(S.sphere_cap(OFF, 0.8, n)) for n in (9, 17, 33)}
    for o in E.values():
        # stationary: the gradient vanishes to rounding (scipy may stop on "no predicted improvement")
        assert np.abs(S.energy_and_gradient(o.theta, o.patch.q_ref, o.patch.points)[1]).max() < 1e-8
        assert o.energy < 0.9 * o.reference_energy  # the geodesic reference is far from optimal here
        # lower bound: the fixed part 1/4 ∫ (κ₁² + κ₂²) dA = area/2 on the unit sphere
        tri = S.grid_triangles(*o.patch.points.shape[:2])
        x = o.patch.points.reshape(-1, 3)
        area = 0.5 * np.linalg.norm(np.cross(x[tri[:, 1]] - x[tri[:, 0]], x[tri[:, 2]] - x[tri[:, 0]]), axis=1).sum()
        assert o.energy > 0.5 * area
    d1 = abs(E[17].energy - E[9].energy)
    d2 = abs(E[33].energy - E[17].energy)
    assert d2 < d1 and d2 < 5e-5 * E[33].energy  # (the reference energy: d shrinks 4x per halving)
    # the optimal twist converges too: the coarse field sampled on the fine grid
    assert np.abs(E[33].theta[::2, ::2] - E[17].theta).max() < 0.01


def test_on_the_centred_cap_the_reference_is_already_optimal_with_the_closed_form_energy():
    # continuum theory: the reference's connection (cos θ - 1) dφ is divergence-free with no
    # flux through the cap's rim, so the Coulomb gauge is theta = 0.
    errs = []
    for n in (9, 17, 33):
        o = S.optimize_surface_framing(S.sphere_cap((0, 0, 1), 0.9, n, disc=True))
        errs.append(abs(o.energy - cap_energy(0.9)))
        assert o.reference_energy - o.energy < 2e-3 * errs[-1] + 1e-7
        assert abs(o.reference_energy - cap_energy(0.9)) < 0.01
    assert errs[2] < errs[1] < errs[0] and errs[2] < 1e-3


def test_validation():
    with pytest.raises(ValueError, match="angle"):
        S.sphere_cap(OFF, 2.0)
    with pytest.raises(ValueError, match="n must be at least 3"):
        S.saddle(n=2)
    with pytest.raises(ValueError, match="theta0 must have shape"):
        S.optimize_surface_framing(S.saddle(n=5), theta0=np.zeros(3))
    with pytest.raises(ValueError, match="degenerate"):
        S.cotangent_edges(np.zeros((3, 3, 3)))
