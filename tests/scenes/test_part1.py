"""Part I figures: the geometry each scene builds agrees with the mathematics it shows."""

import numpy as np
import pytest

from pipeline.algebra import complex2d, quaternion
from pipeline.figures import discover

REG = discover()
PART1 = {
    "part1/frames_2d": 3, "part1/euler_axis": 3, "part1/belt_trick": 6, "part1/half_angle": 1,
    "part1/frame_evolution_2d": 4, "part1/rotations_s1": 3, "part1/identity_frame": 1,
    "part1/composition": 1, "part1/quaternion_sign": 1, "part1/quaternion_intuition": 4,
    "part1/circle_in_s3": 3, "part1/sign_continuity": 2,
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
        if abs(t.max() - length) < tol and abs(t.min()) < tol and radial.max() < max(0.2 * length, 0.1):
            return True
    return False


W, H = 960, 540  # the draft image, where the lint measures


def placed(fig_id, step=0):
    stage = REG.figures[fig_id].stage(step)
    return stage, stage.placed_camera(W / H)


def length_share(cam, start, end):
    """Projected length of the segment start-end over its length seen square-on at its midpoint's depth."""
    a, b = np.asarray(start, float), np.asarray(end, float)
    uv = cam.project(np.array([a, b, (a + b) / 2]), W, H)
    f = (W / 2) / np.tan(np.radians(cam.fov) / 2)
    return np.linalg.norm(uv[1, :2] - uv[0, :2]) / (f * np.linalg.norm(b - a) / uv[2, 2])


def arc_area_share(cam, axis, centre, start, angle, radius=0.5, n=64):
    """Projected area of the sector of an angle arc over its true area (each fan triangle at its own depth)."""
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    s = np.asarray(start, float) - (np.asarray(start, float) @ axis) * axis
    s /= np.linalg.norm(s)
    phi = np.linspace(0, angle, n)
    rim = centre + radius * (np.cos(phi)[:, None] * s + np.sin(phi)[:, None] * np.cross(axis, s))
    f = (W / 2) / np.tan(np.radians(cam.fov) / 2)
    got = want = 0.0
    for p, q in zip(rim[:-1], rim[1:], strict=True):
        uv = cam.project(np.array([centre, p, q, (centre + p + q) / 3]), W, H)
        (x0, y0), (x1, y1), (x2, y2) = uv[:3, :2]
        got += abs((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)) / 2
        want += np.linalg.norm(np.cross(p - centre, q - centre)) / 2 * (f / uv[3, 2]) ** 2
    return got / want


@pytest.mark.parametrize("fig_id", [f for f, n in PART1.items() if n > 1 and f != "part1/belt_trick"])  # belt: own test
def test_multi_step_part1_figures_keep_one_camera(fig_id):
    """Every step of a figure is seen from the one placed camera, at every preset's aspect."""
    spec = REG.figures[fig_id]
    for aspect in (16 / 9, 4 / 3):
        cams = {spec.stage(k).placed_camera(aspect) for k in range(spec.steps)}
        assert len(cams) == 1, f"{fig_id}: {len(cams)} different cameras at aspect {aspect:.2f}"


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
    # Every labelled arrow reads from the shared camera (none points at it), and so does the θ arc.
    cam = stage.placed_camera(W / H)
    for v in [*frame.T, m.AXIS]:
        assert length_share(cam, np.zeros(3), v) > 0.45
    assert arc_area_share(cam, m.AXIS, m.ARC_CENTRE, m.START, m.ANGLES[step]) > 0.6


def _named(stage, name):
    return [sh for sh in stage.objects if sh.name == name]


@pytest.mark.parametrize("step", range(6))
def test_belt_trick_plates_fixed_and_paths_closed_or_ending_at_minus_one(step):
    m = module("part1/belt_trick")
    for k, end in ((2, [1.0, 0, 0, 0]), (1, [-1.0, 0, 0, 0])):
        b = m.belt_state(step, k)
        np.testing.assert_allclose(b.q[0], [1, 0, 0, 0], atol=1e-12)
        np.testing.assert_allclose(b.q[-1], end, atol=1e-8)  # the 4π path is a loop, the 2π one ends at -1
        np.testing.assert_allclose(np.linalg.norm(b.q, axis=1), 1.0, atol=1e-12)
        for i in (0, -1):  # both ends of the ribbon: the plates' frame
            np.testing.assert_allclose(b.frames[i], np.eye(3), atol=1e-8)
    # The plates (position and orientation) and both ends of each drawn ribbon are the same at every step.
    first, this = REG.figures["part1/belt_trick"].stage(0), REG.figures["part1/belt_trick"].stage(step)
    for a, b in zip(_named(first, "plate"), _named(this, "plate"), strict=True):
        np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)
    for k in (1, 2):
        b0, b1 = m.belt_state(0, k), m.belt_state(step, k)
        for i in (0, -1):
            np.testing.assert_allclose(b1.points[i], b0.points[i], atol=1e-9)
            np.testing.assert_allclose(b1.frames[i], b0.frames[i], atol=1e-8)


