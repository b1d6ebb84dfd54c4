"""pipeline.lint: each rule fails on a small synthetic Stage with the fault planted, passes
on the same Stage without it, and measures its number against an independent closed form."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline import lint, palette
from pipeline.geometry import Shape, angle_arc, arc_midpoint, arrow, curve_tube, marker, plate, triad
from pipeline.lint import LINT_SIZE, ScreenView, delta_e2000, label_name, linear_rgb_to_lab, lint_figure, lint_stage
from pipeline.stage import Camera, Label, Stage

# G. Sharma, W. Wu, E. N. Dalal, Color Res. Appl. 30 (2005) 21, Table 1: the 34 test pairs
# (L1, a1, b1, L2, a2, b2, ΔE00).
SHARMA = [
    (50.0000, 2.6772, -79.7751, 50.0000, 0.0000, -82.7485, 2.0425),
    (50.0000, 3.1571, -77.2803, 50.0000, 0.0000, -82.7485, 2.8615),
    (50.0000, 2.8361, -74.0200, 50.0000, 0.0000, -82.7485, 3.4412),
    (50.0000, -1.3802, -84.2814, 50.0000, 0.0000, -82.7485, 1.0000),
    (50.0000, -1.1848, -84.8006, 50.0000, 0.0000, -82.7485, 1.0000),
    (50.0000, -0.9009, -85.5211, 50.0000, 0.0000, -82.7485, 1.0000),
    (50.0000, 0.0000, 0.0000, 50.0000, -1.0000, 2.0000, 2.3669),
    (50.0000, -1.0000, 2.0000, 50.0000, 0.0000, 0.0000, 2.3669),
    (50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0009, 7.1792),
    (50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0010, 7.1792),
    (50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0011, 7.2195),
    (50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0012, 7.2195),
    (50.0000, -0.0010, 2.4900, 50.0000, 0.0009, -2.4900, 4.8045),
    (50.0000, -0.0010, 2.4900, 50.0000, 0.0010, -2.4900, 4.8045),
    (50.0000, -0.0010, 2.4900, 50.0000, 0.0011, -2.4900, 4.7461),
    (50.0000, 2.5000, 0.0000, 50.0000, 0.0000, -2.5000, 4.3065),
    (50.0000, 2.5000, 0.0000, 73.0000, 25.0000, -18.0000, 27.1492),
    (50.0000, 2.5000, 0.0000, 61.0000, -5.0000, 29.0000, 22.8977),
    (50.0000, 2.5000, 0.0000, 56.0000, -27.0000, -3.0000, 31.9030),
    (50.0000, 2.5000, 0.0000, 58.0000, 24.0000, 15.0000, 19.4535),
    (50.0000, 2.5000, 0.0000, 50.0000, 3.1736, 0.5854, 1.0000),
    (50.0000, 2.5000, 0.0000, 50.0000, 3.2972, 0.0000, 1.0000),
    (50.0000, 2.5000, 0.0000, 50.0000, 1.8634, 0.5757, 1.0000),
    (50.0000, 2.5000, 0.0000, 50.0000, 3.2592, 0.3350, 1.0000),
    (60.2574, -34.0099, 36.2677, 60.4626, -34.1751, 39.4387, 1.2644),
    (63.0109, -31.0961, -5.8663, 62.8187, -29.7946, -4.0864, 1.2630),
    (61.2901, 3.7196, -5.3901, 61.4292, 2.2480, -4.9620, 1.8731),
    (35.0831, -44.1164, 3.7933, 35.0232, -40.0716, 1.5901, 1.8645),
    (22.7233, 20.0904, -46.6940, 23.0331, 14.9730, -42.5619, 2.0373),
    (36.4612, 47.8580, 18.3852, 36.2715, 50.5065, 21.2231, 1.4146),
    (90.8027, -2.0831, 1.4410, 91.1528, -1.6435, 0.0447, 1.4441),
    (90.9257, -0.5406, -0.9208, 88.6381, -0.8985, -0.7239, 1.5381),
    (6.7747, -0.2908, -2.4247, 5.8714, -0.0985, -2.2286, 0.6377),
    (2.0776, 0.0795, -1.1350, 0.9033, -0.0636, -0.5514, 0.9082),
]


def far_camera(azimuth, elevation, distance=60.0, fov=4.0, target=(0.0, 0.0, 0.0)):
    """A placed camera far away with a narrow field: nearly orthographic, so closed forms hold."""
    return Camera.looking_at(target=target, azimuth=azimuth, elevation=elevation, distance=distance, fov=fov)


def rules(findings):
    return sorted(f.rule for f in findings)


# --- colour --------------------------------------------------------------------------


def test_delta_e2000_reproduces_sharmas_test_data():
    data = np.array(SHARMA)
    np.testing.assert_allclose(delta_e2000(data[:, :3], data[:, 3:6]), data[:, 6], atol=5e-5)
    np.testing.assert_allclose(delta_e2000(data[:, 3:6], data[:, :3]), data[:, 6], atol=5e-5)


lab = st.tuples(st.floats(0, 100), st.floats(-120, 120), st.floats(-120, 120))


@settings(max_examples=200, deadline=None)
@given(lab, lab)
def test_delta_e2000_is_a_symmetric_non_negative_difference(a, b):
    d = float(delta_e2000(a, b))
    assert d >= 0 and np.isfinite(d)
    assert d == pytest.approx(float(delta_e2000(b, a)), abs=1e-9)
    assert float(delta_e2000(a, a)) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("rgb, expected", [
    ((1.0, 1.0, 1.0), (100.0, 0.0, 0.0)),
    ((1.0, 0.0, 0.0), (53.2408, 80.0925, 67.2032)),  # sRGB primaries (B. Lindbloom's calculator, D65)
    ((0.0, 1.0, 0.0), (87.7347, -86.1827, 83.1793)),
    ((0.0, 0.0, 1.0), (32.2970, 79.1875, -107.8602)),
    ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
])
def test_linear_rgb_to_lab_matches_published_values(rgb, expected):
    np.testing.assert_allclose(linear_rgb_to_lab(rgb), expected, atol=0.02)


def test_the_palette_meets_its_own_rule():
    """docs/design.md §3: framing colours differ from the axis colours by ΔE2000 >= 20, so a framing's tube
    and its T/N/B arrows never share a colour (tests/test_palette.py checks every pair)."""
    for axis, framing in ((palette.N, palette.PARALLEL), (palette.B, palette.FRENET)):
        assert float(delta_e2000(linear_rgb_to_lab(axis), linear_rgb_to_lab(framing))) >= 20


# --- the screen model -------------------------------------------------------------


def moller_trumbore(origin, dirs, tri):
    """Nearest hit distance t >= 0 of rays origin + t d against triangles (m, 3, 3); inf if none."""
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    p = np.cross(dirs[:, None, :], e2[None])  # (r, m, 3)
    det = np.einsum("rmk,mk->rm", p, e1)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        s = origin - tri[:, 0]  # (m, 3)
        u = np.einsum("rmk,mk->rm", p, s) * inv
        q = np.cross(s, e1)  # (m, 3)
        v = np.einsum("rk,mk->rm", dirs, q) * inv
        t = np.einsum("mk,mk->m", e2, q)[None] * inv
    hit = (np.abs(det) > 1e-14) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
    return np.where(hit, t, np.inf).min(axis=1)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_z_buffer_agrees_with_a_moller_trumbore_ray_cast(seed):
    rng = np.random.default_rng(seed)
    shapes = []
    for k in range(6):
        centres = rng.uniform(-1, 1, (8, 3))
        verts = (centres[:, None, :] + rng.normal(scale=0.4, size=(8, 3, 3))).reshape(-1, 3)
        shapes.append(Shape(trimesh.Trimesh(verts, np.arange(24).reshape(8, 3), process=False), "curve",
                            name=f"s{k}"))
    cam = Camera.looking_at(azimuth=20, elevation=30, distance=6.0, fov=40)
    W, H = 80, 45
    view = ScreenView(Stage(shapes), cam, (W, H))
    right, up, fwd = cam.basis()
    f = (W / 2) / np.tan(np.radians(cam.fov) / 2)
    j, i = np.divmod(np.arange(W * H), W)
    dirs = fwd + ((i + 0.5 - W / 2) / f)[:, None] * right - ((j + 0.5 - H / 2) / f)[:, None] * up
    tris = np.concatenate([np.asarray(s.mesh.vertices)[np.asarray(s.mesh.faces)] for s in shapes])
    t = moller_trumbore(np.asarray(cam.origin), dirs, tris)
    depth = t * (dirs @ fwd)  # the ray's length along the view axis, as in Camera.project
    hit = np.isfinite(depth)
    assert 0.2 < hit.mean() < 0.95  # the scene covers part of the frame: both cases are tested
    np.testing.assert_array_equal(np.isfinite(view.zbuf), hit)
    np.testing.assert_allclose(view.zbuf[hit], depth[hit], rtol=1e-9)


def test_see_through_shapes_hide_nothing_but_have_a_footprint():
    glass = plate((2.0, 0, 0), (0, 1, 0), (0, 0, 1), 3.0, 3.0, material="ghost")
    dot = marker((0, 0, 0), 0.4)
    view = ScreenView(Stage([glass, dot]), far_camera(0, 0), LINT_SIZE)
    own, visible = view.footprint(1)
    assert len(own) > 100 and len(visible) == len(own)
    g_own, g_vis = view.footprint(0)
    assert len(g_own) > len(own) and len(g_vis) == len(g_own)


# --- steady camera ----------------------------------------------------------------


def test_steady_camera_measures_the_shift_of_a_moved_view():
    """A camera slid sideways by δ moves a point at depth z by f δ / z pixels: the nearest corner
    of the scene box (depth d - r) moves most."""
    d, r, delta = 10.0, 0.5, 0.01
    st_ = Stage([marker((0, 0, 0), r)])
    a = Camera((0, 0, 0), (d, 0, 0), fov=30.0)
    b = Camera((0, delta, 0), (d, delta, 0), fov=30.0)
    found = lint.steady_camera("fig", [st_, st_], [a, b])
    f = (LINT_SIZE[0] / 2) / np.tan(np.radians(15.0))
    assert [x.rule for x in found] == ["steady-camera"] and found[0].step == 2
    # the marker's bounding box corners nearest the camera are at depth d - r (icosphere: its
    # vertices reach the radius r exactly along x)
    assert found[0].measured == pytest.approx(f * delta / (d - r), rel=1e-6)
    assert lint.steady_camera("fig", [st_, st_], [a, a]) == []


def test_steady_camera_catches_refitting_and_accepts_a_shared_frame_or_a_declared_move():
    small = Stage([triad(np.eye(3), length=0.6)], camera=Camera.looking_at())
    large = Stage([triad(np.eye(3), length=1.0)], camera=Camera.looking_at())
    assert rules(lint_figure("fig", [small, large])) == ["steady-camera"]
    whole = np.concatenate([small.fit_points(), large.fit_points()])
    shared = [Stage(s.objects, camera=Camera.looking_at(frame=whole)) for s in (small, large)]
    assert lint_figure("fig", shared) == []
    declared = Stage(large.objects, camera=Camera.looking_at(), moving_camera=True)
    assert lint_figure("fig", [small, declared]) == []


# --- foreshortening ---------------------------------------------------------------


def labelled_triad():
    frame = np.eye(3)
    names = (r"$\hat{\mathbf{T}}$", r"$\hat{\mathbf{N}}$", r"$\hat{\mathbf{B}}$")
    return triad(frame), [Label(n, at=1.15 * frame[:, k]) for k, n in enumerate(names)]


@pytest.mark.parametrize("elevation", [80.0, 84.0])
def test_foreshortening_flags_a_labelled_axis_that_points_at_the_camera(elevation):
    objects, labels = labelled_triad()
    found = lint_stage(Stage(objects, labels, far_camera(30, elevation)))
    assert [(f.rule, f.subject) for f in found] == [("foreshortening", "B̂")]
    # nearly orthographic: the projected share of a unit axis is sin(angle to the line of sight)
    assert found[0].measured == pytest.approx(np.cos(np.radians(elevation)), abs=0.01)
    assert found[0].threshold == 0.4  # issue 15: "under 40% of its 3D length"


def test_foreshortening_passes_a_triad_seen_from_the_side():
    objects, labels = labelled_triad()
    assert lint_stage(Stage(objects, labels, far_camera(35, 25))) == []


def test_foreshortening_needs_a_name_ghosts_and_plain_arrows_carry_none():
    cam = far_camera(30, 85)
    ghost = triad(np.eye(3), style="ghost")
    plain = arrow((0, 0, 0), (0, 0, 1), material="axis")
    assert lint_stage(Stage([ghost, plain], camera=cam)) == []
    # the same gold arrow with a label at its tip is labelled; a coloured frame axis is named
    # by its colour (T red, N green, B blue) even without a label
    named = lint_stage(Stage([plain], [Label("n", at=(0, 0, 1.15))], cam))
    assert [(f.rule, f.subject) for f in named] == [("foreshortening", "n")]
    coloured = lint_stage(Stage(triad(np.eye(3)), camera=cam))
    assert [(f.rule, f.subject) for f in coloured] == [("foreshortening", "triad.B[B]")]


@pytest.mark.parametrize("elevation, flagged", [(8.0, True), (12.0, True), (20.0, False), (60.0, False)])
def test_foreshortening_flags_an_angle_arc_seen_edge_on(elevation, flagged):
    arc = angle_arc((0, 0, 1), 2.0, radius=0.5)
    theta = Label(r"$\theta$", at=arc_midpoint((0, 0, 1), 2.0, radius=0.5, outset=0.12))
    found = lint_stage(Stage([arc], [theta], far_camera(-70, elevation)))
    if flagged:
        assert [(f.rule, f.subject) for f in found] == [("foreshortening", "θ")]
        # a flat sector seen at elevation e shows sin(e) of its area
        assert found[0].measured == pytest.approx(np.sin(np.radians(elevation)), abs=0.01)
    else:
        assert found == []


# --- colour on colour -------------------------------------------------------------


def arrow_on_tube(tube_material):
    tube = curve_tube(np.linspace((-1.0, 0, 0), (1.0, 0, 0), 40), 0.1, material=tube_material)
    n = arrow((0, 0, 0.08), (0, 0, 0.6), radius=0.024, material="N")
    return Stage([tube, n], camera=Camera.looking_at(azimuth=-90, elevation=15, distance=4.0))


def test_colour_on_colour_flags_a_green_arrow_on_a_green_tube():
    found = lint_stage(arrow_on_tube("N"))  # a tube in the N arrow's own green
    assert [(f.rule, f.subject) for f in found] == [("colour-on-colour", "arrow[N] on curve_tube[N]")]
    assert found[0].measured == pytest.approx(0.0, abs=1e-9)


def test_colour_on_colour_passes_the_green_arrow_on_a_blue_tube():
    assert lint_stage(arrow_on_tube("frenet")) == []


def test_colour_on_colour_needs_contact_not_just_a_shared_colour():
    tube = curve_tube(np.linspace((-1.0, 0, 0), (1.0, 0, 0), 40), 0.1, material="parallel")
    apart = arrow((0, 0, 0.5), (0, 0, 1.0), radius=0.024, material="N")
    assert lint_stage(Stage([tube, apart], camera=Camera.looking_at(azimuth=-90, elevation=15,
                                                                      distance=4.0))) == []


@pytest.mark.parametrize("colour, flagged", [("#2ca25f", True), ("#1d7a45", True), ("#1a1a1a", False)])
def test_colour_on_colour_flags_a_label_on_a_surface_of_its_colour(colour, flagged):
    board = plate((0, 0, 0), (0, 1, 0), (0, 0, 1), 2.0, 1.2, thickness=0.05, material="N")
    word = Label("parallel transport", at=(0.1, 0, 0), colour=colour)
    found = lint_stage(Stage([board], [word], far_camera(0, 0, distance=8.0, fov=30)))
    expected = float(delta_e2000(lint._hex_lab(colour), linear_rgb_to_lab(palette.N)))
    if flagged:
        assert [(f.rule, f.subject) for f in found] == [("colour-on-colour", "parallel transport on plate[N]")]
        assert found[0].measured == pytest.approx(expected, abs=1e-9)
    else:
        assert expected > 15 and found == []


# --- hidden subject ---------------------------------------------------------------


def covered_share(h):
    """Share of a disc of radius 1 with y < h (a half-plane edge at height h)."""
    return 1 - (np.arccos(h) - h * np.sqrt(1 - h * h)) / np.pi


@pytest.mark.parametrize("edge", [-0.3, -0.1, 0.1, 0.3])
def test_hidden_subject_measures_how_much_of_the_named_object_is_covered(edge):
    """A marker of radius r behind a board covering y < edge from a camera on +x: the covered
    share is the disc's segment below the edge (the board is nearer, so its edge projects at
    edge·d/(d-x_board) on the marker's plane)."""
    r, d, xb = 0.5, 60.0, 1.0
    dot = marker((0, 0, 0), r, subdivisions=4)
    board = plate((xb, edge - 2.0, 0), (0, 1, 0), (0, 0, 1), 4.0, 4.0, thickness=0.02, material="curve")
    found = lint_stage(Stage([dot, board], [Label("p", at=(0, 0, r + 0.15))], far_camera(0, 0, distance=d, fov=3)))
    expected = covered_share(edge * d / (d - xb) / r)
    if expected > 0.5:  # issue 15: "more than half covered"
        assert [(f.rule, f.subject) for f in found] == [("hidden-subject", "p")]
        assert found[0].measured == pytest.approx(expected, abs=0.02)
    else:
        assert found == []


