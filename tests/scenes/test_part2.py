"""Part II figures: the geometry each scene builds agrees with the mathematics it shows."""

import importlib
import itertools

import numpy as np
import pytest

from pipeline.algebra import hopf, projections, quaternion
from pipeline.figures import discover
from pipeline.palette import material as resolve

REG = discover()
PART2 = {
    "part2/sphere_projection": 1, "part2/rotation_line": 5, "part2/frame_pairs": 1, "part2/log_ball": 2,
    "part2/knot_quaternion_map": 3, "part2/splines": 2, "part2/hopf_fibration": 3,
    "part2/other_projections": 1,
}


def module(fig_id):
    return importlib.import_module("scenes." + fig_id.replace("/", "."))


def named(stage, name):
    return [s for s in stage.objects if s.name == name]


def centres(stage, name):
    """(k, 3) centres of the markers called `name` (a marker is an icosphere: its vertices' mean)."""
    return np.array([np.asarray(s.mesh.vertices).mean(axis=0) for s in named(stage, name)])


def near(points, vertices, tol):
    """Is every point within tol of some vertex (and every vertex within tol of some point)?"""
    d = np.linalg.norm(np.asarray(points)[:, None] - np.asarray(vertices)[None], axis=-1)
    return d.min(axis=1).max() <= tol and d.min(axis=0).max() <= tol


def same_rotation(p, q, atol=1e-9):
    np.testing.assert_allclose(quaternion.to_matrix(p), quaternion.to_matrix(q), atol=atol)


@pytest.mark.parametrize("fig_id,steps", sorted(PART2.items()))
def test_every_part2_figure_exists_and_builds(fig_id, steps):
    """The figure exists with its steps (tests/scenes/test_all_figures.py builds every step)."""
    spec = REG.figures[fig_id]
    assert spec.steps == steps and spec.title


# ------------------------------------------------------------------------------------------ sphere_projection


def test_sphere_projection_points_lift_back_to_their_spheres():
    m = module("part2/sphere_projection")
    p, x, sign = m.circle_points()
    np.testing.assert_allclose(x, p[:, 0])
    np.testing.assert_allclose(sign, np.sign(p[:, 1]))
    np.testing.assert_allclose(projections.interval_to_circle(x, sign), p, atol=1e-12)
    p, xy, sign = m.s2_points()
    np.testing.assert_allclose(projections.discs_to_sphere(xy, sign), p, atol=1e-12)
    q, v, sign = m.s3_points()
    np.testing.assert_allclose(projections.unball(v, sign), q, atol=1e-12)
    axis, theta = quaternion.to_axis_angle(q)
    np.testing.assert_allclose(v, np.sin(theta / 2)[:, None] * axis, atol=1e-12)  # θ about n̂ -> sin(θ/2) n̂
    assert set(sign) == {1.0, -1.0}  # both balls are shown


def test_sphere_projection_markers_sit_at_the_projections():
    m = module("part2/sphere_projection")
    stage = REG.figures["part2/sphere_projection"].stage(0)
    _, x, sign = m.circle_points()
    assert np.min(np.diff(np.sort(x))) > 0.15  # apart enough to see
    got = centres(stage, "interval_point")
    np.testing.assert_allclose(got, m.PANELS[0] + np.column_stack([x, 0 * x, 0 * x]), atol=1e-9)
    _, v, sign = m.s3_points()
    shapes = named(stage, "ball_point")
    expect = np.array([m.ball_centre(m.PANELS[2], sg) + m.BALL_R * vi for vi, sg in zip(v, sign, strict=True)])
    np.testing.assert_allclose(centres(stage, "ball_point"), expect, atol=1e-9)  # each in the ball of its sign
    assert len(np.unique(np.round(x, 6))) == len(x)  # no two points of S¹ land on one point of the interval
    for s, sg in zip(shapes, sign, strict=True):  # warm in the north, cool in the south
        assert s.material == ("north" if sg > 0 else "south")


# ------------------------------------------------------------------------------------------ rotation_line


def test_rotation_line_counts_turns():
    m = module("part2/rotation_line")
    assert [m.turns_text(t) for t in m.ANGLES] == ["¼ turn", "½ turn", "1 turn", "1½ turns", "2 turns"]
    for step, t in enumerate(m.ANGLES):  # the angle arc's helix winds θ/2π times about n̂
        stage = REG.figures["part2/rotation_line"].stage(step)
        assert any(m.turns_text(t) in lab.text for lab in stage.labels)


