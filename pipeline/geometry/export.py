"""Write Shapes to PLY or GLB files (for inspection in other tools, not for rendering).

Every vertex gets a colour: the Shape's per-vertex colours where given, else
its material colour, with the material's opacity as alpha.  Colours follow each
format's convention: GLB (glTF ``COLOR_0``) stores linear RGB, PLY stores
sRGB-encoded bytes (what PLY viewers display).  Shading normals are written too,
and split vertices are kept as they are.

PLY holds one mesh, so several shapes are concatenated; GLB keeps one named
geometry per shape (``"000_<name>"``, ``"001_<name>"``, ... in order).
The file is written atomically (a temporary file renamed into place), parent
directories are created.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from pipeline.files import atomic_write_bytes
from pipeline.geometry.shape import Shape, flatten
from pipeline.palette import linear_to_srgb

__all__ = ["SUFFIXES", "export"]

SUFFIXES = (".ply", ".glb")


def _rgba(shape: Shape, srgb: bool) -> np.ndarray:
    n = len(shape.mesh.vertices)
    rgb = shape.colours if shape.colours is not None else np.tile(shape.look.colour, (n, 1))
    rgb = linear_to_srgb(rgb) if srgb else np.clip(rgb, 0.0, 1.0)
    alpha = np.full((n, 1), shape.look.opacity)
    return np.rint(np.hstack([rgb, alpha]) * 255).astype(np.uint8)


def _trimesh(vertices, faces, normals, colours) -> trimesh.Trimesh:
    return trimesh.Trimesh(
        vertices=vertices,
        faces=faces,
        vertex_normals=normals,
        vertex_colors=colours,
        process=False,
        validate=False,
    )


def export(shapes, path) -> Path:
    """Write one Shape or a (nested) list of Shapes to ``path`` (.ply or .glb).

    Returns the path written.  ValueError for an unknown suffix or no shapes.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(
            f"cannot export to {path.name!r}: unknown suffix {path.suffix!r}; supported: {', '.join(SUFFIXES)}"
        )
    items = flatten(shapes)
    if not items:
        raise ValueError("nothing to export: no shapes given")

    if suffix == ".ply":
        offsets = np.cumsum([0] + [len(s.mesh.vertices) for s in items[:-1]])
        mesh = _trimesh(
            np.concatenate([s.mesh.vertices for s in items]),
            np.concatenate([s.mesh.faces + o for s, o in zip(items, offsets, strict=True)]),
            np.concatenate([s.vertex_normals() for s in items]),
            np.concatenate([_rgba(s, srgb=True) for s in items]),
        )
        data = trimesh.exchange.ply.export_ply(mesh, encoding="binary", vertex_normal=True)
    else:
        scene = trimesh.Scene()
        for i, s in enumerate(items):
            m = _trimesh(s.mesh.vertices, s.mesh.faces, s.vertex_normals(), _rgba(s, srgb=False))
            label = s.name or "shape"
            scene.add_geometry(m, node_name=f"{i:03d}_{label}", geom_name=f"{i:03d}_{label}")
        data = scene.export(file_type="glb")

    atomic_write_bytes(path, data)
    return path