@pytest.mark.parametrize("step", range(6))
def test_belt_trick_drawn_ribbon_width_is_perpendicular_to_its_tangent(step):
    """W from the drawn mesh (its edge points are centre ± width/2 W), T from the drawn centreline."""
    from pipeline.algebra.curves import finite_difference_derivatives

    m = module("part1/belt_trick")
    stage = REG.figures["part1/belt_trick"].stage(step)
    ribbons = _named(stage, "belt")
    assert len(ribbons) == 2
    for k, shape in zip((1, 2), ribbons, strict=True):
        b = m.belt_state(step, k)
        centre = m.ORIGINS[k] + b.points
        v = np.asarray(shape.mesh.vertices)
        # every sample's cross-section: the mesh vertices nearest the sample, split by side
        d1 = finite_difference_derivatives(centre, b.u * m.belts.LENGTH)[0]
        t = d1 / np.linalg.norm(d1, axis=1)[:, None]
        nearest = np.linalg.norm(v[None, ::7] - centre[::40, None], axis=2).min(axis=1)
        assert nearest.max() < 0.6 * m.WIDTH  # the mesh follows this centreline
        h = m.belts.LENGTH / (len(centre) - 1)
        for i in range(0, len(centre), 10):
            rel = v - centre[i]
            near = (np.abs(rel @ t[i]) < h / 3) & (np.linalg.norm(rel, axis=1) < m.WIDTH)
            section = rel[near]  # the cross-section through sample i
            assert len(section) >= 4
            w = np.linalg.svd(section - section.mean(axis=0))[2][0]  # its long direction: the width
            assert abs(w @ t[i]) < 1e-3


@pytest.mark.parametrize("step", range(6))
def test_belt_trick_ball_paths_are_the_drawn_frames(step):
    """The path drawn in each pair of balls is the drawn belt's q: its point for the frame at u is
    sin(θ/2) n̂ = (q1, q2, q3) in the ball of q0's sign, scaled and placed; the end marker is q(1)."""
    from pipeline.algebra import projections

    m = module("part1/belt_trick")
    stage = REG.figures["part1/belt_trick"].stage(step)
    tubes = _named(stage, "frame path")
    verts = np.concatenate([np.asarray(t.mesh.vertices) for t in tubes])
    paths = []
    for k in (1, 2):
        b = m.belt_state(step, k)
        x, sign = projections.ball(b.q)
        north, south = m.balls(k)
        paths.append(np.where(sign[:, None] >= 0, north, south) + m.BALL_RADIUS * x)
        ends = [sh for sh in _named(stage, "path end")
                if np.linalg.norm(sh.mesh.vertices.mean(0) - (north if b.q[-1, 0] > 0 else south)) < 1e-9]
        assert len(ends) == 1  # a bead on q(1): the ball centre of its sign
    world = np.concatenate(paths)
    r = m.PATH_RADIUS
    # every frame of the belt lies inside the drawn tube, and every tube vertex is within the tube
    # radius of one of the belt's frames: the drawn path is the belt's q, and nothing else
    from scipy.spatial import cKDTree

    inside = cKDTree(verts).query(world)[0]
    assert inside.max() <= r + 1e-6
    around = cKDTree(world).query(verts)[0]
    assert around.max() < r + 3e-3
    # the 2π path ends at the centre of its southern ball (q = -1); the 4π loop at q = 1
    b1, b2 = m.belt_state(step, 1), m.belt_state(step, 2)
    assert b1.q[-1, 0] < -0.999999 and b2.q[-1, 0] > 0.999999


