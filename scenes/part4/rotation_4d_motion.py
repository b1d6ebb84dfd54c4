"""Animation: a double rotation x ↦ p(t) x q̄(t) of the tesseract, the cell k = 1 shaded and followed.

The (1, i) plane turns by α = 4πt and the (j, k) plane by β = 2πt
(pipeline.algebra.rotation4d.double_rotation_4d: p = e^{i(α+β)/2}, q = e^{i(β−α)/2}).  The (j, k)
turn is an ordinary 3D turn about i in the picture, once round; the (1, i) turn mixes the depth
coordinate x₀ into i, twice round: the shaded cell passes through the fourth dimension, growing as
its side x₀ = +1 comes nearer the projection centre and shrinking as it recedes, its faces trading
places -- no rigid 3D motion does that.  At t = 1 both angles are whole turns, so the motion loops.
The two dials (as in `rotation_4d`, the still) show the planes' angles.  The cell's rest place stays
as a ghost.  Every frame has the same shapes and vertex counts (the cell is a fixed-topology
hexahedron, not a convex hull) and one camera fitted to every t.
"""

import numpy as np
import trimesh

from pipeline.algebra import rotation4d
from pipeline.scene import Camera, Label, Shape, Stage, arrow, disc, figure, marker, motion_frame

from .rotation_4d import (
    CELL,
    DIAL_RADIUS,
    DIALS_AT,
    EDGE_MATERIALS,
    RIGHT,
    TOWARDS,
    UP,
    VIEW_AZIMUTH,
    VIEW_ELEVATION,
    cell,
    edge_tubes,
    legend,
    project,
    tesseract,
    tesseract_edges,
)

FRAMES = 120
TURNS_1I, TURNS_JK = 2, 1  # whole turns of the (1, i) and the (j, k) plane over the animation


def angles(t: float) -> tuple[float, float]:
    """(α, β): how far the (1, i) and the (j, k) plane have turned at t (constant speed)."""
    return 2 * np.pi * TURNS_1I * float(t), 2 * np.pi * TURNS_JK * float(t)


def pair(t: float) -> tuple[np.ndarray, np.ndarray]:
    """The unit quaternions (p, q) of x ↦ p x q̄ at t."""
    return rotation4d.double_rotation_4d(*angles(t))


def rotated(t: float) -> np.ndarray:
    """(16, 4) tesseract vertices after x ↦ p(t) x q̄(t)."""
    p, q = pair(t)
    return rotation4d.rotate_4d(p, q, tesseract()[0])


def _cell_faces() -> np.ndarray:
    """(12, 3) triangles of the shaded cell over its 8 vertices (in cell()'s order): two per square face."""
    inside, _ = cell()
    local = tesseract()[0][inside][:, :3]  # the cell's vertices' other three coordinates, each ±1
    tris = []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            face = np.flatnonzero(local[:, axis] == sign)  # 4 vertices; order them round the square
            u, v = [a for a in range(3) if a != axis]
            ang = np.arctan2(local[face, v], local[face, u])
            a, b, c, d = face[np.argsort(ang)]
            tris += [(a, b, c), (a, c, d)]
    return np.array(tris)


CELL_FACES = _cell_faces()


def cell_solid(pts: np.ndarray) -> Shape:
    """The shaded cell from its 8 projected vertices (8, 3): 12 flat-shaded triangles, wound outward.

    A central projection keeps the cube's faces flat and the cell convex, so the outward side of each
    triangle is the one away from the vertices' centroid.
    """
    centre = pts.mean(axis=0)
    verts, norms = [], []
    for tri in CELL_FACES:
        a, b, c = pts[tri]
        n = np.cross(b - a, c - a)
        if n @ (a - centre) < 0:
            b, c, n = c, b, -n
        verts += [a, b, c]
        norms += [n / np.linalg.norm(n)] * 3
    mesh = trimesh.Trimesh(np.array(verts), np.arange(len(verts)).reshape(-1, 3), process=False, validate=False)
    return Shape(mesh, CELL, np.array(norms), None, "cell")


def shapes(t: float) -> list:
    """The tesseract at t: edges (the cell's thicker), the shaded cell, its ghost at rest, the vertices."""
    x4 = rotated(t)
    verts, edges = tesseract()
    inside, cell_edges = cell()
    pts, scale = project(x4)
    on_cell = np.isin(np.arange(len(edges)), cell_edges)
    objects = tesseract_edges(x4)
    objects.append(cell_solid(pts[inside]))
    objects += edge_tubes(verts, edges[on_cell], 0.012, ["ghost"] * len(cell_edges))  # the cell at rest
    objects += [marker(p, radius=0.042 * s, name="vertex") for p, s in zip(pts, scale, strict=True)]
    return objects


def dial(centre, angle, name, direction):
    """A disc facing the camera, its hand (the plane's first unit, coloured as edges along `direction`)
    turned by `angle` counter-clockwise from the ghost arrow pointing right (the second unit points up)."""
    hand = np.cos(angle) * RIGHT + np.sin(angle) * UP
    objects = [disc(centre, normal=TOWARDS, radius=DIAL_RADIUS, thickness=0.01, material="ghost"),
               arrow(centre, centre + 0.95 * DIAL_RADIUS * RIGHT, radius=0.012, material="ghost"),
               arrow(centre, centre + 0.95 * DIAL_RADIUS * UP, radius=0.012, material="ghost"),
               arrow(centre, centre + 0.95 * DIAL_RADIUS * hand, radius=0.026, material=EDGE_MATERIALS[direction],
                     name="hand")]
    # one label per dial (the still also names the axes; at 160×90 the extra letters blur in H.264)
    labels = [Label(f"{name}: {np.degrees(angle):.0f}°", at=centre - 1.45 * DIAL_RADIUS * UP, colour="ink",
                    size=0.9)]
    return objects, labels


def dials(t: float):
    a, b = angles(t)
    o1, l1 = dial(DIALS_AT[0], a, "(1, i) plane", 0)
    o2, l2 = dial(DIALS_AT[1], b, "(j, k) plane", 2)
    return o1 + o2, l1 + l2


# The legend without its last line (the shaded cell is named in the caption): fewer small labels keep
# the 160×90 CI video within its H.264 error bound.


def _camera():
    view = Camera.looking_at(target=(0, 0, 0), azimuth=VIEW_AZIMUTH, elevation=VIEW_ELEVATION)
    pts = []
    for t in np.linspace(0.0, 1.0, 25):
        objects, labels = dials(t)
        pts.append(Stage(objects=shapes(t) + objects, labels=legend()[:-1] + labels, camera=view).fit_points())
    return Camera.looking_at(target=(0, 0, 0), azimuth=VIEW_AZIMUTH, elevation=VIEW_ELEVATION,
                             frame=np.concatenate(pts))


CAMERA = _camera()

STILLS = (0.125,)  # the still: α = 90°, β = 45°: the cell's near face x₀ = +1 has turned into i


@figure("part4/rotation_4d_motion", title="x ↦ p x q̄ turns the tesseract in two planes at once",
        steps=1, frames=FRAMES, fps=30)
def rotation_4d_motion(step=None, *, t=None):
    return motion_frame(_stage, STILLS, step, t)


def _stage(t):
    objects, labels = dials(t)
    return Stage(objects=shapes(t) + objects, labels=legend()[:-1] + labels, camera=CAMERA,
                 caption="shaded: the cell k = 1; (1, i) turns twice, (j, k) once")
