"""pipeline.geometry.surfaces: sphere, shell, disc, great_circle, sphere_curve, torus."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.geometry import disc, great_circle, shell, sphere, sphere_curve, torus


def test_sphere(solid):
    s = sphere((0.1, 0.2, 0.3), 2.0)
    m = solid(s)
    d = np.asarray(s.mesh.vertices) - [0.1, 0.2, 0.3]
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 2.0)
    np.testing.assert_allclose(s.normals, d / 2.0, atol=1e-12)
    assert m.volume == pytest.approx(4 / 3 * np.pi * 8, rel=0.01)
    assert s.material == "glass" and len(s.mesh.vertices) == 2562


def test_shell_is_a_thin_closed_solid(solid):
    s = shell((0, 0, 1), 1.0, thickness=0.05)
    m = solid(s)
    assert m.volume == pytest.approx(4 / 3 * np.pi * (1 - 0.95**3), rel=0.02)
    assert len(m.split(only_watertight=True)) == 2
    d = np.asarray(s.mesh.vertices) - [0, 0, 1]
    r = np.linalg.norm(d, axis=1)
    inner = r < 0.975
    np.testing.assert_allclose(r[inner], 0.95)
    np.testing.assert_allclose(r[~inner], 1.0)
    # the inner sphere faces the centre
    np.testing.assert_allclose(s.normals[inner], -d[inner] / 0.95, atol=1e-12)
    assert s.material == "shell"


def test_disc(solid):
    normal = np.array([1.0, 2.0, 2.0]) / 3
    s = disc((1, 0, 0), normal, radius=0.8, thickness=0.02)
    m = solid(s)
    d = np.asarray(s.mesh.vertices) - [1, 0, 0]
    h = d @ normal
    np.testing.assert_allclose(np.abs(h), 0.01, atol=1e-12)
    assert np.linalg.norm(d - np.outer(h, normal), axis=1).max() == pytest.approx(0.8)
    assert m.volume == pytest.approx(np.pi * 0.64 * 0.02, rel=0.01)
    # flat faces shade flat, the rim shades radially
    faces = np.abs(np.abs(s.normals @ normal) - 1) < 1e-12
    rim = np.abs(s.normals @ normal) < 1e-12
    assert faces.sum() + rim.sum() == len(d) and rim.sum() == 2 * 96


def test_great_circle(solid):
    normal = np.array([0.0, 1.0, 1.0]) / np.sqrt(2)
    s = great_circle(normal, radius=1.5, center=(0, 0, 1), tube_radius=0.02)
    solid(s)
    d = np.asarray(s.mesh.vertices) - [0, 0, 1]
    h = d @ normal
    rho = np.linalg.norm(d - np.outer(h, normal), axis=1)
    # every vertex is within tube_radius of the circle, and the tube is round
    np.testing.assert_allclose(np.hypot(rho - 1.5, h), 0.02, rtol=1e-3)


@pytest.mark.parametrize("closed", [False, True])
def test_sphere_curve_sits_on_the_sphere(solid, closed):
    u = np.linspace(0, 2 * np.pi, 150, endpoint=not closed)
    # a wobbly loop at varying distances from the centre: projected radially
    pts = np.stack([np.cos(u), np.sin(u), 0.4 * np.sin(3 * u)], axis=1) * (1 + 0.3 * np.cos(u))[:, None]
    c = np.array([0.5, 0.0, -0.2])
    s = sphere_curve(pts + c, radius=1.2, center=c, tube_radius=0.012, closed=closed)
    solid(s)
    r = np.linalg.norm(np.asarray(s.mesh.vertices) - c, axis=1)
    assert np.abs(r - 1.2 * 1.002).max() <= 0.012 * (1 + 1e-9)
    assert r.max() > 1.2 * 1.002 + 0.011 and r.min() < 1.2 * 1.002 - 0.011  # a real tube around it


def test_torus(solid):
    m = solid(torus(1.0, 0.25, normal=(0, 0, 1)))
    assert m.volume == pytest.approx(2 * np.pi**2 * 1.0 * 0.25**2, rel=0.01)


@pytest.mark.parametrize(
    "build, match",
    [
        (lambda: sphere(radius=0), "radius must be a positive"),
        (lambda: sphere(center=(0, np.inf, 0)), "center must be a finite"),
        (lambda: shell(radius=1.0, thickness=1.0), "thickness .* must be smaller than radius"),
        (lambda: shell(thickness=0), "thickness must be a positive"),
        (lambda: disc(normal=(0, 0, 0)), "axis must be non-zero"),
        (lambda: disc(radius=-1), "radius must be a positive"),
        (lambda: great_circle(radius=0), "radius must be a positive"),
        (lambda: great_circle(tube_radius=0), "radius must be a positive"),
        (lambda: sphere_curve([[1, 0, 0], [0, 0, 0], [0, 1, 0]]), "point 1 is at the sphere's centre"),
        (lambda: sphere_curve([[1, 0, 0], [np.nan, 1, 0]]), "points must be finite"),
        (lambda: sphere_curve([[1, 0, 0]]), "at least 2 points"),
        (lambda: sphere_curve([[1, 0, 0], [2, 0, 0]]), "zero speed"),
        (lambda: sphere_curve([[1, 0, 0], [0, 1, 0]], lift=0), "lift must be a positive"),
        (lambda: torus(1.0, 1.5), "minor_radius must be smaller"),
    ],
)
def test_bad_surface_inputs(build, match):
    with pytest.raises(ValueError, match=match):
        build()


def test_plate(solid):
    from pipeline.geometry import plate

    s = plate((0.5, 0, 0.2), across=(1, 1, 0), up=(0, 0, 2), width=1.2, height=0.5, thickness=0.02)
    m = solid(s)
    assert m.volume == pytest.approx(1.2 * 0.5 * 0.02, rel=1e-9)
    d = np.asarray(s.mesh.vertices) - [0.5, 0, 0.2]
    a, u = np.array([1, 1, 0]) / np.sqrt(2), np.array([0, 0, 1.0])
    np.testing.assert_allclose(np.abs(d @ a).max(), 0.6)
    np.testing.assert_allclose(np.abs(d @ u).max(), 0.25)
    np.testing.assert_allclose(np.abs(d @ np.cross(a, u)).max(), 0.01)
    with pytest.raises(ValueError, match="must not be parallel"):
        plate((0, 0, 0), (1, 0, 0), (2, 0, 0), 1, 1)
    with pytest.raises(ValueError, match="width"):
        plate((0, 0, 0), (1, 0, 0), (0, 1, 0), 0, 1)


def test_grid_surface_torus_is_a_closed_outward_solid(solid):
    from pipeline.geometry import grid_surface

    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 48, endpoint=False), np.linspace(0, 2 * np.pi, 24, endpoint=False),
                       indexing="ij")
    R, r = 1.0, 0.3
    pts = np.stack([(R + r * np.cos(v)) * np.cos(u), (R + r * np.cos(v)) * np.sin(u), r * np.sin(v)], -1)
    s = grid_surface(pts, wrap_u=True, wrap_v=True)
    m = solid(s)
    assert m.volume == pytest.approx(2 * np.pi**2 * R * r**2, rel=0.02)
    with pytest.raises(ValueError, match="shape"):
        grid_surface(np.zeros((3, 3)))