@pytest.mark.parametrize("step", range(5))
def test_rotation_line_trail_is_sin_half_theta_n(step):
    m = module("part2/rotation_line")
    theta, q, x, sign = m.trail(step)
    np.testing.assert_allclose(theta[-1], m.ANGLES[step])
    np.testing.assert_allclose(x, np.sin(theta / 2)[:, None] * m.AXIS, atol=1e-12)
    np.testing.assert_allclose(sign, np.where(np.cos(theta / 2) >= 0, 1.0, -1.0))
    # The current point is drawn in its own ball.
    stage = REG.figures["part2/rotation_line"].stage(step)
    (c,) = centres(stage, "current")
    s = 1.0 if np.cos(m.ANGLES[step] / 2) >= 0 else -1.0  # at θ = 3π, q0 = −2e-16: the southern ball
    np.testing.assert_allclose(c, m.centre(s) + np.sin(m.ANGLES[step] / 2) * m.AXIS, atol=1e-9)


def test_rotation_line_passes_centres_at_0_and_2pi_and_the_boundary_at_pi_and_3pi():
    m = module("part2/rotation_line")
    theta, q, x, sign = m.trail(m.STEPS - 1)
    np.testing.assert_allclose(theta[-1], 4 * np.pi)
    at = {t: int(np.argmin(np.abs(theta - t))) for t in (0, np.pi, 2 * np.pi, 3 * np.pi, 4 * np.pi)}
    for t in (0, 2 * np.pi, 4 * np.pi):
        np.testing.assert_allclose(x[at[t]], 0.0, atol=1e-12)
    np.testing.assert_allclose(q[at[2 * np.pi]], [-1, 0, 0, 0], atol=1e-12)  # the southern centre is q = −1
    np.testing.assert_allclose(x[at[np.pi]], m.AXIS, atol=1e-12)
    np.testing.assert_allclose(x[at[3 * np.pi]], -m.AXIS, atol=1e-12)
    # The drawn pieces: north, south, north; each inside its ball, meeting on the shared boundary sphere.
    pieces = m.trail_pieces(m.STEPS - 1)
    assert [s for _, s in pieces] == [1.0, -1.0, 1.0]
    for pts, s in pieces:
        assert np.all(np.linalg.norm(pts - m.centre(s), axis=1) <= 1 + 1e-12)
    for (a, sa), (b, sb) in zip(pieces[:-1], pieces[1:], strict=True):
        np.testing.assert_allclose(a[-1] - m.centre(sa), b[0] - m.centre(sb), atol=1e-12)
        assert np.isclose(np.linalg.norm(a[-1] - m.centre(sa)), 1.0)


@pytest.mark.parametrize("step", range(5))
def test_rotation_line_frame_and_turn_read_from_the_camera(step):
    """The drawn frame is R(q(θ)) (the identity at 2π and 4π); from the stills' camera each of its axes keeps
    >= 45% of its length on screen (the lint asks 40%), n̂ 75%, and the θ arc (⟂ n̂) faces the camera."""
    m = module("part2/rotation_line")
    stage = REG.figures["part2/rotation_line"].stage(step)
    frame = quaternion.to_matrix(quaternion.from_axis_angle(m.AXIS, m.ANGLES[step]))
    if step in (2, 4):
        np.testing.assert_allclose(frame, np.eye(3), atol=1e-12)
    cam = stage.placed_camera(16 / 9)
    f_px = (960 / 2) / np.tan(np.radians(cam.fov) / 2)

    def share(a, b):
        uv = cam.project(np.array([a, b, (a + b) / 2]), 960, 540)
        return np.linalg.norm(uv[1, :2] - uv[0, :2]) / (f_px * np.linalg.norm(b - a) / uv[2, 2])

    axes = [s for s in stage.objects if s.role == "axis" and s.material in ("T", "N", "B")]
    for s, col in zip(axes, frame.T, strict=True):
        np.testing.assert_allclose(np.asarray(s.anchor[-1]), m.TRIAD_AT + m.TRIAD_LEN * col, atol=1e-9)
        assert share(m.TRIAD_AT, m.TRIAD_AT + col) > 0.45
    assert share(m.TRIAD_AT, m.TRIAD_AT + m.AXIS) > 0.75
    right, up, fwd = cam.basis()
    assert abs(fwd @ m.AXIS) > 0.5  # the arc's plane ⟂ n̂ faces the camera: area share ≈ |cos|


# ------------------------------------------------------------------------------------------ frame_pairs