@pytest.mark.parametrize("step", range(6))
def test_belt_trick_ribbon_keeps_clear_of_itself(step):
    """Non-neighbouring parts of the drawn ribbon (surface points across its width and thickness)
    stay further apart than its thickness, at every step."""
    from scipy.spatial import cKDTree

    m = module("part1/belt_trick")
    for k in (1, 2):
        b = m.belt_state(step, k)
        N, B = b.frames[:, :, 1], b.frames[:, :, 2]
        surf = np.concatenate([b.points + a * N + c * B for a in np.linspace(-m.WIDTH / 2, m.WIDTH / 2, 5)
                               for c in (-m.THICKNESS / 2, m.THICKNESS / 2)])
        idx = np.tile(np.arange(len(b.points)), 10)
        h = m.belts.LENGTH / (len(b.points) - 1)
        pairs = cKDTree(surf).query_pairs(2 * m.WIDTH, output_type="ndarray")
        far = np.abs(idx[pairs[:, 0]] - idx[pairs[:, 1]]) * h > 3 * m.WIDTH
        gap = np.min(np.linalg.norm(surf[pairs[far, 0]] - surf[pairs[far, 1]], axis=1), initial=np.inf)
        assert gap > m.THICKNESS


def test_belt_trick_camera_is_one_fixed_view():
    spec = REG.figures["part1/belt_trick"]
    for aspect in (16 / 9, 4 / 3):
        cams = {spec.stage(k).placed_camera(aspect) for k in range(spec.steps)}
        assert len(cams) == 1


def test_half_angle_points_give_one_frame():
    m = module("part1/half_angle")
    ab, minus = m.half_angle_points()
    r = complex2d.frame_matrix_from_angle(m.THETA)
    np.testing.assert_allclose(complex2d.frame_matrix(ab), r, atol=1e-14)
    np.testing.assert_allclose(complex2d.frame_matrix(minus), r, atol=1e-14)
    # The two turns drawn at the frame are the doubled angles of the points: θ and θ + 360°, and both end
    # on the drawn T̂ (cos, sin of either turn is T).
    turn_p, turn_m = m.doubled_angles()
    assert np.isclose(turn_p, m.THETA) and np.isclose(turn_m, m.THETA + 2 * np.pi)
    for turn in (turn_p, turn_m):
        np.testing.assert_allclose([np.cos(turn), np.sin(turn)], r[:, 0], atol=1e-12)
    # The radius lines run from the circle's centre to each point.
    stage = REG.figures["part1/half_angle"].stage(0)
    c = np.append(m.CIRCLE_AT, 0.0)
    for mat, point in (("north", ab), ("south", minus)):
        ends = [v for v in tips(stage, mat) if np.allclose(v.mean(axis=0)[:2], c[:2] + point / 2, atol=0.02)]
        assert ends, f"no {mat} radius line from the centre to {point}"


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
    # The arcs drawn are the unwrapped turns: θ = ∫κ at the frame, half of it on S¹.
    theta, half_turn = m.turned(step)
    assert np.isclose(theta, turned, atol=1e-5) and np.isclose(half_turn, turned / 2, atol=1e-5)


