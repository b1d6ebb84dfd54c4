"""Part IV figures: the geometry each scene builds agrees with the mathematics it shows."""

import importlib

import numpy as np
import pytest

from pipeline.algebra import clifford, projections, quaternion, rotation4d
from pipeline.figures import discover

REG = discover()
PART4 = {
    "part4/reflection": 1, "part4/two_reflections": 4, "part4/spin_double_cover": 3,
    "part4/clifford_subalgebras": 1, "part4/rotation_4d": 5, "part4/pin_odd": 1,
}


def module(fig_id):
    return importlib.import_module("scenes." + fig_id.replace("/", "."))


def householder(x, n):
    """The reflection in the plane ⊥ n, written out: x − 2(x·n)n (n made unit)."""
    n = np.asarray(n, float) / np.linalg.norm(n)
    return x - 2 * (x @ n) * n


def rodrigues(axis, angle, v):
    """Rotation of v by angle about axis (right hand), independently of the pipeline."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    return v * np.cos(angle) + np.cross(k, v) * np.sin(angle) + k * (k @ v) * (1 - np.cos(angle))


def shapes_of(stage, material):
    return [s for s in stage.objects if s.material == material]


def has_arrow(stage, start, end, material, tol=1e-6):
    """Is there a shape of `material` whose vertices span exactly from `start` to `end` along the segment?"""
    start, end = np.asarray(start, float), np.asarray(end, float)
    d = end - start
    length = np.linalg.norm(d)
    d /= length
    for s in shapes_of(stage, material):
        v = np.asarray(s.mesh.vertices)
        t = (v - start) @ d
        radial = np.linalg.norm((v - start) - np.outer(t, d), axis=1)
        if abs(t.max() - length) < tol and abs(t.min()) < tol and radial.max() < 0.2 * length:
            return True
    return False


def has_marker(stage, centre, material, tol=1e-9):
    """A shape of `material` whose vertex centroid is `centre` (markers are symmetric icospheres)."""
    return any(np.linalg.norm(np.asarray(s.mesh.vertices).mean(axis=0) - centre) < tol
               for s in shapes_of(stage, material))


@pytest.mark.parametrize("fig_id,steps", sorted(PART4.items()))
def test_every_part4_figure_exists_and_builds(fig_id, steps):
    """The figure exists with its steps (tests/scenes/test_all_figures.py builds every step)."""
    spec = REG.figures[fig_id]
    assert spec.steps == steps and spec.title


# ------------------------------------------------------------------------------------------- reflection
def test_reflection_is_the_householder_reflection():
    m = module("part4/reflection")
    r = m.reflected()
    np.testing.assert_allclose(r, householder(m.X, m.NORMAL), atol=1e-14)
    assert np.isclose(np.linalg.norm(r), np.linalg.norm(m.X))
    assert np.isclose(r @ m.NORMAL, -(m.X @ m.NORMAL))  # the normal part flips
    stage = REG.figures["part4/reflection"].stage(0)
    assert has_arrow(stage, np.zeros(3), m.X, "curve")
    assert has_arrow(stage, np.zeros(3), r, m.IMAGE)
    assert has_arrow(stage, np.zeros(3), 0.75 * m.NORMAL, "axis")
    # The split x = (x·n) n + (x − (x·n) n): the first part flips, the second (in the mirror) stays.
    along, inside = m.split()
    np.testing.assert_allclose(along + inside, m.X, atol=1e-15)
    assert np.isclose(inside @ m.NORMAL, 0.0, atol=1e-15)
    assert np.linalg.norm(np.cross(along, m.NORMAL)) < 1e-15
    np.testing.assert_allclose(r, inside - along, atol=1e-14)
    assert has_arrow(stage, np.zeros(3), inside, "marker")
    assert has_arrow(stage, inside, m.X, "axis") and has_arrow(stage, inside, r, "axis")
    # The mirror plate lies in the plane through 0 perpendicular to n.
    (mirror,) = shapes_of(stage, m.MIRROR_M)
    heights = np.asarray(mirror.mesh.vertices) @ m.NORMAL
    assert np.abs(heights).max() <= 0.0075 + 1e-12


# -------------------------------------------------------------------------------------- two reflections
@pytest.mark.parametrize("step", range(4))
def test_two_reflections_rotate_by_twice_the_mirror_angle(step):
    m = module("part4/two_reflections")
    alpha = m.ALPHAS[step]
    mn, nn = m.mirrors(alpha)
    assert np.isclose(np.arccos(mn @ nn), alpha)
    once, twice, sandwiched = m.images(alpha)
    np.testing.assert_allclose(once, householder(m.X, mn), atol=1e-14)
    np.testing.assert_allclose(twice, householder(once, nn), atol=1e-14)
    np.testing.assert_allclose(sandwiched, twice, atol=1e-14)  # (nm) x (mn) = both reflections in turn
    line = np.cross(mn, nn)  # the mirrors' intersection line (here the z axis)
    np.testing.assert_allclose(line / np.linalg.norm(line), m.Z, atol=1e-14)
    np.testing.assert_allclose(twice, rodrigues(line, 2 * alpha, m.X), atol=1e-14)
    q = quaternion.from_axis_angle(line, 2 * alpha)
    np.testing.assert_allclose(twice, quaternion.rotate(q, m.X), atol=1e-14)
    # The rotor n m is cos α − B̂ sin α: its scalar part is cos α.
    rotor = clifford.rotor_from_reflections(m.vec(mn), m.vec(nn))
    assert np.isclose(rotor.scalar, np.cos(alpha))

    stage = REG.figures["part4/two_reflections"].stage(step)
    assert has_arrow(stage, np.zeros(3), m.X, "curve")
    assert has_arrow(stage, np.zeros(3), once, m.MIDWAY) == (m.SHOWN[step] >= 1)
    assert has_arrow(stage, np.zeros(3), twice, m.IMAGE) == (m.SHOWN[step] >= 2)
    # Each plate lies in its mirror's plane (⊥ its normal, through the axis).
    for material, normal in ((m.MIRROR_M, mn), (m.MIRROR_N, nn)):
        (plate,) = shapes_of(stage, material)
        assert np.abs(np.asarray(plate.mesh.vertices) @ normal).max() <= 0.0075 + 1e-12


@pytest.mark.parametrize("alpha", np.radians([50.0, 70.0]))
def test_two_reflections_bivector_is_the_mirrors_plane(alpha):
    """B̂ = m∧n/|m∧n| is a unit bivector (B̂² = −1) whose dual axis is the mirrors' common line, and the
    rotor n m is cos α − B̂ sin α = exp(−B̂ α): x turns by 2α in the plane of B̂."""
    m = module("part4/two_reflections")
    mn, nn = m.mirrors(alpha)
    b, axis = m.bivector_plane(alpha)
    assert (b * b).allclose(m.CL3.scalar(-1.0))
    np.testing.assert_allclose(axis, np.cross(mn, nn) / np.linalg.norm(np.cross(mn, nn)), atol=1e-14)
    np.testing.assert_allclose(axis, m.Z, atol=1e-14)
    rotor = clifford.rotor_from_reflections(m.vec(mn), m.vec(nn))
    assert rotor.allclose(m.CL3.scalar(np.cos(alpha)) - b * np.sin(alpha), atol=1e-14)
    assert rotor.allclose(clifford.rotor(b, 2 * alpha), atol=1e-14)
    for k in range(len(m.ALPHAS)):
        stage = REG.figures["part4/two_reflections"].stage(k)
        assert has_arrow(stage, -m.MIRROR_SINK * m.Z, m.AXIS_TOP * m.Z, "marker")  # the drawn axis is the line
        (plane,) = shapes_of(stage, m.PLANE_LOOK)
        v = np.asarray(plane.mesh.vertices)
        assert np.abs(v @ axis).max() <= 0.004 + 1e-12  # the disc lies in the plane of B̂, where x turns


def test_two_reflections_build_up_keeps_one_camera():
    stages = [REG.figures["part4/two_reflections"].stage(k) for k in range(4)]
    for aspect in (16 / 9, 4 / 3):  # one view for every step, whatever the preset's aspect
        assert len({s.placed_camera(aspect).origin for s in stages}) == 1


# ------------------------------------------------------------------------------------------ double cover
def test_spin3_r_and_minus_r_are_one_rotation_and_antipodal():
    m = module("part4/spin_double_cover")
    r = m.rotor3()
    np.testing.assert_allclose(clifford.versor_to_matrix(r), clifford.versor_to_matrix(-r), atol=1e-14)
    q = clifford.even_cl3_to_quaternion(r)
    np.testing.assert_allclose(q, quaternion.from_axis_angle(m.AXIS, m.THETA), atol=1e-14)
    np.testing.assert_allclose(clifford.versor_to_matrix(r), quaternion.to_matrix(q), atol=1e-14)
    (x, sx), (y, sy) = m.ball_points()
    np.testing.assert_allclose(y, -x, atol=1e-15)
    np.testing.assert_allclose(x, np.sin(m.THETA / 2) * m.AXIS, atol=1e-14)
    assert sx == 1.0 and sy == -1.0
    frame = clifford.versor_to_matrix(-r)  # the triads drawn at R and at −R are the rotation of both
    for step in (0, 1):
        stage = REG.figures["part4/spin_double_cover"].stage(step)
        assert has_marker(stage, x, "north") and has_marker(stage, y, "south")
        for origin, length in ((m.TRIAD_AT, 0.85), (x, m.SMALL), (y, m.SMALL)):
            for col, mat in enumerate("TNB"):
                assert has_arrow(stage, origin, origin + length * frame[:, col], mat)


def test_spin3_full_turn_lifts_to_a_path_from_r_to_minus_r():
    """R(t) = exp(−B_m t/2) R: its rotation is R_m(t) ρ(R) (Rodrigues), it is at −R after 2π and back
    at R only after 4π; in between it never returns to ±R."""
    m = module("part4/spin_double_cover")
    r = clifford.even_cl3_to_quaternion(m.rotor3())
    t = np.linspace(0.0, 4 * np.pi, 401)
    qs = m.path(t)
    np.testing.assert_allclose(np.linalg.norm(qs, axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(qs, quaternion.multiply(quaternion.from_axis_angle(m.TURN_AXIS, t), r), atol=1e-14)
    base = quaternion.to_matrix(r)
    for tk in (0.7, 2.0, 2 * np.pi, 5.5):
        turned = np.stack([rodrigues(m.TURN_AXIS, tk, base[:, c]) for c in range(3)], axis=1)
        np.testing.assert_allclose(quaternion.to_matrix(m.path(tk)), turned, atol=1e-13)
    np.testing.assert_allclose(m.path(2 * np.pi), -r, atol=1e-14)
    np.testing.assert_allclose(m.path(4 * np.pi), r, atol=1e-14)
    inner = np.abs(qs @ r)  # |<R(t), R>| = |cos(t/2)|: ±R only at t = 0, 2π, 4π
    np.testing.assert_allclose(inner, np.abs(np.cos(t / 2)), atol=1e-13)
    # The drawn path: step 1 runs from R to −R through the boundary (q0 = 0) once, step 2 returns to R.
    (x, _), (y, _) = m.ball_points()
    for step, turn in enumerate(m.TURNS):
        stage = REG.figures["part4/spin_double_cover"].stage(step)
        pieces = [s for s in stage.objects if s.name == "curve_tube" and s.material in ("north", "south")]
        ends = [np.asarray(p.mesh.vertices) for p in pieces]
        assert len(pieces) == (2 if step == 0 else 3)
        end = projections.ball(m.path(turn))[0]  # −R after 2π, R after 4π
        near = [min(np.linalg.norm(v - pt, axis=1).min() for v in ends) for pt in (x, y, end)]
        assert max(near) < 0.03  # the tubes reach R, −R and the end of the turn
    stages = [REG.figures["part4/spin_double_cover"].stage(k) for k in range(3)]
    for aspect in (16 / 9, 4 / 3):
        assert len({s.placed_camera(aspect).origin for s in stages}) == 1


def test_spin2_covers_so2_twice():
    m = module("part4/spin_double_cover")
    phi = np.linspace(0.0, 2 * np.pi, 13)
    r, minus = m.rotor2(phi), m.rotor2(phi + 2 * np.pi)
    np.testing.assert_allclose(minus.coeffs, -r.coeffs, atol=1e-14)  # φ + 2π is −R
    np.testing.assert_allclose(clifford.versor_to_matrix(r), clifford.versor_to_matrix(minus), atol=1e-14)
    np.testing.assert_allclose(clifford.even_cl2_to_complex(r), np.exp(0.5j * phi), atol=1e-14)  # i = e2e1
    np.testing.assert_allclose(m.so2_point(phi) - m.SPIN2_AT, np.stack([np.cos(phi), np.sin(phi), 0 * phi], axis=-1),
                               atol=1e-14)
    # Both lifts sit over the base point (same horizontal direction), on opposite sides of the tube.
    up, s_up = m.spin2_point(phi)
    down, s_down = m.spin2_point(phi + 2 * np.pi)
    for p in (up, down):
        rel = (p - m.SPIN2_AT)[:, :2]
        horizontal = rel / np.linalg.norm(rel, axis=1, keepdims=True)
        np.testing.assert_allclose(horizontal, (m.so2_point(phi) - m.SPIN2_AT)[:, :2], atol=1e-12)
    np.testing.assert_array_equal(s_up, -s_down)
    centre = m.SPIN2_AT + np.stack([np.cos(phi), np.sin(phi), np.full_like(phi, m.LOOP_HEIGHT)], axis=-1)
    np.testing.assert_allclose(up - centre, -(down - centre), atol=1e-14)
    # The loop closes only after φ = 4π.
    assert np.linalg.norm(m.spin2_point(2 * np.pi)[0] - m.spin2_point(0.0)[0]) > 0.5
    np.testing.assert_allclose(m.spin2_point(4 * np.pi)[0], m.spin2_point(0.0)[0], atol=1e-14)
    stage = REG.figures["part4/spin_double_cover"].stage(2)
    for f in m.PAIRS:
        assert has_marker(stage, m.so2_point(f), "marker", tol=1e-12)
        for g in (f, f + 2 * np.pi):
            p, s = m.spin2_point(g)
            assert has_marker(stage, p, "north" if s > 0 else "south", tol=1e-12)


# ------------------------------------------------------------------------------------------ subalgebras
def test_cl2_rotor_is_a_complex_number_turning_the_plane():
    m = module("part4/clifford_subalgebras")
    e12 = m.CL2.blade("e12")
    assert (e12 * e12).allclose(m.CL2.scalar(-1.0))
    v, rv, z = m.cl2_rotation()
    assert np.isclose(z, np.exp(0.5j * m.THETA))  # i = e2e1: Part I's a + ib
    turned = complex(*v) * np.exp(1j * m.THETA)  # the same rotation as complex multiplication
    np.testing.assert_allclose(rv, [turned.real, turned.imag], atol=1e-14)
    stage = REG.figures["part4/clifford_subalgebras"].stage(0)
    assert has_arrow(stage, m.LEFT, m.to_world2(rv), m.IMAGE)
    assert has_arrow(stage, m.LEFT, m.to_world2(v), "curve")


def test_cl3_rotor_agrees_with_quaternion_rotate():
    m = module("part4/clifford_subalgebras")
    v, rv, frame, q = m.cl3_rotation()
    np.testing.assert_allclose(q, quaternion.from_axis_angle(m.N3, m.THETA), atol=1e-14)
    np.testing.assert_allclose(rv, quaternion.rotate(q, v), atol=1e-14)
    np.testing.assert_allclose(frame, quaternion.to_matrix(q), atol=1e-14)
    assert np.isclose(v @ m.N3, 0) and np.isclose(rv @ m.N3, 0)  # v stays in the plane of B
    assert np.isclose(np.arccos(np.clip(v @ rv, -1, 1)), m.THETA)
    # The look-alike units i = e23, j = e13, k = e12 would turn the other way about n.
    r = m.cl3_rotor()
    wrong = np.array([r.scalar, r.coefficient("e23"), r.coefficient("e13"), r.coefficient("e12")])
    assert not np.allclose(quaternion.rotate(wrong, v), rv, atol=1e-6)
    stage = REG.figures["part4/clifford_subalgebras"].stage(0)
    assert has_arrow(stage, m.RIGHT, m.RIGHT + rv, m.IMAGE)
    for col, mat in enumerate("TNB"):
        assert has_arrow(stage, m.FRAME_AT, m.FRAME_AT + 0.75 * frame[:, col], mat)


# ------------------------------------------------------------------------------------------ rotation 4D
def test_tesseract_has_16_vertices_and_32_unit_step_edges():
    m = module("part4/rotation_4d")
    verts, edges = m.tesseract()
    assert verts.shape == (16, 4) and edges.shape == (32, 3)
    assert np.bincount(edges[:, :2].ravel(), minlength=16).tolist() == [4] * 16
    assert np.bincount(edges[:, 2], minlength=4).tolist() == [8] * 4
    np.testing.assert_allclose(np.linalg.norm(verts[edges[:, 0]] - verts[edges[:, 1]], axis=1), 2.0)


@pytest.mark.parametrize("step", range(5))
def test_rotation_4d_is_a_rotation_preserving_the_tesseract(step):
    m = module("part4/rotation_4d")
    p, q = m.pair(step)
    M = m.matrix(step)
    np.testing.assert_allclose(M, rotation4d.rotation_4d_matrix(p, q), atol=1e-15)
    np.testing.assert_allclose(M.T @ M, np.eye(4), atol=1e-14)
    assert np.isclose(np.linalg.det(M), 1.0)
    verts, edges = m.tesseract()
    x4 = m.rotated(step)
    # x ↦ p x q̄ written out with quaternion products.
    np.testing.assert_allclose(x4, quaternion.multiply(quaternion.multiply(p, verts), quaternion.conjugate(q)),
                               atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(x4[edges[:, 0]] - x4[edges[:, 1]], axis=1), 2.0, atol=1e-13)
    # The pair is recovered from the matrix (up to the sign of both): Spin(4) = SU(2) × SU(2) → SO(4).
    pp, qq = rotation4d.isoclinic_decomposition(M)
    sign = np.sign(pp @ p)
    np.testing.assert_allclose(pp, sign * p, atol=1e-12)
    np.testing.assert_allclose(qq, sign * q, atol=1e-12)


def test_rotation_4d_steps_are_left_right_and_simple():
    """p = e^{ia}, q = e^{ib} turns (1, i) by a − b and (j, k) by a + b (closed form, independent of the
    pipeline): step 2 is left isoclinic, 3 right isoclinic, 4 = 2·3 fixes 1 (a 3D rotation about i),
    5 fixes the (j, k) plane."""
    m = module("part4/rotation_4d")
    A = m.A

    def closed_form(t1, t2):
        M = np.eye(4)
        M[np.ix_([0, 1], [0, 1])] = [[np.cos(t1), -np.sin(t1)], [np.sin(t1), np.cos(t1)]]
        M[np.ix_([2, 3], [2, 3])] = [[np.cos(t2), -np.sin(t2)], [np.sin(t2), np.cos(t2)]]
        return M

    expected = [(0, 0), (A, A), (-A, A), (0, 2 * A), (2 * A, 0)]
    for step, (t1, t2) in enumerate(expected):
        np.testing.assert_allclose(m.matrix(step), closed_form(t1, t2), atol=1e-14)
        np.testing.assert_allclose(m.plane_angles(step), (t1, t2), atol=1e-14)
    p, q = m.pair(1)[0], m.pair(2)[1]
    assert np.allclose(m.pair(1)[1], [1, 0, 0, 0]) and np.allclose(m.pair(2)[0], [1, 0, 0, 0])
    L, R = rotation4d.left_isoclinic_matrix(p), rotation4d.right_isoclinic_matrix(q)
    np.testing.assert_allclose(L @ R, R @ L, atol=1e-15)  # left and right commute
    np.testing.assert_allclose(m.matrix(3), m.matrix(1) @ m.matrix(2), atol=1e-15)
    # Step 4 is the 3D rotation by 2A about i on the vector part, as quaternion.rotate computes it.
    v = np.random.default_rng(0).standard_normal((5, 3))
    x = np.concatenate([np.zeros((5, 1)), v], axis=1)
    np.testing.assert_allclose((x @ m.matrix(3).T)[:, 1:], quaternion.rotate(p, v), atol=1e-14)
    # Step 5 fixes every point of the (j, k) plane.
    jk = np.array([[0, 0, 0.3, -1.2], [0, 0, 1, 0]])
    np.testing.assert_allclose(jk @ m.matrix(4).T, jk, atol=1e-15)


def test_rotation_4d_shades_one_cell():
    m = module("part4/rotation_4d")
    verts, edges = m.tesseract()
    inside, cell_edges = m.cell()
    assert len(inside) == 8 and len(cell_edges) == 12
    assert np.all(verts[inside, m.CELL_AXIS] == m.CELL_SIGN)
    assert set(edges[cell_edges, 2]) == {0, 1, 2}  # a cube: edges along the other three directions
    for step in (0, 2, 4):
        stage = REG.figures["part4/rotation_4d"].stage(step)
        (solid,) = shapes_of(stage, m.CELL)
        pts, _ = m.project(m.rotated(step)[inside])
        v = np.asarray(solid.mesh.vertices)
        # the shaded solid is the hull of the cell's projected vertices: every vertex is one of them ...
        assert np.min(np.linalg.norm(v[:, None] - pts[None], axis=2), axis=1).max() < 1e-12
        # ... every projected vertex is a corner of it, and its faces are planar (the 6 faces of a cube
        # under a central projection: the hull has 6 distinct face planes)
        assert np.min(np.linalg.norm(pts[:, None] - v[None], axis=2), axis=1).max() < 1e-12
        normals = np.round(solid.normals, 9)
        assert len(np.unique(normals, axis=0)) == 6
        # the volume is positive and the normals point outward
        centre = pts.mean(axis=0)
        assert np.all(np.einsum("ij,ij->i", v - centre, solid.normals) > 0)


@pytest.mark.parametrize("step", [0, 3])
def test_rotation_4d_edges_are_the_projected_tesseract(step):
    m = module("part4/rotation_4d")
    x4 = m.rotated(step)
    _, edges = m.tesseract()
    pts, scale = m.project(x4)
    np.testing.assert_allclose(pts, m.K * x4[:, 1:] / (m.D - x4[:, :1]), atol=1e-15)
    # A central projection keeps lines straight: each edge's 4D midpoint lands on its projected chord.
    mids, _ = m.project((x4[edges[:, 0]] + x4[edges[:, 1]]) / 2)
    a, b = pts[edges[:, 0]], pts[edges[:, 1]]
    cross = np.cross(mids - a, b - a)
    np.testing.assert_allclose(cross, 0, atol=1e-13)
    stage = REG.figures["part4/rotation_4d"].stage(step)
    for (i, j, k) in edges:
        assert has_arrow(stage, pts[i], pts[j], m.EDGE_MATERIALS[k], tol=1e-9)
    for p in pts:
        assert has_marker(stage, p, "marker", tol=1e-12)


def test_rotation_4d_keeps_one_camera():
    stages = [REG.figures["part4/rotation_4d"].stage(k) for k in range(5)]
    for aspect in (16 / 9, 4 / 3):
        assert len({s.placed_camera(aspect).origin for s in stages}) == 1


# ------------------------------------------------------------------------------------------ Pin(2) → O(2)
def test_pin_odd_components_cover_so2_and_the_reflections():
    """Even elements ±R go to one rotation (det +1), odd elements ±n to one reflection (det −1), the
    Householder reflection in the line ⊥ n; the product of two odd elements is even (a rotation)."""
    m = module("part4/pin_odd")
    M_r, M_mr, M_n, M_mn = m.images()
    np.testing.assert_allclose(M_r, M_mr, atol=1e-15)
    np.testing.assert_allclose(M_n, M_mn, atol=1e-15)
    assert np.isclose(np.linalg.det(M_r), 1.0) and np.isclose(np.linalg.det(M_n), -1.0)
    c, s = np.cos(m.PHI), np.sin(m.PHI)
    np.testing.assert_allclose(M_r, [[c, -s], [s, c]], atol=1e-15)  # the rotation by φ
    n = np.array([np.cos(m.PSI), np.sin(m.PSI)])
    np.testing.assert_allclose(M_n, np.eye(2) - 2 * np.outer(n, n), atol=1e-15)  # x − 2(x·n) n
    # parity: odd × odd is even and its matrix is the product (two reflections make a rotation)
    n2 = m.unit_vector(0.4)
    prod = n2 * m.unit_vector(m.PSI)
    assert set(prod.grades_present()) <= {0, 2}
    np.testing.assert_allclose(clifford.versor_to_matrix(prod), clifford.versor_to_matrix(n2) @ M_n, atol=1e-14)
    # The top row: ±R at (cos φ/2, sin φ/2) (i = e2e1) and ±n at (cos ψ, sin ψ), antipodal pairs.
    (r, mr), (nn, mnn) = m.pin_points()
    np.testing.assert_allclose(r, [np.cos(m.PHI / 2), np.sin(m.PHI / 2)], atol=1e-15)
    np.testing.assert_allclose(mr, -r, atol=0)
    np.testing.assert_allclose(nn, n, atol=1e-15)
    np.testing.assert_allclose(mnn, -n, atol=1e-15)
    stage = REG.figures["part4/pin_odd"].stage(0)
    assert has_marker(stage, m.where("even", m.TOP, r), "north")
    assert has_marker(stage, m.where("even", m.TOP, mr), "south")
    c_odd = m.where("odd", m.TOP, [0, 0])
    assert has_arrow(stage, c_odd, m.where("odd", m.TOP, n), "axis")
    assert has_arrow(stage, c_odd, m.where("odd", m.TOP, -n), "axis")
    # Bottom: each image drawn at M e1 with its frame; the det −1 frame turns clockwise.
    for column, M in (("even", M_r), ("odd", M_n)):
        c0 = m.where(column, m.BOTTOM, [0, 0])
        assert has_arrow(stage, c0, m.where(column, m.BOTTOM, M[:, 0]), "T")
        assert has_arrow(stage, c0, m.where(column, m.BOTTOM, 0.7 * M[:, 1]), "N")
        e1, e2 = (m.where(column, m.BOTTOM, M[:, k]) - c0 for k in (0, 1))
        assert np.sign(np.cross(e1, e2) @ m.FACING) == np.sign(np.linalg.det(M))  # FACING points at the camera


def test_rotation_4d_dials_show_the_plane_angles():
    """Each dial's hand is the plane's first unit turned by the plane's angle, in the picture plane."""
    m = module("part4/rotation_4d")
    assert abs(m.RIGHT @ m.TOWARDS) < 1e-15 and abs(m.UP @ m.TOWARDS) < 1e-15
    for step in range(m.STEPS):
        stage = REG.figures["part4/rotation_4d"].stage(step)
        for centre, angle, mat in zip(m.DIALS_AT, m.plane_angles(step), (m.EDGE_MATERIALS[0], "N"), strict=True):
            hand = np.cos(angle) * m.RIGHT + np.sin(angle) * m.UP
            assert has_arrow(stage, centre, centre + 0.95 * m.DIAL_RADIUS * hand, mat)
