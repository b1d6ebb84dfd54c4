"""The animations: one scene structure and one camera in every frame, and the motion each one shows
checked against independent mathematics (closed forms, scipy, quadrature, Householder matrices)."""

import importlib

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.spatial.transform import Rotation, Slerp

from pipeline.figures import discover

REG = discover()
ANIMATIONS = sorted(k for k, s in REG.figures.items() if s.frames)


def module(fig_id):
    return importlib.import_module("scenes." + fig_id.replace("/", "."))


def marker_centre(stage, name):
    (s,) = [s for s in stage.objects if s.name == name]
    return np.asarray(s.mesh.vertices).mean(axis=0)


def test_the_animations_are_registered():
    assert {"part2/rotation_line_motion", "part2/frame_pairs_motion", "part4/two_reflections_motion"} <= set(
        ANIMATIONS)


@pytest.mark.parametrize("fig_id", ANIMATIONS)
def test_every_frame_has_one_structure_and_one_camera(fig_id):
    """Same shapes, materials, vertex and face counts, and placed camera at frames spread over the motion
    (what lets Dr.Jit reuse its kernels and keeps the picture from jumping)."""
    spec = REG.figures[fig_id]
    frames = sorted({0, 1, spec.frames // 3, spec.frames // 2, (2 * spec.frames) // 3, spec.frames - 1})
    ref = None
    for k in frames:
        st = spec.frame_stage(k)
        sig = [(type(s.look).__name__, getattr(s.look, "kind", None), np.asarray(s.mesh.vertices).shape,
                np.asarray(s.mesh.faces).shape, s.colours is None) for s in st.objects]
        cam = st.placed_camera(16 / 9)
        if ref is None:
            ref = (sig, cam, len(st.labels), st.studio_box())
        # the renderer places the key light and floor from the studio box: it must not move either
        np.testing.assert_array_equal(np.array(st.studio_box()), np.array(ref[3]), err_msg=f"{fig_id} frame {k}")
        assert sig == ref[0], f"{fig_id} frame {k}: scene structure differs from frame {frames[0]}"
        assert cam == ref[1], f"{fig_id} frame {k}: the camera moved"
        assert len(st.labels) == ref[2]


# --- part2/rotation_line_motion ------------------------------------------------------------------

RL = module("part2/rotation_line_motion")


@pytest.mark.parametrize("t", [0.0, 0.1, 0.24, 0.26, 0.5, 0.61, 0.76, 0.9, 1.0])
def test_rotation_line_point_and_frame(t):
    st = REG.figures["part2/rotation_line_motion"].load()(t=t)
    theta = 4 * np.pi * t
    # closed form: q = (cos θ/2, n sin θ/2); north while cos θ/2 >= 0
    north = np.cos(theta / 2) >= 0
    c = RL.NORTH_C if north else RL.SOUTH_C
    np.testing.assert_allclose(marker_centre(st, "current"), c + np.sin(theta / 2) * RL.AXIS, atol=1e-9)
    # the drawn frame is scipy's rotation by θ about n (the T, N, B labels sit along its columns)
    m = Rotation.from_rotvec(theta * RL.AXIS).as_matrix()
    for k, name in enumerate("TNB"):
        (lab,) = [lab for lab in st.labels if "{" + name + "}" in lab.text]
        np.testing.assert_allclose(np.asarray(lab.at), RL.TRIAD_AT + 1.15 * RL.TRIAD_LEN * m[:, k], atol=1e-9)


@pytest.mark.parametrize("t", [0.0, 0.13, 0.25, 0.4, 0.5, 0.77, 1.0])
def test_rotation_line_trail_is_the_path_travelled(t):
    """The four trail pieces lie on the axis in their ball, and their drawn length is the distance the point
    has travelled, ∫|d/dθ sin(θ/2)| dθ by quadrature (unstarted pieces: stubs of pipeline.geometry.motion.STUB)."""
    from pipeline.geometry.motion import STUB

    theta = 4 * np.pi * t
    travelled = sum(quad(lambda u: abs(np.cos(u / 2)) / 2, a, min(theta, b))[0]
                    for a, b in [(k * np.pi, (k + 1) * np.pi) for k in range(4)] if theta > a)
    drawn = 0.0
    for pts, s in RL.trail(theta):
        c = RL.NORTH_C if s > 0 else RL.SOUTH_C
        rel = pts - c
        np.testing.assert_allclose(np.cross(rel, RL.AXIS), 0.0, atol=1e-12)  # on the axis line
        assert np.all(np.linalg.norm(rel, axis=1) <= 1 + 1e-12)
        drawn += np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()
    assert drawn == pytest.approx(travelled, abs=4 * STUB + 1e-6)


def test_rotation_line_motion_frame_never_points_at_the_camera():
    """Over θ in [0, 4π] every axis of R(q(θ)) keeps >= 15% of its length on screen (the view of the stills)."""
    st = REG.figures["part2/rotation_line_motion"].load()(t=0.0)
    cam = st.placed_camera(16 / 9)
    f_px = (960 / 2) / np.tan(np.radians(cam.fov) / 2)
    from pipeline.algebra import quaternion

    rl = module("part2/rotation_line")
    depth = cam.project(rl.TRIAD_AT[None], 960, 540)[0, 2]
    for theta in np.linspace(0.0, 4 * np.pi, 121):
        for col in quaternion.to_matrix(quaternion.from_axis_angle(rl.AXIS, theta)).T:
            uv = cam.project(np.array([rl.TRIAD_AT, rl.TRIAD_AT + col]), 960, 540)
            assert np.linalg.norm(uv[1, :2] - uv[0, :2]) / (f_px / depth) > 0.15, theta


# --- part2/frame_pairs_motion --------------------------------------------------------------------

FP = module("part2/frame_pairs_motion")


@pytest.mark.parametrize("t", [0.0, 0.2, 0.5, 0.83, 1.0])
def test_frame_pairs_slerp_frame_point_and_speed(t):
    qa, qb = FP.QA, FP.QB
    ends = Rotation.from_quat(np.array([np.r_[q[1:], q[0]] for q in (qa, qb)]))
    want = Slerp([0.0, 1.0], ends)([t]).as_matrix()[0]  # scipy takes the short way; qa·qb > 0 here
    assert qa @ qb > 0
    from pipeline.algebra import quaternion

    q = FP.moving(t)
    np.testing.assert_allclose(quaternion.to_matrix(q), want, atol=1e-9)
    # constant speed on the great circle: the angle from q_a is t times the whole angle
    def angle(a, b):  # the angle between unit 4-vectors, well conditioned near 0 (not arccos)
        return 2 * np.arctan2(np.linalg.norm(a - b), np.linalg.norm(a + b))

    assert angle(q, qa) == pytest.approx(t * angle(qa, qb), abs=1e-9)
    st = REG.figures["part2/frame_pairs_motion"].load()(t=t)
    p = marker_centre(st, "current") - FP.BALL_C
    np.testing.assert_allclose(p, FP.R * q[1:], atol=1e-9)
    assert abs(p @ np.cross(qa[1:], qb[1:])) < 1e-9  # in the plane of the two vector parts


def test_frame_pairs_moving_frame_never_points_at_the_camera():
    """Every axis of R(q(t)) keeps more than half its length on screen at 31 values of t."""
    st = REG.figures["part2/frame_pairs_motion"].load()(t=0.0)
    cam = st.placed_camera(16 / 9)
    f_px = (960 / 2) / np.tan(np.radians(cam.fov) / 2)
    from pipeline.algebra import quaternion

    for t in np.linspace(0.0, 1.0, 31):
        for col in quaternion.to_matrix(FP.moving(t)).T:
            uv = cam.project(np.array([FP.TRIAD_AT, FP.TRIAD_AT + col]), 960, 540)
            assert np.linalg.norm(uv[1, :2] - uv[0, :2]) / (f_px / uv[0, 2]) > 0.5, t


# --- part4/two_reflections_motion ----------------------------------------------------------------

TR = module("part4/two_reflections_motion")


def test_two_reflections_alpha_sweeps_and_loops():
    assert TR.alpha_of(0.0) == pytest.approx(np.radians(15)) and TR.alpha_of(1.0) == pytest.approx(np.radians(15))
    assert TR.alpha_of(0.5) == pytest.approx(np.radians(85))
    ts = np.linspace(0, 0.5, 50)
    assert np.all(np.diff([TR.alpha_of(t) for t in ts]) > 0)


@pytest.mark.parametrize("t", [0.0, 0.1, 0.2, 0.35, 0.5, 0.8])
def test_two_reflections_turn_twice_the_mirror_angle(t):
    """Householder reflections H = I − 2 n nᵀ in the two mirrors compose to the rotation by 2α about z."""
    alpha = TR.alpha_of(t)
    m, n = TR.mirrors(alpha)
    h = [np.eye(3) - 2 * np.outer(v, v) for v in (m, n)]
    x2 = h[1] @ h[0] @ TR.X
    np.testing.assert_allclose(x2, Rotation.from_rotvec(2 * alpha * TR.Z).apply(TR.X), atol=1e-12)
    once, twice, _ = TR.images(alpha)
    np.testing.assert_allclose(twice, x2, atol=1e-12)
    assert TR.turned_by(alpha) == pytest.approx(2 * alpha, abs=1e-12)
    st = REG.figures["part4/two_reflections_motion"].load()(t=t)
    tips = [np.asarray(s.mesh.vertices) for s in st.objects if s.name == "arrow"]
    # the image arrow reaches (nm) x (mn): some arrow's farthest vertex from 0 is there
    assert min(np.linalg.norm(v[np.argmax(np.linalg.norm(v, axis=1))] - x2) for v in tips) < 1e-9