@pytest.mark.parametrize("step", range(3))
def test_rotations_s1_multiplication_adds_angles(step):
    m = module("part1/rotations_s1")
    pts = m.points(step)
    np.testing.assert_allclose(np.linalg.norm(pts, axis=1), 1, atol=1e-14)
    angles = np.unwrap(np.arctan2(pts[:, 1], pts[:, 0]))
    np.testing.assert_allclose(np.diff(angles), np.radians(50.0), atol=1e-12)
    # The frame drawn is R2 of the latest point: its T̂ is at twice the point's angle (θ for the frame,
    # θ/2 on S¹); the frame has turned twice as far as the point since the start.
    stage = REG.figures["part1/rotations_s1"].stage(step)
    t_hat = np.array([np.cos(2 * angles[-1]), np.sin(2 * angles[-1]), 0.0])
    f = np.append(m.FRAME_AT, 0.0)
    assert has_arrow(stage, f, f + 0.85 * t_hat, "T")
    assert np.isclose(2 * (angles[-1] - angles[0]), np.radians(100.0) * (step + 1))


def test_identity_frame_is_one_rotation_about_n():
    m = module("part1/identity_frame")
    f = m.frame()
    skew = f - f.T
    axis = np.array([skew[2, 1], skew[0, 2], skew[1, 0]]) / (2 * np.sin(m.THETA))
    np.testing.assert_allclose(axis, m.AXIS, atol=1e-12)
    assert np.isclose(np.arccos((np.trace(f) - 1) / 2), m.THETA)
    # No labelled arrow points at the camera (the identity's x̂ ŷ ẑ, M's columns, n̂), nor is θ's arc edge-on.
    stage, cam = placed("part1/identity_frame")
    for o, v in [*((m.LEFT, e) for e in np.eye(3)), *((m.RIGHT, c) for c in f.T), (m.RIGHT, m.AXIS)]:
        assert length_share(cam, o, o + v) > 0.5
    start = np.cross(m.AXIS, [1.0, 0.0, 0.0])
    assert arc_area_share(cam, m.AXIS, m.RIGHT + 0.3 * m.AXIS, start, m.THETA) > 0.5


def test_composition_in_turn_equals_the_product():
    m = module("part1/composition")
    _, in_turn, product = m.frames()
    np.testing.assert_allclose(in_turn, product, atol=1e-14)
    stage = REG.figures["part1/composition"].stage(0)
    for col, mat in enumerate("TNB"):
        assert has_arrow(stage, m.PANELS[1], m.PANELS[1] + m.LENGTH * in_turn[:, col], mat)
        assert has_arrow(stage, m.PANELS[2], m.PANELS[2] + m.LENGTH * product[:, col], mat)


def test_composition_axis_and_angle_are_scipys_and_every_turn_reads():
    """q₂ q₁'s axis n̂ and angle θ are scipy's composition (R₂ * R₁: R₁ first); each panel's axis arrow,
    arc and labels (θ₁, θ₂, θ; x̂, ẑ, n̂) are its own; no product axis hides under an identity axis; every
    labelled arrow keeps >= 50% of its length on screen and every arc >= 40% of its area."""
    from scipy.spatial.transform import Rotation

    m = module("part1/composition")
    r1, r2 = Rotation.from_rotvec(m.THETA1 * m.X_HAT), Rotation.from_rotvec(m.THETA2 * m.Z_HAT)
    rotvec = (r2 * r1).as_rotvec()
    _, axis, angle = m.product()
    np.testing.assert_allclose(angle, np.linalg.norm(rotvec), atol=1e-12)
    np.testing.assert_allclose(axis, rotvec / np.linalg.norm(rotvec), atol=1e-12)
    np.testing.assert_allclose(m.frames()[2], (r2 * r1).as_matrix(), atol=1e-12)
    stage, cam = placed("part1/composition")
    texts = [lab.text for lab in stage.labels]
    for name in (r"$\theta_1$", r"$\theta_2$", r"$\theta$", r"$\hat{\mathbf{x}}$", r"$\hat{\mathbf{z}}$",
                 r"$\hat{\mathbf{n}}$"):
        assert texts.count(name) == 1, name
    assert any(f"{np.degrees(angle):.0f}" in t and "theta=" in t for t in texts)
    arcs = [s for s in stage.objects if s.role == "arc"]
    for (origin, before, after, ax, ang, start, *_), arc in zip(m.panels(), arcs, strict=True):
        assert has_arrow(stage, origin - 0.7 * ax, origin + 1.35 * ax, "axis")
        for col in before.T:  # the frame before the turn, in grey
            assert has_arrow(stage, origin, origin + m.LENGTH * col, "ghost")
        # the arc turns `start` by `ang` about `ax` (its last anchor point is the rotated start)
        centre = origin + m.ARC_LIFT * ax
        s = start - (start @ ax) * ax
        tip = centre + m.ARC_RADIUS * Rotation.from_rotvec(ang * ax).apply(s / np.linalg.norm(s))
        np.testing.assert_allclose(np.asarray(arc.anchor)[-1], tip, atol=1e-9)
        assert arc_area_share(cam, ax, centre, start, ang) > 0.4
        for col in after.T:
            assert length_share(cam, origin, origin + m.LENGTH * col) > 0.5
        assert length_share(cam, origin, origin + ax) > 0.5
    cosines = np.abs(m.frames()[2].T @ np.eye(3))
    assert cosines.max() < np.cos(np.radians(25)), "a product axis lies along an identity axis"


