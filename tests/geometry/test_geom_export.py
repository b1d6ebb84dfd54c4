"""pipeline.geometry.export: PLY / GLB round trips."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import pipeline.geometry as geometry
from pipeline.geometry import arrow, curve_tube, export, sphere, triad
from pipeline.palette import MATERIALS


@pytest.fixture
def shapes(helix):
    colours = np.where((helix[:, 2] > 1)[:, None], MATERIALS["north"].colour, MATERIALS["south"].colour)
    return [curve_tube(helix, 0.05, colours=colours), triad(np.eye(3)), sphere(subdivisions=2, material="ghost")]


def srgb_byte(c):
    c = np.asarray(c)
    return np.rint(255 * np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)).astype(int)


def test_ply_round_trip(tmp_path, shapes):
    flat = geometry.flatten(shapes)
    path = export(shapes, tmp_path / "sub" / "scene.ply")
    assert path.exists()
    back = trimesh.load(path, process=False)
    assert len(back.vertices) == sum(len(s.mesh.vertices) for s in flat)
    assert len(back.faces) == sum(len(s.mesh.faces) for s in flat)
    np.testing.assert_allclose(back.vertices[: len(flat[0].mesh.vertices)], flat[0].mesh.vertices, atol=1e-6)
    # per-vertex colours, sRGB-encoded; material colours elsewhere; opacity as alpha
    rgba = np.asarray(back.visual.vertex_colors)
    np.testing.assert_array_equal(rgba[0, :3], srgb_byte(flat[0].colours[0]))
    last = rgba[-1]
    np.testing.assert_array_equal(last[:3], srgb_byte(MATERIALS["ghost"].colour))
    assert last[3] == round(255 * MATERIALS["ghost"].opacity)
    assert not list(tmp_path.joinpath("sub").glob("*.tmp"))


def test_glb_round_trip(tmp_path, shapes):
    flat = geometry.flatten(shapes)
    path = export(shapes, tmp_path / "scene.glb")
    back = trimesh.load(path, process=False)
    assert isinstance(back, trimesh.Scene)
    geoms = [back.geometry[k] for k in sorted(back.geometry)]
    assert [len(g.vertices) for g in geoms] == [len(s.mesh.vertices) for s in flat]
    assert sorted(back.geometry)[1] == "001_triad.T"
    # glTF vertex colours are linear
    rgba = np.asarray(geoms[1].visual.vertex_colors)
    np.testing.assert_array_equal(rgba[0, :3], np.rint(255 * np.asarray(MATERIALS["T"].colour)))


def test_single_shape(tmp_path):
    s = arrow((0, 0, 0), (1, 0, 0))
    back = trimesh.load(export(s, tmp_path / "a.PLY"), process=False)
    assert len(back.vertices) == len(s.mesh.vertices)


def test_bad_exports(tmp_path):
    with pytest.raises(ValueError, match=r"unknown suffix '\.obj'; supported: \.ply, \.glb"):
        export(sphere(), tmp_path / "x.obj")
    with pytest.raises(ValueError, match="unknown suffix ''"):
        export(sphere(), tmp_path / "x")
    with pytest.raises(ValueError, match="no shapes"):
        export([], tmp_path / "x.ply")
    assert not list(tmp_path.iterdir())