def test_hidden_subject_passes_when_the_cover_is_see_through_or_absent():
    dot = marker((0, 0, 0), 0.5)
    veil = plate((1.0, 0, 0), (0, 1, 0), (0, 0, 1), 4.0, 4.0, thickness=0.02, material="ghost")
    label = [Label("p", at=(0, 0, 0.65))]
    assert lint_stage(Stage([dot, veil], label, far_camera(0, 0))) == []
    assert lint_stage(Stage([dot], label, far_camera(0, 0))) == []


def test_a_label_names_the_visible_one_of_two_coinciding_shapes():
    """A frame drawn exactly over its ghost: the label names the coloured axis, which is seen."""
    objects = [triad(np.eye(3), style="ghost"), triad(np.eye(3))]
    labels = [Label(r"$\hat{\mathbf{T}}$", at=(1.15, 0, 0))]
    assert lint_stage(Stage(objects, labels, far_camera(35, 25))) == []


# --- findings ---------------------------------------------------------------------


def test_findings_have_unique_keys_and_say_what_they_measured():
    objects = triad(np.eye(3)) + triad(np.eye(3), origin=(0.5, 0.5, 0))
    found = lint_stage(Stage(objects, camera=far_camera(30, 85)), figure="part9/x", step=3)
    assert [f.subject for f in found] == ["triad.B[B] #1", "triad.B[B] #2"]
    assert found[0].key == ("part9/x", 3, "foreshortening", "triad.B[B] #1")
    assert "vs 0.4" in str(found[0])


