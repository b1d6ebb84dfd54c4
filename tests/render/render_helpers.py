"""Small trimesh-built stages for the render tests (independent of pipeline.geometry)."""

from __future__ import annotations

import numpy as np
import trimesh

from pipeline.geometry.shape import Shape
from pipeline.palette import Material
from pipeline.stage import Camera, Label, Stage


def sphere(centre, radius, material="marker", subdivisions=3, name="sphere") -> Shape:
    m = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    m.apply_translation(np.asarray(centre, dtype=float))
    return Shape(m, material, name=name)


def tube(points, radius, material="curve", sides=16, colours=None, name="tube") -> Shape:
    """A closed-ended tube swept along a polyline with parallel-transported frames."""
    p = np.asarray(points, dtype=float)
    t = np.gradient(p, axis=0)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    n0 = np.cross(t[0], [0.0, 0.0, 1.0])
    if np.linalg.norm(n0) < 1e-6:
        n0 = np.cross(t[0], [1.0, 0.0, 0.0])
    n = [n0 / np.linalg.norm(n0)]
    for i in range(1, len(p)):
        v = n[-1] - np.dot(n[-1], t[i]) * t[i]
        n.append(v / np.linalg.norm(v))
    n = np.array(n)
    b = np.cross(t, n)
    phi = np.linspace(0, 2 * np.pi, sides, endpoint=False)
    ring_n = np.cos(phi)[None, :, None] * n[:, None, :] + np.sin(phi)[None, :, None] * b[:, None, :]
    verts = (p[:, None, :] + radius * ring_n).reshape(-1, 3)
    normals = ring_n.reshape(-1, 3)
    faces = []
    m = len(p)
    for i in range(m - 1):
        for k in range(sides):
            a, bb = i * sides + k, i * sides + (k + 1) % sides
            c, d = a + sides, bb + sides
            faces += [[a, bb, d], [a, d, c]]
    # flat caps with their own vertices (crisp rims)
    extra_v, extra_n = [], []
    for end, sign in ((0, -1.0), (m - 1, 1.0)):
        base = len(verts) + len(extra_v)
        extra_v.append(p[end])
        extra_n.append(sign * t[end])
        for k in range(sides):
            extra_v.append(verts[end * sides + k])
            extra_n.append(sign * t[end])
        for k in range(sides):
            i1, i2 = base + 1 + k, base + 1 + (k + 1) % sides
            faces.append([base, i2, i1] if sign < 0 else [base, i1, i2])
    verts = np.vstack([verts, extra_v])
    normals = np.vstack([normals, extra_n])
    mesh = trimesh.Trimesh(verts, np.array(faces), process=False)
    if colours is not None:
        c = np.asarray(colours, dtype=float)
        per_vertex = np.repeat(c, sides, axis=0)
        colours = np.vstack([per_vertex, np.repeat(c[[0]], sides + 1, axis=0), np.repeat(c[[-1]], sides + 1, axis=0)])
    return Shape(mesh, material, normals=normals, colours=colours, name=name)


def arrow(start, end, radius, material, name="arrow") -> list[Shape]:
    start, end = np.asarray(start, float), np.asarray(end, float)
    d = end - start
    length = np.linalg.norm(d)
    head = min(0.3 * length, 6 * radius)
    shaft_end = start + d * (1 - head / length)
    shaft = tube([start + d * s * (1 - head / length) for s in np.linspace(0, 1, 2)], radius, material,
                 name=name + "_shaft")
    cone = trimesh.creation.cone(radius=2.2 * radius, height=head, sections=24)
    # trimesh cone points along +z from z=0
    z = d / length
    x = np.cross(z, [0, 0, 1.0]) if abs(z[2]) < 0.9 else np.cross(z, [1.0, 0, 0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    mtx = np.eye(4)
    mtx[:3, 0], mtx[:3, 1], mtx[:3, 2], mtx[:3, 3] = x, y, z, shaft_end
    cone.apply_transform(mtx)
    return [shaft, Shape(cone, material, name=name + "_head")]


def helix_points(n=200, turns=2.5, radius=0.8, pitch=0.35):
    s = np.linspace(0, 1, n)
    a = 2 * np.pi * turns * s
    return np.column_stack([radius * np.cos(a), radius * np.sin(a), pitch * turns * (s - 0.5) * 2])


def tube_scene(camera: Camera | None = None, floor: bool = True, labels: bool = True) -> Stage:
    """The representative figure: helix tube (hemisphere-coloured), a frame triad, a glass ball."""
    pts = helix_points()
    from pipeline.palette import NORTH, SOUTH

    cols = np.where((np.arange(len(pts)) < len(pts) // 2)[:, None], NORTH, SOUTH)
    objs = [tube(pts, 0.06, "curve", sides=20, colours=cols, name="helix")]
    o = np.array([0.0, 0.0, 0.0])
    objs += arrow(o, [0.7, 0, 0], radius=0.025, material="T", name="T")
    objs += arrow(o, [0, 0.7, 0], radius=0.025, material="N", name="N")
    objs += arrow(o, [0, 0, 0.7], radius=0.025, material="B", name="B")
    objs.append(sphere([1.1, -0.9, -0.55], 0.3, material="glass", subdivisions=4, name="ball"))
    labs = []
    if labels:
        labs = [Label(r"$\hat{\mathbf{T}}$", at=(0.82, 0, 0.05)), Label(r"$\hat{\mathbf{N}}$", at=(0, 0.82, 0.05)),
                Label(r"$\hat{\mathbf{B}}$", at=(0.06, 0, 0.84))]
    return Stage(objects=objs, labels=labs, camera=camera or Camera.looking_at(azimuth=-55, elevation=22),
                 caption="a helix with its frame", floor=floor)


def shell_scene() -> Stage:
    objs = [sphere([0, 0, 0], 1.0, material="shell", subdivisions=4, name="shell")]
    objs += arrow([0, 0, 0], [0.9, 0.3, 0.4], radius=0.03, material="axis", name="n")
    objs.append(sphere([0.4, 0.2, 0.3], 0.06, material=Material("plastic", (0.8, 0.1, 0.1)), name="dot"))
    return Stage(objects=objs, camera=Camera.looking_at(azimuth=-50, elevation=20))