def test_frame_pairs_arc_is_a_planar_ellipse_arc_through_the_origin():
    m = module("part2/frame_pairs")
    q, x, sign = m.slerp_arc()
    np.testing.assert_allclose(quaternion.norm(q), 1.0, atol=1e-12)
    np.testing.assert_allclose(x[0], m.STILL_A[1:], atol=1e-12)
    np.testing.assert_allclose(x[-1], m.STILL_B[1:], atol=1e-12)
    normal = m.plane_normal(m.STILL_A, m.STILL_B)
    np.testing.assert_allclose(x @ normal, 0.0, atol=1e-12)  # in the plane of the two vector parts, through 0
    # The whole great circle projects to an ellipse centred at 0: x(φ + π) = −x(φ), semi-axes 1 and MINOR.
    g = m.great_circle_points(256, m.STILL_A, m.STILL_B)
    np.testing.assert_allclose(g[128:, 1:], -g[:128, 1:], atol=1e-12)
    np.testing.assert_allclose(np.linalg.svd(g[:, 1:], compute_uv=False)[:2] / np.sqrt(128), [1.0, m.MINOR],
                               atol=1e-9)
    np.testing.assert_allclose(g[:, 1:] @ normal, 0.0, atol=1e-12)
    assert np.isclose(np.linalg.norm(g[:, 1:], axis=1).max(), 1.0, atol=1e-3)  # touches the boundary (q0 = 0)


def test_frame_pairs_stage_shows_the_frames_and_the_arc():
    m = module("part2/frame_pairs")
    f = m.strip_frames()
    np.testing.assert_allclose(f[0], quaternion.to_matrix(m.STILL_A), atol=1e-12)
    np.testing.assert_allclose(f[-1], quaternion.to_matrix(m.STILL_B), atol=1e-12)
    stage = REG.figures["part2/frame_pairs"].stage(0)
    keys = m.STILL_C + m.STILL_R * np.array([m.STILL_A[1:], m.STILL_B[1:]])
    np.testing.assert_allclose(centres(stage, "key"), keys, atol=1e-9)
    (arc,) = named(stage, "arc")
    v = np.asarray(arc.mesh.vertices) - m.STILL_C
    # the tube hugs the plane (tube radius)
    assert np.abs(v @ m.plane_normal(m.STILL_A, m.STILL_B)).max() <= 0.045 + 1e-9
    assert np.all(np.linalg.norm(v, axis=1) <= m.STILL_R + 0.046)
    # Every axis of the five frames keeps >= 50% of its length on screen (none points at the camera).
    cam = stage.placed_camera(16 / 9)
    f_px = (960 / 2) / np.tan(np.radians(cam.fov) / 2)
    for origin, frame in zip(m.STRIP, f, strict=True):
        for col in frame.T:
            uv = cam.project(np.array([origin, origin + col, origin + col / 2]), 960, 540)
            assert np.linalg.norm(uv[1, :2] - uv[0, :2]) / (f_px / uv[2, 2]) > 0.5


def test_frame_pairs_minus_b_is_the_same_frame_the_long_way_round():
    m = module("part2/frame_pairs")
    q = m.long_arc()
    same_rotation(q[-1], m.STILL_B)  # −q_b is the frame q_b
    np.testing.assert_allclose(q[-1], -m.STILL_B, atol=1e-12)
    x = projections.ball(q)[0]
    np.testing.assert_allclose(x @ m.plane_normal(m.STILL_A, m.STILL_B), 0.0, atol=1e-12)  # on the same ellipse
    assert q[:, 0].min() < 0 < q[:, 0].max()  # it crosses q0 = 0 into the southern hemisphere
    short = np.arccos(m.STILL_A @ m.STILL_B)
    long_ = np.arccos(np.clip(np.sum(q[1:] * q[:-1], axis=1), -1, 1)).sum()
    np.testing.assert_allclose(long_, np.pi - short, atol=1e-9)  # S³ angle: π − the short one
    assert long_ > short  # a·b > 0 here: flipping b would be the long way
    stage = REG.figures["part2/frame_pairs"].stage(0)
    np.testing.assert_allclose(centres(stage, "minus_b"), [m.STILL_C - m.STILL_R * m.STILL_B[1:]], atol=1e-9)


# ------------------------------------------------------------------------------------------ log_ball


def test_log_ball_line_has_radius_half_theta():
    m = module("part2/log_ball")
    theta, q, x = m.log_line()
    r = np.linalg.norm(x, axis=1)
    first = theta <= 2 * np.pi
    np.testing.assert_allclose(r[first], theta[first] / 2, atol=1e-9)  # |log q| = θ/2
    np.testing.assert_allclose(r[~first], 2 * np.pi - theta[~first] / 2, atol=1e-9)
    assert np.all((r <= np.pi / 2 + 1e-9) == (q[:, 0] >= -1e-12))  # the northern hemisphere fills radius π/2
    np.testing.assert_allclose(quaternion.exp(x), q, atol=1e-9)


