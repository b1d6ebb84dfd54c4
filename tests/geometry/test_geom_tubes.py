"""pipeline.geometry.tubes: frame_tube, curve_tube, ribbon."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.algebra.frames import closing_twist, discrete_parallel_transport, twist_frames
from pipeline.geometry import Shape, curve_tube, frame_tube, ribbon
from pipeline.palette import MATERIALS


def frenet_helix_frames(n=200, a=1.0, b=0.4, turns=2.0):
    t = np.linspace(0.0, 2 * np.pi * turns, n)
    c = np.hypot(a, b)
    T = np.stack([-a * np.sin(t), a * np.cos(t), np.full_like(t, b)], axis=1) / c
    N = np.stack([-np.cos(t), -np.sin(t), np.zeros_like(t)], axis=1)
    return np.stack([T, N, np.cross(T, N)], axis=2)


def wobbly_frames(points, closed=False):
    """Parallel transport twisted by a non-uniform angle: frames no builder would invent."""
    f = discrete_parallel_transport(points, closed=closed)
    return twist_frames(f, 2.5 * np.sin(np.linspace(0, 3, len(points))))


# --- closed-solid checks for every variant -----------------------------------------


def test_open_tube_is_solid(solid, helix):
    solid(*frame_tube(helix, discrete_parallel_transport(helix)))


def test_open_tube_with_frenet_frames_is_solid(solid, helix):
    solid(*frame_tube(helix, frenet_helix_frames(), radius=0.1, sides=12))


def test_closed_tube_with_closing_twist_is_solid(solid, trefoil):
    p, f = trefoil
    assert abs(closing_twist(p, f)) > 0.5  # the seam has real work to do
    solid(*frame_tube(p, f, radius=0.2, closed=True))


def test_closed_tube_with_wobbly_frames_is_solid(solid, trefoil):
    p, _ = trefoil
    solid(*frame_tube(p, wobbly_frames(p, closed=True), radius=0.15, closed=True, sides=10))


def test_stripe_is_solid_and_separate(solid, trefoil, helix):
    p, f = trefoil
    for shapes in (
        frame_tube(p, f, radius=0.2, closed=True, stripe="T"),
        frame_tube(helix, discrete_parallel_transport(helix), stripe="N"),
    ):
        assert isinstance(shapes, list) and len(shapes) == 2
        tube, stripe = shapes
        assert stripe.look == MATERIALS[stripe.material]
        solid(tube)
        solid(stripe)


def test_uncapped_open_tube_is_an_open_surface(helix):
    (s,) = frame_tube(helix, discrete_parallel_transport(helix), caps=False)
    assert len(s.mesh.vertices) == len(helix) * 24
    assert not s.mesh.is_watertight


def test_curve_tube_open_and_closed_are_solid(solid, helix, trefoil):
    solid(curve_tube(helix, 0.05))
    solid(curve_tube(trefoil[0], 0.2, closed=True))


@pytest.mark.parametrize("axis", [1, 2])
@pytest.mark.parametrize("closed", [False, True])
def test_ribbon_is_solid(solid, trefoil, axis, closed):
    p, f = trefoil
    if not closed:
        p, f = p[:100], f[:100]
    solid(ribbon(p, f, axis=axis, width=0.3, thickness=0.02, closed=closed))


def test_closed_ribbon_without_closing_twist_is_solid(solid):
    u = 2 * np.pi * np.arange(120) / 120
    p = np.stack([np.cos(u), np.sin(u), np.zeros_like(u)], axis=1)
    f = discrete_parallel_transport(p, closed=True)
    solid(ribbon(p, f, closed=True, two_tone=("north", "south")))


# --- the tube follows the frames it is given ------------------------------------------


def ring_offsets(shape, points, sides):
    """(n, sides, 3): ring vertices minus their sample point (rings come first)."""
    n = len(points)
    v = np.asarray(shape.mesh.vertices[: n * sides]).reshape(n, sides, 3)
    return v - points[:, None, :]


@pytest.mark.parametrize("closed", [False, True])
def test_rings_lie_in_span_of_given_normal_and_binormal(trefoil, closed):
    p, _ = trefoil
    f = wobbly_frames(p, closed)
    sides, radius = 12, 0.1
    (s,) = frame_tube(p, f, radius=radius, sides=sides, closed=closed)
    d = ring_offsets(s, p, sides)
    T, N, B = f[:, :, 0], f[:, :, 1], f[:, :, 2]
    np.testing.assert_allclose(np.einsum("nsk,nk->ns", d, T), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(d, axis=2), radius, rtol=1e-12)
    # vertex j at angle 2πj/sides from N towards B
    theta = 2 * np.pi * np.arange(sides) / sides
    want = radius * (np.cos(theta)[None, :, None] * N[:, None] + np.sin(theta)[None, :, None] * B[:, None])
    np.testing.assert_allclose(d, want, atol=1e-12)
    # shading normals of the wall are radial
    normals = s.normals[: len(p) * sides].reshape(len(p), sides, 3)
    np.testing.assert_allclose(normals, d / radius, atol=1e-12)


def test_stripe_runs_along_normal(helix):
    f = wobbly_frames(helix)
    radius = 0.08
    tube, stripe = frame_tube(helix, f, radius=radius, sides=16, stripe="N")
    k = 8  # stripe sides: max(8, 16 // 2)
    rings = np.asarray(stripe.mesh.vertices[: len(helix) * k]).reshape(len(helix), k, 3)
    np.testing.assert_allclose(rings.mean(axis=1) - helix, radius * f[:, :, 1], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(rings - rings.mean(axis=1, keepdims=True), axis=2), 0.3 * radius)
    assert stripe.material == "N" and tube.material == "curve"


def test_closed_seam_uses_best_offset(trefoil):
    """The last ring joins the first one rotated by round(α / step): seam quads barely skewed."""
    p, f = trefoil
    sides, radius = 24, 0.2
    (s,) = frame_tube(p, f, radius=radius, sides=sides, closed=True)
    n = len(p)
    faces = np.asarray(s.mesh.faces)
    v = np.asarray(s.mesh.vertices)
    row = np.arange(len(v)) // sides
    a, b = faces[:, [0, 1, 2]].T, faces[:, [2, 0, 1]].T
    seam = (row[a] == n - 1) & (row[b] == 0) | (row[b] == n - 1) & (row[a] == 0)
    assert seam.any()
    chord = (p[0] - p[-1]) / np.linalg.norm(p[0] - p[-1])
    e = v[a[seam]] - v[b[seam]]
    skew = np.linalg.norm(e - np.outer(e @ chord, chord), axis=1).max()
    step = 2 * np.pi * radius / sides
    # Quads span one side; the residual rotation adds at most half a side.
    assert skew <= 1.6 * step
    # An index-for-index seam would be skewed by the whole closing twist.
    alpha = closing_twist(p, f)
    assert 2 * radius * abs(np.sin(alpha / 2)) > 3 * skew


def test_per_sample_colours_become_vertex_colours(helix):
    colours = np.where((helix[:, 2] > 1.0)[:, None], MATERIALS["north"].colour, MATERIALS["south"].colour)
    (s,) = frame_tube(helix, discrete_parallel_transport(helix), colours=colours, sides=8)
    assert s.colours.shape == (len(s.mesh.vertices), 3)
    np.testing.assert_allclose(s.colours[: len(helix) * 8], np.repeat(colours, 8, axis=0))
    np.testing.assert_allclose(s.colours[-1], colours[-1])  # end-cap centre


def test_default_vertex_count_is_reasonable(make_helix):
    p = make_helix(200)
    s = curve_tube(p)
    assert len(s.mesh.vertices) == 200 * 24 + 2 * 25
    assert len(s.mesh.faces) == 199 * 48 + 2 * 24


def test_curve_tube_is_frame_tube_with_parallel_transport(helix):
    a = curve_tube(helix, 0.05)
    (b,) = frame_tube(helix, discrete_parallel_transport(helix), 0.05)
    np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)
    assert isinstance(a, Shape)


def test_closed_curve_tube_seam_is_index_for_index(trefoil):
    p, _ = trefoil
    sides, radius = 16, 0.2
    s = curve_tube(p, radius, closed=True, sides=sides)
    d = ring_offsets(s, p, sides)
    # ring n-1 and ring 0 differ by less than a side's angle, vertex for vertex
    cos = np.einsum("sk,sk->s", d[-1], d[0]) / radius**2
    assert cos.min() > np.cos(2 * np.pi / sides / 2)


# --- ribbons --------------------------------------------------------------------------


@pytest.mark.parametrize("axis", [1, 2])
def test_ribbon_spans_width_along_chosen_column(trefoil, axis):
    p, f = trefoil
    f = wobbly_frames(p)
    w, t = 0.3, 0.02
    s = ribbon(p, f, axis=axis, width=w, thickness=t)
    m = ribbon_row_size(s, len(p))
    assert m > 8  # the wobbly twist makes it split the wide faces
    rows = np.asarray(s.mesh.vertices[: len(p) * m]).reshape(len(p), m, 3) - p[:, None]
    along_w = np.einsum("nsk,nk->ns", rows, f[:, :, axis])
    along_t = np.einsum("nsk,nk->ns", rows, f[:, :, 3 - axis])
    along_T = np.einsum("nsk,nk->ns", rows, f[:, :, 0])
    assert np.abs(along_w).max() == pytest.approx(w / 2, abs=1e-12)
    assert np.abs(along_t).max() == pytest.approx(t / 2, abs=1e-12)
    # every vertex is on the rim of the rectangle
    rim = np.isclose(np.abs(along_w), w / 2, atol=1e-12) | np.isclose(np.abs(along_t), t / 2, atol=1e-12)
    assert rim.all()
    np.testing.assert_allclose(np.sort(np.unique(np.round(along_t, 12))), [-t / 2, t / 2])
    np.testing.assert_allclose(along_T, 0.0, atol=1e-12)


def ribbon_row_size(shape, n):
    """Vertices per sample of an open ribbon: V = n·m + 2·(m - 3) (two caps of m - 4 rim points + centre)."""
    m, rem = divmod(len(shape.mesh.vertices) + 6, n + 2)
    assert rem == 0
    return m


def test_ribbon_two_tone_colours_front_and_back(helix):
    f = discrete_parallel_transport(helix)
    s = ribbon(helix, f, axis=1, two_tone=("N", (1.0, 0.0, 0.0)))
    # which way each vertex's face looks, in terms of B of its sample
    n = len(helix)
    rows = s.normals[: n * 8].reshape(n, 8, 3)
    facing = np.einsum("nsk,nk->ns", rows, f[:, :, 2]).ravel()
    cols = s.colours[: n * 8]
    front, back, edge = facing > 0.5, facing < -0.5, np.abs(facing) < 0.5
    assert front.sum() == back.sum() == edge.sum() / 2 > 0
    np.testing.assert_allclose(cols[front], np.tile(MATERIALS["N"].colour, (front.sum(), 1)))
    np.testing.assert_allclose(cols[back], np.tile((1.0, 0.0, 0.0), (back.sum(), 1)))
    np.testing.assert_allclose(cols[edge], np.tile(MATERIALS["curve"].colour, (edge.sum(), 1)))


def test_ribbon_faces_have_flat_normals(helix):
    f = discrete_parallel_transport(helix)
    s = ribbon(helix, f, axis=2, width=0.2, thickness=0.02)
    n = len(helix)
    rows = s.normals[: n * 8].reshape(n, 8, 3)
    for k, col, sign in ((0, 1, 1), (1, 2, 1), (2, 1, -1), (3, 2, -1)):
        np.testing.assert_allclose(rows[:, 2 * k], sign * f[:, :, col], atol=1e-12)
        np.testing.assert_allclose(rows[:, 2 * k + 1], sign * f[:, :, col], atol=1e-12)


def belt_frames(u, s):
    """Cross-section frames of the belt trick's shrinking 4π loop (docs/design.md §4, Part I):
    columns R(q)z, R(q)x, R(q)y, so T tilts away from the straight belt, even reverses."""
    phi, psi = 2 * np.pi * u, 0.5 * np.pi * (1 - s)
    c, sn = np.cos(psi), np.sin(psi)
    w, x, y, z = c * c + sn * sn * np.cos(phi), 0 * u, sn * c * (1 - np.cos(phi)), sn * np.sin(phi)
    R = np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )
    return R[:, :, [2, 0, 1]]


@pytest.mark.parametrize("s", [0.0, 0.4, 0.6, 1.0])
def test_ribbon_follows_orientation_frames_whose_tangent_reverses(solid, s):
    u = np.linspace(0, 1, 161)
    p = np.outer(u, [0, 0, 2.4])
    f = belt_frames(u, s)
    if 0 < s < 1:
        assert (f[:, 2, 0] < 0).any()  # T points down the belt somewhere
    r = ribbon(p, f, axis=1, width=0.55, thickness=0.02, material="T", two_tone="B")
    solid(r)
    m = ribbon_row_size(r, len(p))
    rows = np.asarray(r.mesh.vertices[: len(p) * m]).reshape(len(p), m, 3) - p[:, None]
    assert np.abs(np.einsum("nsk,nk->ns", rows, f[:, :, 1])).max() == pytest.approx(0.55 / 2, abs=1e-12)
    # edges "T" (the material), the back "B": the back never swaps sides along the belt
    back = np.all(np.isclose(r.colours[: len(p) * m], MATERIALS["B"].colour), axis=1).reshape(len(p), m)
    assert (back.sum(axis=1) == back[0].sum()).all() and (back == back[0]).all()
    normals = r.normals[: len(p) * m].reshape(len(p), m, 3)
    bn = normals[:, np.argmax(back[0])]
    assert np.einsum("nk,nk->n", bn[1:], bn[:-1]).min() > 0.9  # the back's normal turns continuously
    two = ribbon(p, f, axis=1, width=0.55, thickness=0.02, material="T", two_tone=("north", "B"))
    front = np.all(np.isclose(two.colours, MATERIALS["north"].colour), axis=1)
    back2 = np.all(np.isclose(two.colours, MATERIALS["B"].colour), axis=1)
    assert front.sum() == back2.sum() == back.sum()  # both wide faces, same split


def test_twisted_ribbon_splits_its_wide_faces():
    """A 4π twist over 160 samples: one quad across would fold by more than the thickness."""
    u = np.linspace(0, 1, 161)
    p = np.outer(u, [0, 0, 2.4])
    f = belt_frames(u, 0.0)  # T along the belt: the exact volume is width·thickness·length
    exact = 0.55 * 0.02 * 2.4
    volumes = {}
    for ws in (1, None):
        r = ribbon(p, f, width=0.55, thickness=0.02, width_segments=ws)
        volumes[ws] = solid_volume(r)
    assert abs(volumes[1] / exact - 1) > 0.2
    assert abs(volumes[None] / exact - 1) < 0.08


def solid_volume(shape):
    import trimesh

    m = trimesh.Trimesh(shape.mesh.vertices, shape.mesh.faces, process=False)
    m.merge_vertices(merge_norm=True)
    return m.volume


def test_closed_half_twisted_ribbon_is_a_moebius_band(solid):
    u = 2 * np.pi * np.arange(200) / 200
    p = np.stack([np.cos(u), np.sin(u), np.zeros_like(u)], axis=1)
    f = twist_frames(discrete_parallel_transport(p, closed=True), u / 2)  # half a turn in total
    r = ribbon(p, f, width=0.3, thickness=0.02, closed=True, two_tone=("north", "south"))
    m = solid(r)
    assert m.volume == pytest.approx(0.3 * 0.02 * 2 * np.pi, rel=0.05)


def test_ribbon_width_along_curve_raises():
    u = np.linspace(0, 1, 10)
    p = np.outer(u, [0, 0, 1.0])
    f = np.broadcast_to(np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]]), (10, 3, 3))  # N = z
    with pytest.raises(ValueError, match="lies along the curve at point 0"):
        ribbon(p, f)


# --- bad input -------------------------------------------------------------------------


def test_bad_tube_inputs(helix):
    f = discrete_parallel_transport(helix)
    bad = helix.copy()
    bad[5, 1] = np.nan
    cases = [
        (lambda: frame_tube(bad, f), "finite; point 5"),
        (lambda: frame_tube(helix[:1], f[:1]), "at least 2 points"),
        (lambda: frame_tube(helix, f[:, :, :2]), r"frames must have shape \(200, 3, 3\)"),
        (lambda: frame_tube(helix, f[:-1]), r"frames must have shape \(200, 3, 3\)"),
        (lambda: frame_tube(helix, 2 * f), "frame 0 is not orthonormal"),
        (lambda: frame_tube(helix, f * np.array([1, 1, -1])), "frame 0 is left-handed"),
        (lambda: frame_tube(helix, f * np.array([-1, -1, 1])), "points against segment 0"),
        (lambda: frame_tube(helix, f, radius=0), "radius must be a positive"),
        (lambda: frame_tube(helix, f, radius=-1), "radius must be a positive"),
        (lambda: frame_tube(helix, f, sides=2), "sides must be at least 3"),
        (lambda: frame_tube(helix, f, colours=np.ones((3, 3))), r"colours must have shape \(200, 3\)"),
        (lambda: frame_tube(helix, f, stripe="nope"), "unknown material 'nope'"),
        (lambda: curve_tube(np.repeat(helix, 2, axis=0)), "zero speed: points 0 and 1"),
        (lambda: curve_tube(helix, radius=0.0), "radius must be a positive"),
        (lambda: ribbon(helix, f, axis=0), "axis must be 1"),
        (lambda: ribbon(helix, f, width=0), "width must be a positive"),
        (lambda: ribbon(helix, f, thickness=-0.1), "thickness must be a positive"),
        (lambda: ribbon(helix, f, colours=np.ones((200, 3)), two_tone=("N", "B")), "not both"),
        (lambda: ribbon(helix, f, two_tone=("N",)), r"two_tone must be a back colour or a pair"),
        (lambda: ribbon(helix, f, two_tone=("N", "B", "T")), r"two_tone must be a back colour or a pair"),
        (lambda: ribbon(helix, f, two_tone=("N", (2.0, 0, 0))), "linear RGB values in"),
    ]
    for build, match in cases:
        with pytest.raises(ValueError, match=match):
            build()
