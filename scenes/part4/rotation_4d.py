"""x ↦ p x q̄ on a tesseract: left-only, right-only and both, so Spin(4) = SU(2) × SU(2) is seen.

The 16 vertices (±1, ±1, ±1, ±1) are quaternions; the 32 edges join vertices that differ in one
coordinate and are coloured by that coordinate's direction in 4D: 1 (x₀) purple, i red, j green,
k blue.  One cell, the cube x₃ = +1 (the top cell, "k = 1"), is shaded so it can be followed; its place
at rest stays as a ghost outline.

Every step is a pair of unit quaternions p = e^{ia}, q = e^{ib} (pipeline.algebra.rotation4d), acting as
x ↦ p x q̄.  Such a pair turns the (1, i) plane by a − b and the (j, k) plane by a + b, shown on two dials:
    1. at rest (a = b = 0);
    2. left only, x ↦ p x (a = A): both planes by +A, a left isoclinic rotation;
    3. right only, x ↦ x q̄ (b = A): (1, i) by −A, (j, k) by +A, a right isoclinic rotation;
    4. both, p = q: x ↦ p x p̄ turns only (j, k), by 2A: 1 is fixed, a 3D rotation about i;
    5. both, q = p̄: x ↦ p x p turns only (1, i), by 2A: the cell turns through the fourth dimension.
Steps 4 and 5 are built as the product of the left and the right matrix (they commute) and factored back
by rotation4d.isoclinic_decomposition.

Projection: central projection from (D, 0, 0, 0) onto 3-space, x ↦ K x⃗ / (D − x₀), D = 3.5 > |x| = 2,
K = 2.5 (the x₀ = 1 cube has half-width 1, the x₀ = −1 cube sits inside it).  A central projection keeps
lines straight and planes flat, so an edge is one straight tube and the projected cell is the convex hull
of its eight projected vertices; nearer-in-x₀ parts are drawn larger (radii scale by K/(D − x₀)).
"""

import itertools

import numpy as np

from pipeline.algebra import rotation4d
from pipeline.palette import Material, srgb_to_linear
from pipeline.scene import Camera, Label, Stage, angle_arc, arrow, curve_tube, disc, figure, marker

from ._common import convex_solid

A = np.radians(35.0)  # the angle of each factor: p = e^{iA} and/or q = e^{±iA}
# (a, b) of p = e^{ia}, q = e^{ib} per step, and how it is made
PAIRS = ((0.0, 0.0), (A, 0.0), (0.0, A), (A, A), (A, -A))
STEPS = len(PAIRS)
CELL_AXIS, CELL_SIGN = 3, 1.0  # the shaded cell: x₃ = +1
D, K = 3.5, 2.5
EDGE_MATERIALS = (Material("plastic", srgb_to_linear("#8e44ad")), "T", "N", "B")  # along 1, i, j, k
CELL = Material("plastic", srgb_to_linear("#f2c46d"), roughness=0.3, opacity=0.5)
LEGEND = (("along 1", "#6c3483"), ("along i", "T"), ("along j", "N"), ("along k", "B"))
VIEW_AZIMUTH, VIEW_ELEVATION = -65.0, 20.0
DIAL_RADIUS = 0.55


