"""Helpers shared by the Part I figures: one camera for every step, orbit directions, spiral arcs."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import trimesh

from pipeline.geometry import curve_tube, revolve
from pipeline.geometry.shape import Shape
from pipeline.scene import Camera, Stage


def view_direction(azimuth: float, elevation: float) -> np.ndarray:
    """Unit vector from the target towards a `Camera.looking_at(azimuth=, elevation=)` camera."""
    az, el = np.radians(azimuth), np.radians(elevation)
    return np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])


def screen_right(azimuth: float) -> np.ndarray:
    """The image's rightward direction (horizontal) for a camera at `azimuth`: lay panels out along it."""
    az = np.radians(azimuth)
    return np.array([-np.sin(az), np.cos(az), 0.0])


def steady_camera(camera: Camera, stages, limit: int = 6000) -> Camera:
    """`camera` fitted once to the union of every step's geometry and labels, so all steps share one view
    (docs/design.md §3: the placed camera is the same for every step of a figure)."""
    pts = np.concatenate([s.fit_points() for s in stages])
    pts = pts[:: max(1, len(pts) // limit)]
    return replace(camera, frame=tuple(map(tuple, pts)))


def with_steady_camera(build, steps: int, camera: Camera):
    """Stage of each step from `build(step) -> Stage`, all with one `steady_camera` (cached per figure)."""
    cache = {}

    def stage(step: int) -> Stage:
        if "camera" not in cache:
            cache["camera"] = steady_camera(camera, [build(k) for k in range(steps)])
        return replace(build(step), camera=cache["camera"])

    return stage


def spiral_arc(axis, angle: float, r0: float, r1: float, *, start, center=(0.0, 0.0, 0.0),
               tube_radius: float = 0.014, material="angle", name: str = "spiral_arc") -> Shape:
    """An angle arc whose radius grows linearly from `r0` to `r1`: a turn of more than 2π reads as
    a spiral (a plain arc would run over itself), with a cone whose tip is the end point.

    The arc is ``center + r(φ)·(cos φ ŝ + sin φ n̂ × ŝ)``, ``r(φ) = r0 + (r1 − r0) φ/angle``, φ from 0 to
    `angle` (right-hand rule about `axis`; ŝ = the unit part of `start` perpendicular to it).
    """
    n = np.asarray(axis, float) / np.linalg.norm(axis)
    s = np.asarray(start, float)
    s = s - (s @ n) * n
    s /= np.linalg.norm(s)
    c = np.asarray(center, float)

    def at(phi):
        phi = np.asarray(phi, float)[..., None]
        r = r0 + (r1 - r0) * phi / angle
        return c + r * (np.cos(phi) * s + np.sin(phi) * np.cross(n, s))

    head = 6.0 * tube_radius
    d_head = head / max(r1, 1e-9)
    phis = np.linspace(0.0, angle - 0.75 * d_head * np.sign(angle), max(16, int(96 * abs(angle) / (2 * np.pi))))
    tube = curve_tube(at(phis), tube_radius, material=material)
    tip, foot = at(angle), at(angle - d_head * np.sign(angle))
    cone = revolve([[(0.0, 0.0), (2.5 * tube_radius, 0.0)], [(2.5 * tube_radius, 0.0), (0.0, float(np.linalg.norm(
        tip - foot)))]], foot, tip - foot, material=material)
    mesh = trimesh.Trimesh(np.concatenate([tube.mesh.vertices, cone.mesh.vertices]),
                           np.concatenate([tube.mesh.faces, cone.mesh.faces + len(tube.mesh.vertices)]),
                           process=False, validate=False)
    return Shape(mesh, material, np.concatenate([tube.vertex_normals(), cone.vertex_normals()]), None, name)


def spiral_point(axis, angle: float, r0: float, r1: float, *, start, center=(0.0, 0.0, 0.0), at: float):
    """The point at turn `at` (radians) of `spiral_arc` with the same arguments (to place a label)."""
    n = np.asarray(axis, float) / np.linalg.norm(axis)
    s = np.asarray(start, float)
    s = s - (s @ n) * n
    s /= np.linalg.norm(s)
    r = r0 + (r1 - r0) * at / angle
    return np.asarray(center, float) + r * (np.cos(at) * s + np.sin(at) * np.cross(n, s))


def dashed(start, end, *, dashes: int = 9, radius: float = 0.01, material="ghost", fill: float = 0.55) -> list:
    """A dashed straight line from start to end: `dashes` short tubes covering `fill` of its length."""
    a, b = np.asarray(start, float), np.asarray(end, float)
    out = []
    for k in range(dashes):
        t0 = (k + (1 - fill) / 2) / dashes
        t1 = t0 + fill / dashes
        out.append(curve_tube(np.array([a + t0 * (b - a), a + t1 * (b - a)]), radius=radius, material=material))
    return out
