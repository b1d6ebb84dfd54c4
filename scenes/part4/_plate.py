"""A thin rectangular plate (a mirror standing on the floor).

The geometry layer has round discs only; a mirror that stands upright on the plane of the vectors
reads better as a rectangle.  Built here from 6 flat faces with their own vertices and normals
(crisp edges), outward counter-clockwise winding, like the pipeline's builders.
"""

import numpy as np
import trimesh

from pipeline.scene import Shape


def plate(centre, across, up, width, height, thickness=0.015, material="ghost", name="plate") -> Shape:
    """A box of width × height × thickness centred on `centre`, its width along `across` and its
    height along `up` (made perpendicular to `across`); the thin direction is across × up."""
    c = np.asarray(centre, dtype=float)
    a = np.asarray(across, dtype=float)
    a = a / np.linalg.norm(a)
    u = np.asarray(up, dtype=float)
    u = u - (u @ a) * a
    u = u / np.linalg.norm(u)
    w = np.cross(a, u)
    half = np.array([width, height, thickness]) / 2
    axes = np.stack([a, u, w])  # rows: local x, y, z
    verts, norms, faces = [], [], []
    for k in range(3):  # faces ⟂ local axis k, at ±half[k]
        i, j = (k + 1) % 3, (k + 2) % 3  # (i, j, k) cyclic: e_i × e_j = e_k
        for s in (1.0, -1.0):
            corners = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
            base = len(verts)
            for ci, cj in corners:
                local = np.zeros(3)
                local[k] = s * half[k]
                local[i] = ci * half[i]
                local[j] = cj * half[j] * s  # mirrored order on the −side keeps the winding outward
                verts.append(c + local @ axes)
                norms.append(s * axes[k])
            faces += [[base, base + 1, base + 2], [base, base + 2, base + 3]]
    mesh = trimesh.Trimesh(np.array(verts), np.array(faces), process=False, validate=False)
    return Shape(mesh, material, np.array(norms), None, name)
