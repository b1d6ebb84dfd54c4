"""Shared checks for the geometry tests: every builder must return closed, outward solids."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from pipeline.algebra.frames import discrete_parallel_transport


def assert_closed_solid(shape) -> trimesh.Trimesh:
    """Finite, no degenerate faces, shading normals unit and on the outside of every
    face, and (after merging split vertices by position) watertight, consistently
    wound, with positive volume.  Returns the merged mesh."""
    v = np.asarray(shape.mesh.vertices, dtype=np.float64)
    f = np.asarray(shape.mesh.faces)
    assert np.isfinite(v).all(), f"{shape.name}: non-finite vertices"
    assert f.min() >= 0 and f.max() < len(v), f"{shape.name}: face index out of range"
    scale = float(np.ptp(v, axis=0).max())
    cross = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    area = 0.5 * np.linalg.norm(cross, axis=1)
    assert area.min() > 1e-10 * scale**2, f"{shape.name}: degenerate face (area {area.min():.3e})"

    normals = shape.vertex_normals()
    assert normals.shape == v.shape
    assert np.isfinite(normals).all()
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-9)
    face_n = cross / np.linalg.norm(cross, axis=1, keepdims=True)
    agree = np.einsum("fk,fvk->fv", face_n, normals[f])
    assert agree.min() > 0.0, f"{shape.name}: a shading normal points against its face ({agree.min():.3f})"

    merged = trimesh.Trimesh(v.copy(), f.copy(), process=False)
    merged.merge_vertices(merge_norm=True)
    assert merged.is_watertight, f"{shape.name}: not watertight after merge_vertices"
    assert merged.is_winding_consistent, f"{shape.name}: inconsistent winding"
    assert merged.volume > 0, f"{shape.name}: inward-facing (volume {merged.volume})"
    return merged


@pytest.fixture
def solid():
    return assert_closed_solid


def helix_points(n=200, a=1.0, b=0.4, turns=2.0):
    t = np.linspace(0.0, 2 * np.pi * turns, n)
    return np.stack([a * np.cos(t), a * np.sin(t), b * t], axis=1)


def trefoil_points(n=240):
    u = 2 * np.pi * np.arange(n) / n
    return np.stack([np.sin(u) + 2 * np.sin(2 * u), np.cos(u) - 2 * np.cos(2 * u), -np.sin(3 * u)], axis=1)


@pytest.fixture
def make_helix():
    """helix_points(n, a, b, turns): (n, 3) samples of (a cos t, a sin t, b t)."""
    return helix_points


@pytest.fixture
def make_trefoil():
    """trefoil_points(n): (n, 3) samples of a closed trefoil, first point not repeated."""
    return trefoil_points


@pytest.fixture
def helix():
    return helix_points()


@pytest.fixture
def trefoil():
    """A closed (2,3) torus knot whose parallel-transport frames do not close."""
    p = trefoil_points()
    return p, discrete_parallel_transport(p, closed=True)