def view_basis():
    """(right, up, towards the camera) of the figure's view direction."""
    az, el = np.radians(VIEW_AZIMUTH), np.radians(VIEW_ELEVATION)
    d = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    right = np.cross(-d, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    return right, np.cross(right, -d), d


RIGHT, UP, TOWARDS = view_basis()
LEGEND_AT = -3.1 * RIGHT + 0.9 * UP  # the colour legend stands left of the tesseract
DIALS_AT = (2.75 * RIGHT + 0.75 * UP, 2.75 * RIGHT - 1.05 * UP)  # (1, i) dial, (j, k) dial


def tesseract():
    """(16, 4) vertices and (32, 3) edges as (start index, end index, 4D direction 0..3)."""
    verts = np.array(list(itertools.product((-1.0, 1.0), repeat=4)))
    edges = []
    for a, b in itertools.combinations(range(16), 2):
        diff = np.flatnonzero(verts[a] != verts[b])
        if len(diff) == 1:
            edges.append((a, b, int(diff[0])))
    return verts, np.array(edges)


def cell():
    """Indices of the 8 vertices and of the 12 edges of the shaded cell x_CELL_AXIS = CELL_SIGN."""
    verts, edges = tesseract()
    inside = verts[:, CELL_AXIS] == CELL_SIGN
    return np.flatnonzero(inside), np.flatnonzero(inside[edges[:, 0]] & inside[edges[:, 1]])


def pair(step):
    """The unit quaternions (p, q) = (e^{ia}, e^{ib}) of this step."""
    a, b = PAIRS[step]
    return np.array([np.cos(a), np.sin(a), 0, 0]), np.array([np.cos(b), np.sin(b), 0, 0])


def matrix(step):
    """The 4×4 matrix of x ↦ p x q̄: the left factor x ↦ p x times the right factor x ↦ x q̄."""
    p, q = pair(step)
    return rotation4d.left_isoclinic_matrix(p) @ rotation4d.right_isoclinic_matrix(q)


def plane_angles(step):
    """How far the step turns the (1, i) plane and the (j, k) plane: the angles of the images of 1 and j
    within their planes (the planes are invariant)."""
    M = matrix(step)
    return np.arctan2(M[1, 0], M[0, 0]), np.arctan2(M[3, 2], M[2, 2])


def rotated(step):
    """(16, 4) vertices after x ↦ p x q̄."""
    return tesseract()[0] @ matrix(step).T


def project(x):
    """4D points (..., 4) -> 3D: K x⃗ / (D − x₀); also the scale K / (D − x₀)."""
    x = np.asarray(x, dtype=float)
    scale = K / (D - x[..., 0])
    return x[..., 1:] * scale[..., None], scale


def edge_tubes(x4, edges, radius, materials):
    pts, _ = project(x4)
    return [curve_tube(np.array([pts[a], pts[b]]), radius=radius * float(project((x4[a] + x4[b]) / 2)[1]),
                       material=mat, sides=16) for (a, b, _), mat in zip(edges, materials, strict=True)]


def tesseract_edges(x4) -> list:
    """The tesseract's 32 edges at the rotated vertices `x4` (16, 4), coloured by direction: the tracked
    cell's thicker, the others first (the still and the animation draw them alike)."""
    _, edges = tesseract()
    on_cell = np.isin(np.arange(len(edges)), cell()[1])
    mats = [EDGE_MATERIALS[k] for k in edges[:, 2]]
    return (edge_tubes(x4, edges[~on_cell], 0.02, [m for m, c in zip(mats, on_cell, strict=True) if not c])
            + edge_tubes(x4, edges[on_cell], 0.034, [m for m, c in zip(mats, on_cell, strict=True) if c]))


def shapes(step):
    x4 = rotated(step)
    verts, edges = tesseract()
    inside, cell_edges = cell()
    pts, scale = project(x4)
    on_cell = np.isin(np.arange(len(edges)), cell_edges)
    objects = tesseract_edges(x4)
    objects.append(convex_solid(pts[inside], CELL, name="cell"))
    if step:
        objects += edge_tubes(verts, edges[on_cell], 0.012, ["ghost"] * len(cell_edges))  # the cell at rest
    objects += [marker(p, radius=0.042 * s) for p, s in zip(pts, scale, strict=True)]
    return objects


def dial(centre, angle, name, letters):
    """A disc facing the camera with the plane's first unit (right) turned by `angle` (counter-clockwise)."""
    hand = np.cos(angle) * RIGHT + np.sin(angle) * UP
    objects = [disc(centre, normal=TOWARDS, radius=DIAL_RADIUS, thickness=0.01, material="ghost"),
               arrow(centre, centre + 0.95 * DIAL_RADIUS * RIGHT, radius=0.012, material="ghost"),
               arrow(centre, centre + 0.95 * DIAL_RADIUS * UP, radius=0.012, material="ghost"),
               arrow(centre, centre + 0.95 * DIAL_RADIUS * hand, radius=0.026, material=EDGE_MATERIALS[letters[2]])]
    if abs(angle) > 1e-9:
        objects.append(angle_arc(TOWARDS, angle, radius=0.62 * DIAL_RADIUS, start=RIGHT, center=centre,
                                 tube_radius=0.016))
    labels = [Label(letters[0], at=centre + 1.22 * DIAL_RADIUS * RIGHT, colour="grey", size=0.8),
              Label(letters[1], at=centre + 1.22 * DIAL_RADIUS * UP, colour="grey", size=0.8),
              Label(f"{name}: {np.degrees(angle):+.0f}°", at=centre - 1.45 * DIAL_RADIUS * UP, colour="ink",
                    size=0.9)]
    return objects, labels


def dials(step):
    a1, a2 = plane_angles(step)
    o1, l1 = dial(DIALS_AT[0], a1, "(1, i) plane", ("1", "i", 0))
    o2, l2 = dial(DIALS_AT[1], a2, "(j, k) plane", ("j", "k", 2))
    return o1 + o2, l1 + l2


def legend():
    return [Label(text, at=LEGEND_AT - 0.36 * i * UP, colour=colour, size=0.85)
            for i, (text, colour) in enumerate(LEGEND)] + [
        Label("shaded: the cell k = 1", at=LEGEND_AT - 1.5 * UP, colour="ink", size=0.85)]


def camera():
    """One camera for every step, fitted to the projected vertices of all steps, the dials and the legend."""
    pts = np.concatenate([project(rotated(k))[0] for k in range(STEPS)])
    objects, labels = dials(0)
    view = Camera.looking_at(target=(0, 0, 0), azimuth=VIEW_AZIMUTH, elevation=VIEW_ELEVATION)
    whole = Stage(objects=[marker(p, radius=0.1) for p in pts] + objects, labels=legend() + labels,
                  camera=view).fit_points()
    return Camera.looking_at(target=(0, 0, 0), azimuth=VIEW_AZIMUTH, elevation=VIEW_ELEVATION, frame=whole)


CAPTIONS = (
    "at rest; x ↦ p x q̄, p = exp(a i), q = exp(b i), turns (1, i) by a − b and (j, k) by a + b",
    "left only, x ↦ p x, p = exp(35° i): both planes turn by +35° (left isoclinic)",
    "right only, x ↦ x q̄, q = exp(35° i): (1, i) by −35°, (j, k) by +35° (right isoclinic)",
    "both, p = q: x ↦ p x p̄ turns only (j, k), by 70°: 1 stays, a 3D rotation about i",
    "both, q = p̄: x ↦ p x p turns only (1, i), by 70°: the cell turns through the 4th dimension",
)


@figure("part4/rotation_4d", title="4D rotations x ↦ p x q̄: a left and a right unit quaternion", steps=STEPS,
        samples={"draft": 25})
def rotation_4d(step):
    objects, labels = dials(step)
    return Stage(objects=shapes(step) + objects, labels=legend() + labels, camera=camera(), caption=CAPTIONS[step])