def test_quaternion_sign_frames_agree():
    m = module("part1/quaternion_sign")
    q, minus = m.pair()
    np.testing.assert_allclose(quaternion.to_matrix(q), quaternion.to_matrix(minus), atol=1e-15)
    np.testing.assert_allclose(minus, quaternion.from_axis_angle(m.AXIS, m.THETA + 2 * np.pi), atol=1e-14)


@pytest.mark.parametrize("step", range(4))
def test_quaternion_intuition_vector_part_is_axis_times_sin_half_angle(step):
    """q⃗ drawn in the ball is n̂ sin(θ/2) (scipy's quaternion as the oracle), along M's fixed axis."""
    from scipy.spatial.transform import Rotation

    m = module("part1/quaternion_intuition")
    theta = m.ANGLES[step]
    x, y, z, w = Rotation.from_rotvec(theta * m.AXIS).as_quat()
    np.testing.assert_allclose(m.vector_part(step), [x, y, z], atol=1e-12)
    assert np.isclose(np.linalg.norm(m.vector_part(step)), np.sin(theta / 2))
    frame = quaternion.to_matrix(m.quaternion_at(step))
    np.testing.assert_allclose(frame @ m.AXIS, m.AXIS, atol=1e-12)  # n̂ is M's axis
    stage, cam = placed("part1/quaternion_intuition", step)
    assert has_arrow(stage, m.BALL_AT, m.BALL_AT + m.R * m.vector_part(step), "north")
    for col, mat in enumerate("TNB"):
        assert has_arrow(stage, m.FRAME_AT, m.FRAME_AT + 0.9 * frame[:, col], mat)
    # q⃗ (along n̂) reads at nearly full length; the lengths grow step by step.
    assert length_share(cam, m.BALL_AT, m.BALL_AT + m.AXIS) > 0.8
    if step:
        assert np.linalg.norm(m.vector_part(step)) > np.linalg.norm(m.vector_part(step - 1))


@pytest.mark.parametrize("step", range(3))
def test_circle_in_s3_is_the_2d_half_angle_frame(step):
    """q1 = q2 = 0 turns R3(q) into the 2D frame of (a, b) = (q0, q3) about ẑ (seed: "a familiar sight"),
    and the point drawn in the balls is q's vector part (0, 0, q3) in the ball of q0's sign."""
    m = module("part1/circle_in_s3")
    q = m.rotation(step)
    np.testing.assert_allclose(q[1:3], 0.0, atol=1e-15)
    r3 = quaternion.to_matrix(q)
    np.testing.assert_allclose(r3[:2, :2], complex2d.frame_matrix([q[0], q[3]]), atol=1e-14)
    np.testing.assert_allclose(r3[2], [0, 0, 1], atol=1e-14)
    np.testing.assert_allclose(r3[:, 2], [0, 0, 1], atol=1e-14)
    # The seed's matrix, written out, with q1 = q2 = 0:
    q0, q3 = q[0], q[3]
    np.testing.assert_allclose(r3, [[q0**2 - q3**2, -2 * q0 * q3, 0], [2 * q0 * q3, q0**2 - q3**2, 0], [0, 0, 1]],
                               atol=1e-14)
    stage = REG.figures["part1/circle_in_s3"].stage(step)
    ball = m.NORTH_C if q0 >= 0 else m.SOUTH_C
    dots = [v.mean(axis=0) for v in tips(stage, "marker")]
    assert any(np.allclose(d, ball + m.R * np.array([0, 0, q3]), atol=1e-3) for d in dots)