def test_log_ball_rotation_vectors_and_glued_antipodes_are_the_same_rotations():
    m = module("part2/log_ball")
    q = m.path_quaternions()
    pieces = m.rotvec_pieces(q)
    assert len(pieces) == 2
    for x in pieces:
        assert np.all(np.linalg.norm(x, axis=1) <= np.pi + 1e-9)
    inner = np.concatenate([x[np.abs(np.linalg.norm(x, axis=1) - np.pi) > 1e-9] for x in pieces])
    same_rotation(quaternion.from_rotvec(inner), q[np.abs(q[:, 0]) > 1e-9], atol=1e-9)
    ((exit_, entry),) = m.crossing(q)
    assert np.isclose(np.linalg.norm(exit_), np.pi)
    np.testing.assert_allclose(entry, -exit_, atol=1e-12)
    same_rotation(quaternion.from_rotvec(exit_), quaternion.from_rotvec(entry))
    stage = REG.figures["part2/log_ball"].stage(1)
    glued = centres(stage, "glued").reshape(-1, 2, 3)
    assert len(glued) == 1 + len(m.GLUED)
    for a, b in glued:
        np.testing.assert_allclose(np.linalg.norm(a), np.pi, atol=1e-9)
        np.testing.assert_allclose(b, -a, atol=1e-9)
        same_rotation(quaternion.from_rotvec(a), quaternion.from_rotvec(b))
        np.testing.assert_allclose(projections.antipode_on_boundary(a), b, atol=1e-9)


def test_log_ball_station_labels_sit_at_their_angles():
    """θ = π at +π/2 n̂, 2π (q = −1) at |x| = π, 3π at −π/2 n̂: the labels are on the side of their point."""
    m = module("part2/log_ball")
    stage = REG.figures["part2/log_ball"].stage(0)
    where = {r"$\theta=\pi$": np.pi, r"$\theta=3\pi$: 1½ turns": 3 * np.pi}
    for text, theta in where.items():
        x = projections.log_ball(quaternion.from_axis_angle(m.LINE_AXIS, theta))
        np.testing.assert_allclose(np.linalg.norm(x), np.pi / 2, atol=1e-12)
        (lab,) = [lab for lab in stage.labels if lab.text == text]
        at = np.asarray(lab.at)
        assert np.linalg.norm(at - x) < 0.5 and (at @ m.LINE_AXIS) * (x @ m.LINE_AXIS) > 0
    x = projections.log_ball(quaternion.from_axis_angle(m.LINE_AXIS, 2 * np.pi - 1e-9))
    np.testing.assert_allclose(x, np.pi * m.LINE_AXIS, atol=1e-6)  # 2π: out at the boundary, q = −1


def test_log_ball_minus_one_is_the_whole_boundary():
    m = module("part2/log_ball")
    stage = REG.figures["part2/log_ball"].stage(0)
    for c in centres(stage, "minus_one"):
        assert np.isclose(np.linalg.norm(c), np.pi)
        np.testing.assert_allclose(projections.exp_ball(c), [-1, 0, 0, 0], atol=1e-12)
    assert m.LINE_AXIS @ centres(stage, "minus_one")[0] > 0


# ------------------------------------------------------------------------------------------ knot_quaternion_map


@pytest.mark.parametrize("name", ["frenet", "parallel", "geodesic"])
def test_knot_frame_curves_are_the_framings_quaternions(name):
    m = module("part2/knot_quaternion_map")
    fr = m.framing(name)
    q = fr.q
    np.testing.assert_allclose(quaternion.norm(q), 1.0, atol=1e-12)
    assert np.all(np.sum(q[1:] * q[:-1], axis=1) > 0.9)  # sign-continuous (and finely sampled)
    np.testing.assert_allclose(quaternion.to_matrix(q), fr.frames, atol=1e-9)
    np.testing.assert_allclose(fr.frames[:, :, 0], m.KNOT.tangent(m.T), atol=1e-6)  # T is the knot's tangent
    # The pieces drawn in the balls are the vector parts of q, in the ball of q0's sign.
    pieces = m.frame_curve(name)
    assert len(pieces) > 1 and {s for _, s in pieces} == {1.0, -1.0}  # it does cross q0 = 0
    drawn = []
    for pts, s in pieces:
        x = (pts - m.centre(s)) / m.R
        assert np.all(np.linalg.norm(x, axis=1) <= 1 + 1e-9)
        keep = np.abs(np.linalg.norm(x, axis=1) - 1) > 1e-9  # drop crossing points (on the boundary)
        drawn.append(np.column_stack([s * np.sqrt(1 - np.sum(x[keep] ** 2, axis=1)), x[keep]]))
    np.testing.assert_allclose(np.concatenate(drawn), q[np.abs(q[:, 0]) > 1e-9], atol=1e-9)
    stage = REG.figures["part2/knot_quaternion_map"].stage(m.FRAMINGS.index(name))
    c = centres(stage, "crossing").reshape(-1, 2, 3)
    assert len(c) == len(pieces) - 1
    for a, b in c:  # one marker on each ball, at the same boundary point of both
        a, b = (a, b) if np.linalg.norm(a - m.NORTH_C) < np.linalg.norm(b - m.NORTH_C) else (b, a)
        np.testing.assert_allclose(a - m.NORTH_C, b - m.SOUTH_C, atol=1e-9)
        assert np.isclose(np.linalg.norm(a - m.NORTH_C), m.R)


