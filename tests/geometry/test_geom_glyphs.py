"""pipeline.geometry.glyphs: arrow, triad, angle_arc, arc_midpoint, marker, revolve."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.geometry import angle_arc, arc_midpoint, arrow, marker, revolve, triad


def rodrigues(axis, angle):
    """R = I + sin θ K + (1 - cos θ) K², written out independently of the builders."""
    n = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def random_rotation(seed):
    q = np.random.default_rng(seed).normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


# --- arrows -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "start, end, kw",
    [
        ((0, 0, 0), (1, 0, 0), {}),
        ((0.3, -1, 2), (-0.5, 0.4, 1.1), {"radius": 0.05, "sides": 12}),
        ((0, 0, 0), (0, 0, -0.1), {}),  # short: the head shrinks
        ((0, 0, 0), (0, 0.2, 0), {"head_length": 0.2}),  # all head
    ],
)
def test_arrow_is_solid_from_start_to_end(solid, start, end, kw):
    s = arrow(start, end, **kw)
    solid(s)
    a, b = np.asarray(start, float), np.asarray(end, float)
    d = (b - a) / np.linalg.norm(b - a)
    v = np.asarray(s.mesh.vertices)
    along = (v - a) @ d
    assert along.min() == pytest.approx(0.0, abs=1e-12)
    assert along.max() == pytest.approx(np.linalg.norm(b - a), abs=1e-12)
    # the tip is the point `end` itself, the base is centred on `start`
    assert np.linalg.norm(v - b, axis=1).min() < 1e-12
    assert np.linalg.norm(v - a, axis=1).min() < 1e-12
    base = v[np.abs(along) < 1e-12]
    np.testing.assert_allclose(base.mean(axis=0), a, atol=1e-12)


def test_arrow_shape_and_crease_normals():
    s = arrow((0, 0, 0), (0, 0, 1), radius=0.03)
    v, n = np.asarray(s.mesh.vertices), s.normals
    r = np.hypot(v[:, 0], v[:, 1])
    assert r.max() == pytest.approx(2.2 * 0.03)
    # the shaft: radius 0.03 with radial normals; base cap: normal -z
    shaft = (np.abs(r - 0.03) < 1e-12) & (np.abs(n[:, 2]) < 1e-12)
    assert shaft.sum() >= 2 * 24
    np.testing.assert_allclose(n[shaft][:, :2], v[shaft][:, :2] / 0.03, atol=1e-12)
    base = np.abs(v[:, 2]) < 1e-12
    np.testing.assert_allclose(n[base & ~shaft], np.broadcast_to([0, 0, -1], n[base & ~shaft].shape))
    # creases are split: the same base-rim position appears with both normals
    rim = base & (np.abs(r - 0.03) < 1e-12)
    assert {tuple(np.round(x, 6)) for x in n[rim]} >= {(0.0, 0.0, -1.0)}
    assert rim.sum() == 2 * 24
    # cone side normals tilt forward by atan(head_radius / head_length)
    hl, hr = 6 * 0.03, 2.2 * 0.03
    cone = n[:, 2] > 1e-6
    np.testing.assert_allclose(n[cone][:, 2], hr / np.hypot(hl, hr), atol=1e-12)


def test_triad_arrows_follow_columns_with_materials(solid):
    f = random_rotation(1)
    o = np.array([0.5, -0.2, 1.0])
    arrows = triad(f, origin=o, length=1.5)
    assert [a.material for a in arrows] == ["T", "N", "B"]
    for k, a in enumerate(arrows):
        solid(a)
        v = np.asarray(a.mesh.vertices)
        tip = o + 1.5 * f[:, k]
        assert np.linalg.norm(v - tip, axis=1).min() < 1e-12
        off = v - o
        # every vertex lies within the head radius of the column's line
        perp = off - np.outer(off @ f[:, k], f[:, k])
        assert np.linalg.norm(perp, axis=1).max() <= 2.2 * 0.03 + 1e-12
        assert (off @ f[:, k]).min() >= -1e-12


def test_triad_ghost_style_and_custom_materials():
    assert [a.material for a in triad(np.eye(3), style="ghost")] == ["ghost"] * 3
    assert [a.material for a in triad(np.eye(3), materials=("frenet", "north", "south"))] == [
        "frenet",
        "north",
        "south",
    ]
    reflected = triad(np.diag([1.0, 1.0, -1.0]))  # reflections are allowed
    assert np.asarray(reflected[2].mesh.vertices)[:, 2].min() == pytest.approx(-1.0)


# --- angle arcs ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "axis, angle, start, center",
    [
        ((0, 0, 1), 2 * np.pi / 3, (1, 0, 0), (0, 0, 0)),
        ((1, 1, 2), 1.2, None, (0.2, 0.1, -0.3)),
        ((0, 1, 0), -2.5, (0, 0, 2), (0, 0, 0)),
        ((1, -2, 0.5), 5.0, (2, 1, 0), (1, 1, 1)),
    ],
)
def test_angle_arc_endpoints_and_midpoint(solid, axis, angle, start, center):
    radius = 0.6
    s = angle_arc(axis, angle, radius=radius, start=start, center=center)
    solid(s)
    n = np.asarray(axis, float) / np.linalg.norm(axis)
    if start is None:
        e = np.eye(3)[np.argmin(np.abs(n))]
        start = e - (e @ n) * n
    s0 = np.asarray(start, float) / np.linalg.norm(start)
    assert abs(s0 @ n) < 1e-12
    c = np.asarray(center, float)
    p0 = c + radius * s0
    p1 = c + radius * rodrigues(n, angle) @ s0
    v = np.asarray(s.mesh.vertices)
    assert np.linalg.norm(v - p0, axis=1).min() < 1e-9  # start-cap centre
    assert np.linalg.norm(v - p1, axis=1).min() < 1e-9  # arrowhead tip
    mid = arc_midpoint(axis, angle, radius=radius, start=start, center=center)
    np.testing.assert_allclose(mid, c + radius * rodrigues(n, angle / 2) @ s0, atol=1e-12)
    out = arc_midpoint(axis, angle, radius=radius, start=start, center=center, outset=0.1)
    np.testing.assert_allclose(out, c + (radius + 0.1) * rodrigues(n, angle / 2) @ s0, atol=1e-12)
    # the whole arc stays on its circle (within the head's radius)
    rel = v - c
    height = rel @ n
    dist = np.linalg.norm(rel - np.outer(height, n), axis=1)
    assert np.abs(dist - radius).max() <= 2.5 * 0.015 + 1e-9
    assert np.abs(height).max() <= 2.5 * 0.015 + 1e-9


def test_angle_arc_without_head_ends_on_the_arc(solid):
    s = angle_arc((0, 0, 1), 1.0, radius=1.0, start=(1, 0, 0), arrowhead=False)
    solid(s)
    v = np.asarray(s.mesh.vertices)
    assert np.linalg.norm(v - [np.cos(1.0), np.sin(1.0), 0], axis=1).min() < 1e-12
    assert np.hypot(v[:, 0], v[:, 1]).max() <= 1.0 + 0.015 + 1e-12


def test_four_pi_arc_rises_so_turns_do_not_overlap(solid):
    tr = 0.015
    s = angle_arc((0, 0, 1), 4 * np.pi, radius=0.5, start=(1, 0, 0), tube_radius=tr)
    solid(s)
    v = np.asarray(s.mesh.vertices)
    # the tip is at R(4π)·start lifted by two turns of the pitch
    pitch = 4.5 * tr
    assert np.linalg.norm(v - [0.5, 0, 2 * pitch], axis=1).min() < 1e-9
    assert np.linalg.norm(v - [0.5, 0, 0], axis=1).min() < 1e-9  # start cap centre
    assert pitch > (2.5 + 1.0) * tr  # head plus tube fit between turns
    mid = arc_midpoint((0, 0, 1), 4 * np.pi, radius=0.5, start=(1, 0, 0), tube_radius=tr)
    np.testing.assert_allclose(mid, [0.5, 0, pitch], atol=1e-12)
    # a small angle stays flat
    flat = np.asarray(angle_arc((0, 0, 1), 1.0, radius=0.5).mesh.vertices)
    assert np.abs(flat[:, 2]).max() <= 2.5 * tr + 1e-12


# --- markers and revolve -------------------------------------------------------------


def test_marker_is_a_small_sphere(solid):
    s = marker((1, 2, 3), radius=0.07)
    solid(s)
    d = np.asarray(s.mesh.vertices) - [1, 2, 3]
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 0.07)
    np.testing.assert_allclose(s.normals, d / 0.07, atol=1e-12)
    assert s.material == "marker"


def test_revolve_cone_and_cylinder(solid):
    cyl = revolve([[(0, 0), (1, 0)], [(1, 0), (1, 2)], [(1, 2), (0, 2)]], axis=(1, 0, 0), sides=32)
    m = solid(cyl)
    ideal = np.pi * 2 * (32 / (2 * np.pi)) * np.sin(2 * np.pi / 32)  # inscribed polygon prism
    assert m.volume == pytest.approx(ideal, rel=1e-9)
    assert np.asarray(cyl.mesh.vertices)[:, 0].max() == pytest.approx(2.0)


# --- bad input -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "build, match",
    [
        (lambda: arrow((1, 1, 1), (1, 1, 1)), "zero-length arrow"),
        (lambda: arrow((0, 0, 0), (1, 0, 0), radius=0), "radius must be a positive"),
        (lambda: arrow((0, 0, 0), (1, 0, 0), radius=0.1, head_radius=0.05), "must exceed the shaft"),
        (lambda: arrow((0, 0, 0), (1, 0, 0), head_length=2.0), "exceeds the arrow's length"),
        (lambda: arrow((0, 0, np.nan), (1, 0, 0)), "start must be a finite 3-vector"),
        (lambda: triad(np.eye(2)), "3x3 matrix"),
        (lambda: triad(2 * np.eye(3)), "not orthonormal"),
        (lambda: triad(np.eye(3), style="glow"), "unknown triad style"),
        (lambda: triad(np.eye(3), length=-1), "length must be a positive"),
        (lambda: angle_arc((0, 0, 0), 1.0), "axis must be non-zero"),
        (lambda: angle_arc((0, 0, 1), 0.0), "angle must be finite and non-zero"),
        (lambda: angle_arc((0, 0, 1), 1.0, start=(0, 0, 3)), "not be parallel to axis"),
        (lambda: angle_arc((0, 0, 1), 1.0, radius=0), "radius must be a positive"),
        (lambda: angle_arc((0, 0, 1), 1.0, tube_radius=-0.1), "tube_radius must be a positive"),
        (lambda: arc_midpoint((0, 0, 1), np.nan), "angle must be finite"),
        (lambda: marker((0, 0, 0), radius=0), "radius must be a positive"),
        (lambda: revolve([[(0, 0), (1, 0)], [(1, 0), (0, 1)]], sides=2), "sides must be at least 3"),
        (lambda: revolve([[(0, 0), (-1, 0)]]), "negative radius"),
        (lambda: revolve([[(0, 0), (1, 0), (1, 0)]]), "repeats a point"),
        (lambda: revolve([[(0, 0)]]), r"section 0 must be a finite \(k >= 2, 2\)"),
    ],
)
def test_bad_glyph_inputs(build, match):
    with pytest.raises(ValueError, match=match):
        build()


# --- roles and anchors (read by pipeline.lint; never rendered) -------------------------


def test_glyphs_record_their_role_and_anchor_points():
    a = arrow((0.1, 0.2, 0.3), (1.0, -0.5, 2.0))
    assert a.role == "arrow" and a.anchor == ((0.1, 0.2, 0.3), (1.0, -0.5, 2.0))
    R = random_rotation(3)
    axes = triad(R, origin=(1, 2, 3), length=0.7)
    assert [s.role for s in axes] == ["axis"] * 3
    for k, s in enumerate(axes):
        np.testing.assert_allclose(s.anchor, [(1, 2, 3), np.array([1, 2, 3]) + 0.7 * R[:, k]], atol=1e-12)
        # the anchor's tip is the cone's apex
        assert np.linalg.norm(np.asarray(s.mesh.vertices) - s.anchor[1], axis=1).min() < 1e-12
    assert marker((0, 0, 0)).role == "" and marker((0, 0, 0)).anchor == ()


@pytest.mark.parametrize("angle, pitch", [(2.0, None), (-1.2, None), (4 * np.pi, 0.1)])
def test_an_arc_anchor_is_its_centre_and_points_along_the_arc(angle, pitch):
    n, c, r = np.array([1.0, 2.0, 2.0]) / 3, np.array([0.3, -0.2, 0.5]), 0.6
    start = np.cross(n, [0.0, 0.0, 1.0])
    s = angle_arc(n, angle, radius=r, start=start, center=c, pitch=pitch)
    assert s.role == "arc"
    p = np.asarray(s.anchor)
    np.testing.assert_allclose(p[0], c)
    rim = p[1:] - c
    radial = rim - np.outer(rim @ n, n)
    np.testing.assert_allclose(np.linalg.norm(radial, axis=1), r, atol=1e-12)
    np.testing.assert_allclose(radial[0] / r, start / np.linalg.norm(start), atol=1e-12)
    # the last point is the arrowhead's tip: the end of the turn by `angle` about n
    tip = rodrigues(n, angle) @ (r * start / np.linalg.norm(start))
    np.testing.assert_allclose(radial[-1], tip - (tip @ n) * n, atol=1e-12)
    assert np.linalg.norm(np.asarray(s.mesh.vertices) - p[-1], axis=1).min() < 1e-9


def test_moving_a_glyph_moves_its_anchor_and_keeps_its_role():
    a = arrow((0, 0, 0), (0, 0, 1))
    m = np.eye(4)
    m[:3, :3] = rodrigues([1, 0, 0], np.pi / 2)
    m[:3, 3] = (1, 2, 3)
    b = a.transformed(m)
    assert b.role == "arrow"
    np.testing.assert_allclose(b.anchor, [(1, 2, 3), (1, 1, 3)], atol=1e-12)


def test_a_role_must_be_known_and_anchored():
    a = arrow((0, 0, 0), (0, 0, 1))
    with pytest.raises(ValueError, match="unknown role"):
        a.tagged("banner", a.anchor)
    with pytest.raises(ValueError, match="anchor"):
        a.tagged("arc", [(0, 0, 0)])


@pytest.mark.parametrize("angle,outset,pitch", [(0.8, 0.0, None), (-2.0, 0.12, None), (4 * np.pi, 0.1, 0.2),
                                                (np.pi, 0.05, None)])
def test_an_arc_gives_its_own_label_anchor(angle, outset, pitch):
    kw = dict(radius=0.6, start=(1.0, 0.2, 0.0), center=(0.3, -0.2, 0.5), pitch=pitch)
    arc = angle_arc((0.2, 0.1, 1.0), angle, **kw)
    np.testing.assert_allclose(arc.label_at(outset), arc_midpoint((0.2, 0.1, 1.0), angle, outset=outset, **kw),
                               atol=1e-12)
    with pytest.raises(ValueError, match="needs an angle arc"):
        arrow((0, 0, 0), (1, 0, 0)).label_at()