def test_sign_continuity_naive_jumps_and_continuous_does_not():
    m = module("part1/sign_continuity")
    frames = m.frames()
    naive, cont = m.naive(), m.continuous()
    # Both are quaternions of the drawn frames (checked against scipy's matrix -> quaternion) ...
    from scipy.spatial.transform import Rotation

    ref = Rotation.from_matrix(frames).as_quat()[:, [3, 0, 1, 2]]
    for q in (naive, cont):
        np.testing.assert_allclose(np.abs(np.einsum("ij,ij->i", q, ref)), 1.0, atol=1e-9)
        np.testing.assert_allclose(quaternion.to_matrix(q), frames, atol=1e-12)
    # ... the naive ones keep q0 >= 0 and jump once to nearly the antipode, though the frames barely move ...
    assert np.all(naive[:, 0] >= 0)
    j = m.jump_index(naive)
    assert j is not None and np.linalg.norm(naive[j + 1] + naive[j]) < 0.1
    assert np.abs(frames[j + 1] - frames[j]).max() < 0.1
    # ... and the continuous ones never jump (neighbour steps small) and end in the southern hemisphere.
    steps = np.linalg.norm(np.diff(cont, axis=0), axis=1)
    assert steps.max() < 0.1 and m.jump_index(cont) is None and cont[-1, 0] < 0


def test_slide_pauli_claim_minus_i_sigma_are_i_j_k():
    """scenes/part1.md: −iσ_x, −iσ_y, −iσ_z stand in for i, j, k (σ² = +1, (−iσ)² = −1, ij = k cyclically),
    and q0 + i q1 + j q2 + k q3 as 2x2 matrices multiplies like quaternion.multiply."""
    sx = np.array([[0, 1], [1, 0]], complex)
    sy = np.array([[0, -1j], [1j, 0]])
    sz = np.array([[1, 0], [0, -1]], complex)
    one = np.eye(2)
    for s in (sx, sy, sz):
        np.testing.assert_allclose(s @ s, one)
    i, j, k = -1j * sx, -1j * sy, -1j * sz
    for u in (i, j, k):
        np.testing.assert_allclose(u @ u, -one)
    np.testing.assert_allclose(i @ j, k)
    np.testing.assert_allclose(j @ k, i)
    np.testing.assert_allclose(k @ i, j)
    rng = np.random.default_rng(5)
    q, p = rng.normal(size=(2, 4))

    def mat(x):
        return x[0] * one + x[1] * i + x[2] * j + x[3] * k

    np.testing.assert_allclose(mat(q) @ mat(p), mat(quaternion.multiply(q, p)), atol=1e-12)


def test_quaternion_sign_turns_read_from_the_camera():
    """Both frames' axes keep >= 60% of their length on screen and the 100° / 460° arcs (⟂ n̂) half their area."""
    m = module("part1/quaternion_sign")
    stage, cam = placed("part1/quaternion_sign")
    frame = quaternion.to_matrix(m.pair()[0])
    start = np.cross(m.AXIS, [1.0, 0.0, 0.0])
    for origin in (m.LEFT, m.RIGHT):
        for col in frame.T:
            assert length_share(cam, origin, origin + 0.9 * col) > 0.6
        assert arc_area_share(cam, m.AXIS, origin + 0.2 * m.AXIS, start, m.THETA) > 0.5
