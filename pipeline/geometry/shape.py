"""`Shape`: a triangle mesh plus how it looks; the unit every geometry builder returns."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import trimesh

from pipeline.palette import Material, material


@dataclass(frozen=True, eq=False)
class Shape:
    """A mesh with a material, ready for a Stage.

    mesh:     a trimesh.Trimesh; vertices may be split along creases (cone rims, caps)
              so that smooth vertex normals shade correctly.
    material: a palette name ("T", "frenet", "glass", ...) or a Material.
    normals:  (n, 3) per-vertex unit normals; None means trimesh's smooth normals.
    colours:  (n, 3) per-vertex linear RGB multiplying nothing: it replaces the
              material colour (used for hemisphere colouring along a curve).
    name:     for debugging and error messages.
    role:     what the shape draws, for tools that read a figure rather than render it
              (``pipeline.lint``): "" (a plain surface), "arrow" (``arrow``), "axis" (a frame
              axis from ``triad``) or "arc" (``angle_arc``).  Set by the glyph builders.
    anchor:   the 3D points that define a glyph of that role, as a tuple of (x, y, z):
              arrow/axis -> (start, tip); arc -> (centre, p0, ..., pk) along the arc, p0 at
              angle 0 and pk at its tip.
    Neither ``role`` nor ``anchor`` reaches the renderer or the cache key (the key hashes
    the mesh, normals, colours and material only): they change no pixel.
    """

    mesh: trimesh.Trimesh
    material: Material | str = "curve"
    normals: np.ndarray | None = None
    colours: np.ndarray | None = None
    name: str = ""
    role: str = ""
    anchor: tuple = ()
    _resolved: Material = field(init=False, repr=False)

    ROLES = ("", "arrow", "axis", "arc")

    def __post_init__(self):
        object.__setattr__(self, "_resolved", material(self.material))
        n = len(self.mesh.vertices)
        if n == 0 or len(self.mesh.faces) == 0:
            raise ValueError(f"shape {self.name!r} has an empty mesh")
        for attr in ("normals", "colours"):
            arr = getattr(self, attr)
            if arr is not None:
                arr = np.asarray(arr, dtype=np.float64)
                if arr.shape != (n, 3):
                    raise ValueError(
                        f"shape {self.name!r}: {attr} must have shape ({n}, 3), got {arr.shape}"
                    )
                object.__setattr__(self, attr, arr)
        if self.role not in self.ROLES:
            raise ValueError(f"shape {self.name!r}: unknown role {self.role!r}; expected one of {self.ROLES}")
        anchor = np.asarray(self.anchor, dtype=np.float64).reshape(-1, 3) if len(self.anchor) else np.empty((0, 3))
        if not np.isfinite(anchor).all():
            raise ValueError(f"shape {self.name!r}: anchor points must be finite")
        if self.role and len(anchor) < 2:
            raise ValueError(f"shape {self.name!r}: a shape with role {self.role!r} needs at least 2 anchor points")
        object.__setattr__(self, "anchor", tuple(tuple(float(c) for c in p) for p in anchor))

    def tagged(self, role: str, anchor) -> Shape:
        """The same shape with its glyph ``role`` and ``anchor`` points set (see the class docstring)."""
        return replace(self, role=role, anchor=tuple(map(tuple, np.asarray(anchor, dtype=np.float64))))

    def label_at(self, outset: float = 0.0) -> np.ndarray:
        """Where an angle arc's label goes: the point (3,) halfway along the arc, moved `outset` radially
        away from its axis (equal to ``arc_midpoint`` called with the arc's own arguments)."""
        if self.role != "arc":
            raise ValueError(f"shape {self.name!r}: label_at needs an angle arc (role 'arc'), not {self.role!r}")
        arc = np.asarray(self.anchor, dtype=np.float64)[1:]
        m = len(arc) // 2
        p = arc[m]
        # equal angle steps: the second difference points at the axis (a helix's rise cancels)
        inward = arc[m - 1] - 2.0 * p + arc[m + 1]
        return p - float(outset) * inward / np.linalg.norm(inward)

    @property
    def look(self) -> Material:
        """The resolved Material."""
        return self._resolved

    def vertex_normals(self) -> np.ndarray:
        """(n, 3) unit normals used for shading."""
        if self.normals is not None:
            return self.normals
        return np.asarray(self.mesh.vertex_normals)

    def transformed(self, matrix: np.ndarray) -> Shape:
        """The same shape moved by a 4x4 rigid (or uniformly scaled) transform."""
        m = np.asarray(matrix, dtype=np.float64)
        mesh = self.mesh.copy()
        mesh.apply_transform(m)
        normals = None
        if self.normals is not None:
            normals = self.normals @ m[:3, :3].T
            normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        anchor = ()
        if self.anchor:
            pts = np.asarray(self.anchor, dtype=np.float64)
            anchor = tuple(map(tuple, pts @ m[:3, :3].T + m[:3, 3]))
        return Shape(mesh, self.material, normals, self.colours, self.name, self.role, anchor)


def flatten(objects) -> list[Shape]:
    """Nested lists/tuples of Shapes (a triad is a list of arrows) -> a flat list."""
    out: list[Shape] = []
    stack = [objects]
    while stack:
        item = stack.pop()
        if isinstance(item, Shape):
            out.append(item)
        elif isinstance(item, (list, tuple)):
            stack.extend(reversed(item))
        elif item is None:
            continue
        else:
            raise TypeError(f"a stage object must be a Shape (or a list of them), got {type(item).__name__}")
    return out
