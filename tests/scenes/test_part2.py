"""Part II figures: the geometry each scene builds agrees with the mathematics it shows."""

import importlib

import numpy as np
import pytest

from pipeline.algebra import hopf, projections, quaternion
from pipeline.figures import discover
from pipeline.palette import material as resolve

REG = discover()
PART2 = {
    "part2/sphere_projection": 1, "part2/rotation_line": 8, "part2/frame_pairs": 1, "part2/log_ball": 2,
    "part2/knot_quaternion_map": 3, "part2/splines": 5, "part2/hopf_fibration": 3,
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
    got = centres(stage, "interval_point")
    np.testing.assert_allclose(got, m.PANELS[0] + np.column_stack([x, 0 * x, 0 * x]), atol=1e-9)
    _, v, sign = m.s3_points()
    shapes = named(stage, "ball_point")
    np.testing.assert_allclose(centres(stage, "ball_point"), m.PANELS[2] + v, atol=1e-9)
    for s, sg in zip(shapes, sign, strict=True):  # warm in the north, cool in the south
        assert s.material == ("north" if sg > 0 else "south")


# ------------------------------------------------------------------------------------------ rotation_line


@pytest.mark.parametrize("step", range(8))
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


# ------------------------------------------------------------------------------------------ frame_pairs


def test_frame_pairs_arc_is_a_planar_ellipse_arc_through_the_origin():
    m = module("part2/frame_pairs")
    q, x, sign = m.slerp_arc()
    np.testing.assert_allclose(quaternion.norm(q), 1.0, atol=1e-12)
    np.testing.assert_allclose(x[0], m.QA[1:], atol=1e-12)
    np.testing.assert_allclose(x[-1], m.QB[1:], atol=1e-12)
    normal = m.plane_normal()
    np.testing.assert_allclose(x @ normal, 0.0, atol=1e-12)  # in the plane of the two vector parts, through 0
    # The whole great circle projects to an ellipse centred at 0: x(φ + π) = −x(φ), semi-axes 1 and MINOR.
    g = m.great_circle_points(256)
    np.testing.assert_allclose(g[128:, 1:], -g[:128, 1:], atol=1e-12)
    np.testing.assert_allclose(np.linalg.svd(g[:, 1:], compute_uv=False)[:2] / np.sqrt(128), [1.0, m.MINOR],
                               atol=1e-9)
    np.testing.assert_allclose(g[:, 1:] @ normal, 0.0, atol=1e-12)
    assert np.isclose(np.linalg.norm(g[:, 1:], axis=1).max(), 1.0, atol=1e-3)  # touches the boundary (q0 = 0)


def test_frame_pairs_stage_shows_the_frames_and_the_arc():
    m = module("part2/frame_pairs")
    f = m.strip_frames()
    np.testing.assert_allclose(f[0], quaternion.to_matrix(m.QA), atol=1e-12)
    np.testing.assert_allclose(f[-1], quaternion.to_matrix(m.QB), atol=1e-12)
    stage = REG.figures["part2/frame_pairs"].stage(0)
    np.testing.assert_allclose(centres(stage, "key"), m.BALL_C + m.R * np.array([m.QA[1:], m.QB[1:]]), atol=1e-9)
    (arc,) = named(stage, "arc")
    v = np.asarray(arc.mesh.vertices) - m.BALL_C
    assert np.abs(v @ m.plane_normal()).max() <= 0.045 + 1e-9  # the tube hugs the plane (tube radius)
    assert np.all(np.linalg.norm(v, axis=1) <= m.R + 0.046)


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


@pytest.mark.parametrize("step", range(5))
def test_splines_pass_through_their_keys_where_the_method_interpolates(step):
    m = module("part2/splines")
    sp = m.spline(step)
    _, _, interpolates, _ = m.METHODS[step]
    np.testing.assert_allclose(quaternion.norm(sp.q), 1.0, atol=1e-12)
    hit = np.abs(np.sum(sp.q[sp.key_index] * m.KEYS, axis=1))
    np.testing.assert_allclose(hit[[0, -1]], 1.0, atol=1e-12)  # every scheme starts and ends at the end keys
    if interpolates:
        np.testing.assert_allclose(hit, 1.0, atol=1e-12)
    else:
        assert np.all(hit[1:-1] < 1 - 1e-4)  # Kim-Kim-Shin approximates the inner keys
    stage = REG.figures["part2/splines"].stage(step)
    np.testing.assert_allclose(centres(stage, "key"), m.BALL_C + m.R * m.KEYS[:, 1:], atol=1e-9)
    tube = np.concatenate([np.asarray(s.mesh.vertices) for s in named(stage, "spline")])
    assert near(m.BALL_C + m.R * sp.q[:, 1:], tube, tol=0.036)
    # The ribbon flies along its frames' tangent T.
    path = m.flight(sp.q, sp.t)
    d = np.diff(path, axis=0)
    tangent = quaternion.to_matrix(sp.q)[:, :, 0]
    mid = 0.5 * (tangent[1:] + tangent[:-1])
    np.testing.assert_allclose(d / np.linalg.norm(d, axis=1, keepdims=True),
                               mid / np.linalg.norm(mid, axis=1, keepdims=True), atol=1e-12)


def test_splines_lerp_follows_the_slerp_arcs_at_another_speed():
    m = module("part2/splines")
    slerp, lerp = m.spline(0), m.spline(4)
    keys = slerp.q[slerp.key_index]
    for i in range(len(keys) - 1):
        seg = slice(slerp.key_index[i], slerp.key_index[i + 1] + 1)
        basis = np.linalg.qr(keys[i : i + 2].T)[0]  # the plane of the great circle through the two keys
        for q in (slerp.q[seg], lerp.q[seg]):
            np.testing.assert_allclose(q - (q @ basis) @ basis.T, 0.0, atol=1e-12)
        assert np.abs(lerp.q[seg] - slerp.q[seg]).max() > 1e-3  # same arc, not the same points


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
        assert near(xk @ m.M.T, np.asarray(tube.mesh.vertices), tol=0.036)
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


@pytest.mark.parametrize("fig_id", ["part2/rotation_line", "part2/splines", "part2/knot_quaternion_map"])
def test_multi_step_figures_keep_one_view(fig_id):
    spec = REG.figures[fig_id]
    stages = [spec.stage(k) for k in range(spec.steps)]
    for aspect in (16 / 9, 4 / 3):
        assert len({s.placed_camera(aspect).origin for s in stages}) == 1