@pytest.mark.parametrize("name", ["frenet", "parallel", "geodesic"])
def test_knot_frame_curve_is_coloured_by_hemisphere_and_its_crossings_are_numbered(name):
    m = module("part2/knot_quaternion_map")
    stage = REG.figures["part2/knot_quaternion_map"].stage(m.FRAMINGS.index(name))
    tubes = named(stage, "frame_curve")
    pieces = m.frame_curve(name)
    assert len(tubes) == len(pieces)
    for tube, (_pts, s) in zip(tubes, pieces, strict=True):
        assert tube.material == ("north" if s > 0 else "south")  # warm in the north ball, cool in the south
        inside = np.linalg.norm(np.asarray(tube.mesh.vertices) - m.centre(s), axis=1)
        assert inside.max() <= m.R + 0.031
    # The crossings are where q0 changes sign, found here independently on the sampled path: the zero of q0
    # on the chord between two samples of opposite sign, its vector part normalised.
    q = m.framing(name).q
    i = np.flatnonzero(np.sign(q[1:, 0]) != np.sign(q[:-1, 0]))
    t = q[i, 0] / (q[i, 0] - q[i + 1, 0])
    v = (1 - t)[:, None] * q[i, 1:] + t[:, None] * q[i + 1, 1:]
    np.testing.assert_allclose(m.crossings(name), v / np.linalg.norm(v, axis=1, keepdims=True), atol=1e-12)
    numbers = [lab for lab in stage.labels if lab.text.isdigit()]
    assert sorted(int(lab.text) for lab in numbers) == sorted(2 * list(range(1, len(i) + 1)))
    for lab in numbers:  # each number sits just outside its crossing, once per ball
        x = m.crossings(name)[int(lab.text) - 1]
        d = min(np.linalg.norm(np.asarray(lab.at) - (c + (m.R + 0.2) * x)) for c in (m.NORTH_C, m.SOUTH_C))
        assert d < 1e-9
    assert not named(stage, "arrow")  # nothing that reads as "maps to"


def test_knot_framings_close_as_described():
    m = module("part2/knot_quaternion_map")
    frenet, pt, geo = (m.framing(n).q for n in m.FRAMINGS)
    np.testing.assert_allclose(frenet[-1], -frenet[0], atol=1e-9)  # the same frame, the antipodal quaternion
    np.testing.assert_allclose(geo[-1], geo[0], atol=1e-9)
    assert abs(m.closing_angle("parallel")) > np.radians(5)
    assert abs(m.closing_angle("frenet")) < 1e-6 and abs(m.closing_angle("geodesic")) < 1e-6
    # Parallel transport does not spin about T: each step's relative rotation (in the frame's own axes) has
    # almost no component along T, while Frenet's spins at the torsion's rate.
    def spin_about_t(name):
        f = m.framing(name).frames
        rel = quaternion.from_matrix(np.einsum("nji,njk->nik", f[:-1], f[1:]))
        return np.abs(rel[:, 1]).max() / np.linalg.norm(rel[:, 1:], axis=1).max()

    assert spin_about_t("parallel") < 1e-3 < 0.1 < spin_about_t("frenet")


# ------------------------------------------------------------------------------------------ splines


def _tangent_turn(q, i):
    """Angle (radians) between the one-sided finite-difference velocities of q (m, 4) at sample i."""
    before, after = q[i] - q[i - 1], q[i + 1] - q[i]
    c = before @ after / (np.linalg.norm(before) * np.linalg.norm(after))
    return float(np.arccos(np.clip(c, -1, 1)))


@pytest.mark.parametrize("k", range(5))
def test_splines_pass_through_their_keys_where_the_method_interpolates(k):
    m = module("part2/splines")
    sp = m.spline(k)
    _, _, interpolates, _, _ = m.METHODS[k]
    np.testing.assert_allclose(quaternion.norm(sp.q), 1.0, atol=1e-12)
    hit = np.abs(np.sum(sp.q[sp.key_index] * m.KEYS, axis=1))
    np.testing.assert_allclose(hit[[0, -1]], 1.0, atol=1e-12)  # every scheme starts and ends at the end keys
    if interpolates:
        np.testing.assert_allclose(hit, 1.0, atol=1e-12)
    else:
        assert np.all(hit[1:-1] < 1 - 1e-4)  # Kim-Kim-Shin approximates the inner keys


