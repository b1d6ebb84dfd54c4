"""Part I figures: the geometry each scene builds agrees with the mathematics it shows."""

import numpy as np
import pytest

from pipeline.algebra import complex2d, quaternion
from pipeline.figures import discover

REG = discover()
PART1 = {
    "part1/frames_2d": 3, "part1/euler_axis": 3, "part1/belt_trick": 6, "part1/half_angle": 1,
    "part1/frame_evolution_2d": 4, "part1/rotations_s1": 3, "part1/identity_frame": 1,
    "part1/composition": 1, "part1/quaternion_sign": 1,
}


def module(fig_id):
    import importlib

    return importlib.import_module("scenes." + fig_id.replace("/", "."))


def tips(stage, material):
    """Vertex arrays of every shape drawn in `material`."""
    out = []
    for s in stage.objects:
        if s.material == material:
            v = np.asarray(s.mesh.vertices)
            out.append(v)
    return out


def has_arrow(stage, start, end, material, tol=1e-6):
    """Is there a shape of `material` whose vertices span exactly from `start` to `end` along the segment?"""
    d = np.asarray(end, float) - np.asarray(start, float)
    length = np.linalg.norm(d)
    d /= length
    for v in tips(stage, material):
        t = (v - start) @ d
        radial = np.linalg.norm((v - start) - np.outer(t, d), axis=1)
        if abs(t.max() - length) < tol and abs(t.min()) < tol and radial.max() < 0.2 * length:
            return True
    return False


@pytest.mark.parametrize("fig_id,steps", sorted(PART1.items()))
def test_every_part1_figure_exists_and_builds(fig_id, steps):
    """The figure exists with its steps (tests/scenes/test_all_figures.py builds every step)."""
    spec = REG.figures[fig_id]
    assert spec.steps == steps and spec.title


def test_frames_2d_arrows_are_the_integrated_frames():
    m = module("part1/frames_2d")
    centre = m.PATH.points.mean(axis=0)
    stage = REG.figures["part1/frames_2d"].stage(2)
    i = m.SAMPLES[2]
    o = np.append(m.PATH.points[i] - centre, 0.0)
    assert has_arrow(stage, o, o + 1.1 * np.append(m.PATH.frames[i][:, 0], 0), "T")
    assert has_arrow(stage, o, o + 1.1 * np.append(m.PATH.frames[i][:, 1], 0), "N")
    # The frames really are the curve's: T is the unit tangent of the drawn points.
    d = np.gradient(m.PATH.points, m.T, axis=0)
    np.testing.assert_allclose(d[i] / np.linalg.norm(d[i]), m.PATH.frames[i][:, 0], atol=1e-3)


@pytest.mark.parametrize("step", range(3))
def test_euler_axis_frames_fix_the_axis_and_turn_by_theta(step):
    m = module("part1/euler_axis")
    frame = quaternion.to_matrix(m.rotation(step))
    np.testing.assert_allclose(frame @ m.AXIS, m.AXIS, atol=1e-12)
    assert np.isclose(np.trace(frame), 1 + 2 * np.cos(m.ANGLES[step]))
    stage = REG.figures["part1/euler_axis"].stage(step)
    for col, mat in enumerate("TNB"):
        assert has_arrow(stage, np.zeros(3), frame[:, col], mat)
    assert has_arrow(stage, -1.3 * m.AXIS, 1.55 * m.AXIS, "axis")


@pytest.mark.parametrize("step", range(6))
def test_belt_trick_end_frames_are_fixed_plates(step):
    m = module("part1/belt_trick")
    q2, q4 = m.belt_paths(step)
    for q in (q2, q4):
        np.testing.assert_allclose(quaternion.to_matrix(q[0]), np.eye(3), atol=1e-12)
        np.testing.assert_allclose(quaternion.to_matrix(q[-1]), np.eye(3), atol=1e-12)
    np.testing.assert_allclose(q4[-1], [1, 0, 0, 0], atol=1e-12)  # the 4π path is a closed loop
    np.testing.assert_allclose(q2[-1], [-1, 0, 0, 0], atol=1e-12)  # the 2π path ends at −1
    # The loop shrinks: its farthest point from 1 on S³ (at mid-belt) is 2 sin ψ, ψ = (π/2)(1 − s) -> 0.
    reach = np.max(np.linalg.norm(q4 - [1, 0, 0, 0], axis=1))
    assert np.isclose(reach, 2 * np.sin(np.pi / 2 * (1 - step / 5)), atol=1e-4)


def test_half_angle_points_give_one_frame():
    m = module("part1/half_angle")
    ab, minus = m.half_angle_points()
    r = complex2d.frame_matrix_from_angle(m.THETA)
    np.testing.assert_allclose(complex2d.frame_matrix(ab), r, atol=1e-14)
    np.testing.assert_allclose(complex2d.frame_matrix(minus), r, atol=1e-14)


@pytest.mark.parametrize("step", range(4))
def test_frame_evolution_point_moves_at_half_rate(step):
    m = module("part1/frame_evolution_2d")
    i = m.SHOWN[step]
    from scipy.integrate import quad

    turned = quad(m.kappa, 0.0, m.T[i])[0]  # θ(t) = ∫κ, independently of the integrator
    frame_angle = np.arctan2(m.PATH.frames[i][1, 0], m.PATH.frames[i][0, 0])
    half = np.arctan2(m.PATH.ab[i][1], m.PATH.ab[i][0])
    assert np.isclose(np.angle(np.exp(1j * (frame_angle - turned))), 0, atol=1e-5)
    assert np.isclose(np.angle(np.exp(1j * (half - turned / 2))), 0, atol=1e-5)


@pytest.mark.parametrize("step", range(3))
def test_rotations_s1_multiplication_adds_angles(step):
    m = module("part1/rotations_s1")
    pts = m.points(step)
    np.testing.assert_allclose(np.linalg.norm(pts, axis=1), 1, atol=1e-14)
    angles = np.unwrap(np.arctan2(pts[:, 1], pts[:, 0]))
    np.testing.assert_allclose(np.diff(angles), np.radians(50.0), atol=1e-12)


def test_identity_frame_is_one_rotation_about_n():
    m = module("part1/identity_frame")
    f = m.frame()
    skew = f - f.T
    axis = np.array([skew[2, 1], skew[0, 2], skew[1, 0]]) / (2 * np.sin(m.THETA))
    np.testing.assert_allclose(axis, m.AXIS, atol=1e-12)
    assert np.isclose(np.arccos((np.trace(f) - 1) / 2), m.THETA)


def test_composition_in_turn_equals_the_product():
    m = module("part1/composition")
    _, in_turn, product = m.frames()
    np.testing.assert_allclose(in_turn, product, atol=1e-14)
    stage = REG.figures["part1/composition"].stage(0)
    for col, mat in enumerate("TNB"):
        assert has_arrow(stage, m.PANELS[1], m.PANELS[1] + 0.9 * in_turn[:, col], mat)
        assert has_arrow(stage, m.PANELS[2], m.PANELS[2] + 0.9 * product[:, col], mat)


def test_quaternion_sign_frames_agree():
    m = module("part1/quaternion_sign")
    q, minus = m.pair()
    np.testing.assert_allclose(quaternion.to_matrix(q), quaternion.to_matrix(minus), atol=1e-15)
    np.testing.assert_allclose(minus, quaternion.from_axis_angle(m.AXIS, m.THETA + 2 * np.pi), atol=1e-14)