@pytest.mark.parametrize("text, name", [
    (r"$\hat{\mathbf{T}}$", "T̂"), (r"$100^\circ$", "100°"), (r"$q_0\geq 0$", "q_0≥ 0"),
    (r"$t=\frac{1}{2}$", "t=1/2"), ("parallel transport", "parallel transport"),
])
def test_label_names_are_plain_text(text, name):
    assert label_name(text) == name


def test_roles_and_anchors_change_no_cache_key():
    """The glyph metadata the lint reads is not part of what is rendered: the content hash of a
    Stage is the same with it stripped (pipeline.cache.stage_digest)."""
    from pipeline.cache import stage_digest

    objects = triad(np.eye(3)) + [angle_arc((0, 0, 1), 1.0), arrow((0, 0, 0), (1, 1, 1))]
    bare = [Shape(s.mesh, s.material, s.normals, s.colours, s.name) for s in objects]
    assert all(s.role for s in objects) and not any(s.role for s in bare)
    labels = [Label("x", at=(1, 0, 0))]
    assert stage_digest(Stage(objects, labels)) == stage_digest(Stage(bare, labels))
    # moving_camera is a lint declaration, not a view: it changes no key either
    assert stage_digest(Stage(objects, labels, moving_camera=True)) == stage_digest(Stage(objects, labels))