def test_splines_continuity_shows_at_the_zoomed_key():
    """What the magnified view claims: slerp (and lerp) turn a corner at the key, squad and Bézier do not
    (C¹: the turn shrinks with the step), Kim-Kim-Shin misses the key but is smooth (C²)."""
    m = module("part2/splines")
    i = m.ZOOM_KEY * m.SAMPLES
    fine = {k: m.METHODS[k][1](m.KEYS, 8 * m.SAMPLES) for k in range(5)}
    turns = {k: _tangent_turn(fine[k].q, 8 * i) for k in range(5)}
    assert turns[0] > np.radians(30) and turns[4] > np.radians(30)  # corners
    for k in (1, 2, 3):
        assert turns[k] < np.radians(1.5)
    # C² for Kim-Kim-Shin: the second difference is continuous across the key; squad's jumps.
    def jump2(q, j):
        d2a = q[j] - 2 * q[j - 1] + q[j - 2]
        d2b = q[j + 2] - 2 * q[j + 1] + q[j]
        return np.linalg.norm(d2b - d2a) / np.linalg.norm(d2a)
    assert jump2(fine[3].q, 8 * i) < 0.05 < jump2(fine[1].q, 8 * i)
    # The key the view magnifies is the one Kim-Kim-Shin misses by most of the inner keys... and the miss shows.
    miss = np.linalg.norm(m.spline(3).q[i, 1:] - m.KEY_POINTS[m.ZOOM_KEY])
    assert 0.3 * m.ZOOM_R < miss < m.ZOOM_R


def test_splines_zoom_is_a_magnified_copy():
    m = module("part2/splines")
    stage = REG.figures["part2/splines"].stage(0)
    np.testing.assert_allclose(centres(stage, "key"), m.BALL_C + m.R * m.KEY_POINTS, atol=1e-9)
    (zk,) = centres(stage, "zoom_key")
    np.testing.assert_allclose(zk, m.ZOOM_C, atol=1e-9)
    for k in (0, 1, 2, 3):
        x = projections.ball(m.spline(k).q)[0]
        (tube,) = named(stage, f"spline{k}")
        assert near(m.BALL_C + m.R * x, np.asarray(tube.mesh.vertices), tol=0.023)
        pieces = m.zoom_pieces(x)
        assert pieces, k  # every drawn curve passes through the magnified neighbourhood
        for p in pieces:  # back to the ball: points of the curve within ZOOM_R of the key
            back = m.KEY_POINTS[m.ZOOM_KEY] + (p - m.ZOOM_C) / (m.R * m.ZOOM)
            assert np.all(np.linalg.norm(back - m.KEY_POINTS[m.ZOOM_KEY], axis=1) <= m.ZOOM_R + 1e-12)
            assert np.abs(back[:, None] - x[None]).sum(axis=-1).min(axis=1).max() < 1e-12


