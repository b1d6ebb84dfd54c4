"""A parametric surface on a (u, v) grid as a Shape.

Stop-gap: pipeline.geometry has tubes, spheres, discs and a torus of revolution, but no
builder for a general grid surface (a map (u, v) -> R³ such as the image of a torus in S³),
so this small helper lives here until the geometry layer grows one.
"""

import numpy as np
import trimesh

from pipeline.scene import Shape


def grid_surface(points, material="curve", colours=None, wrap_u: bool = False, wrap_v: bool = False,
                 name: str = "grid_surface") -> Shape:
    """Triangulate points (nu, nv, 3) on a parameter grid; colours (nu, nv, 3) linear RGB or None.

    wrap_u / wrap_v join the last row / column to the first (the grid then must not repeat
    them).  Smooth shading from trimesh's area-weighted vertex normals, oriented away from the
    grid's centroid on average (the surfaces drawn here are closed tori).
    """
    p = np.asarray(points, dtype=np.float64)
    nu, nv = p.shape[:2]
    idx = np.arange(nu * nv).reshape(nu, nv)
    iu = np.arange(nu if wrap_u else nu - 1)
    iv = np.arange(nv if wrap_v else nv - 1)
    a = idx[iu[:, None], iv[None, :]]
    b = idx[(iu[:, None] + 1) % nu, iv[None, :]]
    c = idx[(iu[:, None] + 1) % nu, (iv[None, :] + 1) % nv]
    d = idx[iu[:, None], (iv[None, :] + 1) % nv]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    verts = p.reshape(-1, 3)
    mesh = trimesh.Trimesh(verts, faces, process=False, validate=False)
    normals = np.asarray(mesh.vertex_normals)
    if np.sum(normals * (verts - verts.mean(axis=0))) < 0:
        mesh = trimesh.Trimesh(verts, faces[:, ::-1], process=False, validate=False)
        normals = np.asarray(mesh.vertex_normals)
    cols = None if colours is None else np.asarray(colours, dtype=np.float64).reshape(-1, 3)
    return Shape(mesh, material, normals, cols, name)