def test_splines_rails_are_arc_length_at_equal_parameter_steps():
    m = module("part2/splines")
    lengths = []
    for k in range(5):
        q = m.spline(k).q
        # Independent arc length: the chord 2 sin(φ/2) = |Δq| inverted, φ = 2 arcsin(|Δq|/2).
        phi = 2 * np.arcsin(np.linalg.norm(np.diff(q, axis=0), axis=1) / 2)
        lengths.append(np.concatenate([[0], np.cumsum(phi)]))
    scale = m.RAIL_LENGTH / max(s[-1] for s in lengths)
    for k in range(5):
        t, s, s_keys = m.rail_positions(k)
        np.testing.assert_allclose(np.diff(t), m.BEAD_EVERY / m.SAMPLES)  # equal parameter steps
        np.testing.assert_allclose(s, scale * lengths[k][:: m.BEAD_EVERY], atol=1e-9)
        np.testing.assert_allclose(s_keys, scale * lengths[k][m.spline(k).key_index], atol=1e-9)
    # slerp and lerp run the same arcs: their keys land at the same places; slerp's beads are evenly spaced
    # within a segment, lerp's gaps at the keys are smaller than mid-segment by cos²(Ω/2) (closed form).
    _, s0, k0 = m.rail_positions(0)
    _, s4, k4 = m.rail_positions(4)
    np.testing.assert_allclose(k0, k4, atol=1e-9)
    per = m.SAMPLES // m.BEAD_EVERY
    omega = np.arccos(np.abs(np.sum(m.KEYS[1:] * m.KEYS[:-1], axis=1)))
    for i in range(len(m.KEYS) - 1):
        g0 = np.diff(s0[i * per:(i + 1) * per + 1])
        np.testing.assert_allclose(g0, g0[0], rtol=1e-6)
        # lerp: φ(u) = Ω/2 + atan((2u − 1) tan(Ω/2)); the first and the middle gap in closed form.
        u = np.arange(per + 1) / per
        phi = omega[i] / 2 + np.arctan((2 * u - 1) * np.tan(omega[i] / 2))
        g4 = np.diff(s4[i * per:(i + 1) * per + 1])
        np.testing.assert_allclose(g4 / g4.sum(), np.diff(phi) / omega[i], atol=1e-9)
        assert g4[0] < 0.9 * g4[per // 2]
    stage = REG.figures["part2/splines"].stage(1)
    for k in range(5):
        got = centres(stage, f"bead{k}")
        np.testing.assert_allclose(got, m.rail_origin(k) + m.rail_positions(k)[1][:, None] * m.RIGHT, atol=1e-9)


# ------------------------------------------------------------------------------------------ hopf_fibration


@pytest.mark.parametrize("step", range(3))
def test_hopf_fibres_sit_over_their_base_points(step):
    m = module("part2/hopf_fibration")
    p, _ = m.base_points(step)
    q, x = m.fibres(step)
    back = projections.inverse_stereographic(x)
    np.testing.assert_allclose(back, q, atol=1e-9)
    for pk, bk in zip(p, hopf.hopf(back), strict=True):
        np.testing.assert_allclose(bk, np.broadcast_to(pk / np.linalg.norm(pk), bk.shape), atol=1e-9)
    stage = REG.figures["part2/hopf_fibration"].stage(step)
    tubes = named(stage, "fibre")
    assert len(tubes) == len(p)
    for xk, tube in zip(x, tubes, strict=True):
        assert near(xk @ m.M.T, np.asarray(tube.mesh.vertices), tol=0.051)
        assert tube.look.colour == resolve(tube.material).colour
    np.testing.assert_allclose(centres(stage, "base"), m.BASE_AT + 1.01 * m.BASE_R * p @ m.M.T, atol=1e-9)


def test_hopf_fibres_link_once():
    m = module("part2/hopf_fibration")
    _, x = m.fibres(0)
    assert np.isclose(abs(hopf.linking_number(x[0], x[1])), 1.0, atol=1e-6)
    p, which = m.base_points(2)
    _, x = m.fibres(2)
    firsts = [int(np.flatnonzero(which == j)[0]) for j in range(3)]
    links = [hopf.linking_number(x[a], x[b]) for a in firsts for b in firsts if a < b]
    links.append(hopf.linking_number(x[firsts[2]], x[firsts[2] + 1]))  # two fibres of the same torus
    np.testing.assert_allclose(np.abs(links), 1.0, atol=1e-6)
    assert len({np.sign(v) for v in links}) == 1  # and always with the same orientation


def test_hopf_step1_fibres_are_circles_and_one_pierces_the_others_disc_once():
    m = module("part2/hopf_fibration")
    _, x = m.fibres(0)
    a, b = x[0] @ m.M.T, x[1] @ m.M.T
    for curve in (a, b):  # round circles (stereographic projection keeps circles): planar, equidistant
        c, n, r = m.circle_of(curve)
        np.testing.assert_allclose((curve - c) @ n, 0.0, atol=1e-9)
        np.testing.assert_allclose(np.linalg.norm(curve - c, axis=1), r, atol=1e-9)
    (p,) = m.piercings(a, b)
    c, n, r = m.circle_of(a)
    assert abs((p - c) @ n) < 1e-9 and np.linalg.norm(p - c) < r
    seg = np.linalg.norm(np.diff(b, axis=0), axis=1).max()
    assert np.linalg.norm(b - p, axis=1).min() < seg  # the point is on fibre b
    assert np.isclose(abs(hopf.linking_number(a, b)), 1.0, atol=1e-6)  # one piercing = linking number ±1
    _, cb_n, rb = m.circle_of(b)
    assert rb > 0.8 and abs(n @ cb_n) < 0.9  # large, and not seen as one circle behind the other
    stage = REG.figures["part2/hopf_fibration"].stage(0)
    np.testing.assert_allclose(centres(stage, "piercing"), [p], atol=1e-9)
    assert len(named(stage, "spanning_disc")) == 1


def test_hopf_tori_have_one_hue_each():
    import colorsys

    from pipeline.palette import linear_to_srgb
    m = module("part2/hopf_fibration")
    stage = REG.figures["part2/hopf_fibration"].stage(2)
    _, which = m.base_points(2)
    hues = [colorsys.rgb_to_hls(*linear_to_srgb(np.array(t.look.colour)))[0] for t in named(stage, "fibre")]
    hues = np.array(hues)
    for j, h in enumerate(m.HUES):
        d = np.abs((hues[which == j] - h + 0.5) % 1 - 0.5)
        assert d.max() < 0.02  # a torus's fibres share its hue ...
    spread = [abs((a - b + 0.5) % 1 - 0.5) for a, b in itertools.combinations(m.HUES, 2)]
    assert min(spread) > 0.2  # ... and the three tori's hues are far apart


def test_hopf_fibres_over_a_latitude_lie_on_its_torus():
    m = module("part2/hopf_fibration")
    p, which = m.base_points(1)
    _, x = m.fibres(1)
    rho = np.hypot(x[..., 1], x[..., 2])  # distance from the x axis, the tori's common axis
    f = hopf.torus_of_fibres(m.LATITUDES[1], 4, m.SAMPLES)
    r_all = np.hypot(f[..., 1], f[..., 2])
    major, minor = (r_all.max() + r_all.min()) / 2, (r_all.max() - r_all.min()) / 2
    np.testing.assert_allclose(np.hypot(rho - major, x[..., 0]), minor, atol=1e-9)
    np.testing.assert_allclose(m.M @ [1.0, 0, 0], [0, 0, -1])  # drawn with that axis vertical
    assert np.isclose(np.linalg.det(m.M), 1.0)


# ------------------------------------------------------------------------------------------ other_projections


def test_other_projections_lines_and_circles():
    m = module("part2/other_projections")
    theta, q = m.rotation_line()
    np.testing.assert_allclose(projections.stereographic(q), np.tan(theta / 4)[:, None] * m.AXIS, atol=1e-12)
    np.testing.assert_allclose(projections.gnomonic(q), np.tan(theta / 2)[:, None] * m.AXIS, atol=1e-12)
    # The slerp's great circle: stereographically a round circle, gnomonically a straight line.
    g = m.great_circle(np.linspace(0, 2 * np.pi, 200, endpoint=False))
    np.testing.assert_allclose(np.linalg.norm(g, axis=1), 1.0, atol=1e-12)
    x = projections.stereographic(g)
    # circumcircle of three of the points (closed form), then every point is on it
    a, b, c = x[0], x[70], x[140]
    ab, ac = b - a, c - a
    w = np.cross(ab, ac)
    centre = a + (np.cross(w, ab) * (ac @ ac) + np.cross(ac, w) * (ab @ ab)) / (2 * w @ w)
    np.testing.assert_allclose(np.linalg.norm(x - centre, axis=1), np.linalg.norm(a - centre), atol=1e-9)
    np.testing.assert_allclose((x - centre) @ (w / np.linalg.norm(w)), 0.0, atol=1e-9)
    line = m.gnomonic_circle()
    sv = np.linalg.svd(line - line.mean(axis=0), compute_uv=False)
    assert sv[1] < 1e-9 * sv[0]  # collinear
    assert np.linalg.norm(line, axis=1).max() <= m.LIMIT
    for qq in (m.QA, m.QB):  # the slerp's ends lie on both images
        assert np.linalg.norm(x - projections.stereographic(qq), axis=1).min() < 0.05
        d = projections.gnomonic(qq) - line[0]
        u = (line[-1] - line[0]) / np.linalg.norm(line[-1] - line[0])
        assert np.linalg.norm(d - (d @ u) * u) < 1e-9 and np.linalg.norm(projections.gnomonic(qq)) < m.LIMIT
    np.testing.assert_allclose(quaternion.norm(m.slerp_arc()), 1.0, atol=1e-12)
    stage = REG.figures["part2/other_projections"].stage(0)
    keys = centres(stage, "key")
    expect = np.concatenate([m.STEREO_C + projections.stereographic(np.array([m.QA, m.QB])),
                             m.GNOMON_C + projections.gnomonic(np.array([m.QA, m.QB]))])
    np.testing.assert_allclose(keys, expect, atol=1e-9)


@pytest.mark.parametrize("fig_id", ["part2/rotation_line", "part2/splines", "part2/knot_quaternion_map",
                                    "part2/hopf_fibration"])
def test_multi_step_figures_keep_one_view(fig_id):
    spec = REG.figures[fig_id]
    stages = [spec.stage(k) for k in range(spec.steps)]
    for aspect in (16 / 9, 4 / 3):
        assert len({s.placed_camera(aspect).origin for s in stages}) == 1
