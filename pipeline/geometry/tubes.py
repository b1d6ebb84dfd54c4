"""Tubes and ribbons swept along sampled curves with given frames.

Every sweep places a 2D cross-section in the plane spanned by ``N_i, B_i`` of the
frame at sample i (columns ``T, N, B`` of ``frames[i]``, docs/design.md §3) and joins
consecutive cross-sections with quads.  Nothing here invents frames except
``curve_tube``, which asks ``pipeline.algebra.frames`` for a twist-free one.

Mesh conventions (the renderer relies on them):

* Triangles wind counter-clockwise seen from outside; closed solids have
  positive volume.
* Shading normals are exact and passed explicitly in ``Shape.normals``: radial
  for a tube's wall, flat for caps and for the faces of a ribbon.  Where two
  surfaces meet at a crease (tube wall / cap, the four faces of a ribbon) the
  vertices are *split*: the same position appears once per surface, each copy
  with its own normal.  The meshes are therefore watertight only after
  ``merge_vertices()`` by position; build them with ``process=False`` (trimesh's
  default processing would merge the split vertices).
* Per-sample colours ``colours`` (n, 3), linear RGB, become per-vertex colours
  (``Shape.colours``), which replace the material colour (hemisphere colouring).
"""

from __future__ import annotations

import numpy as np
import trimesh

from pipeline.algebra.frames import (
    as_curve,
    closing_twist,
    discrete_parallel_transport,
    tangents,
    twist_frames,
)
from pipeline.checks import positive
from pipeline.geometry.shape import Shape
from pipeline.palette import Material
from pipeline.palette import material as resolve_material

__all__ = ["curve_tube", "frame_tube", "ribbon"]

# Frames must be orthonormal to this tolerance (max |F^T F - I|).
_ORTHO_TOL = 1e-5


def _orthonormal_frames(frames, n: int) -> np.ndarray:
    """Validate the shape, finiteness and orthonormality of (n, 3, 3) frames."""
    f = np.asarray(frames, dtype=np.float64)
    if f.shape != (n, 3, 3):
        raise ValueError(f"frames must have shape ({n}, 3, 3) for {n} points, got {f.shape}")
    if not np.isfinite(f).all():
        i = int(np.argmax(~np.isfinite(f).reshape(n, -1).all(axis=1)))
        raise ValueError(f"frames must be finite; frame {i} is not")
    gram = np.einsum("nki,nkj->nij", f, f) - np.eye(3)
    err = np.abs(gram).max(axis=(1, 2))
    if (err > _ORTHO_TOL).any():
        i = int(np.argmax(err > _ORTHO_TOL))
        raise ValueError(f"frame {i} is not orthonormal (max |F^T F - I| = {err[i]:.2e})")
    return f


def _check_frames(frames, points: np.ndarray, closed: bool):
    """Validate tube frames against the curve; return the columns T, N, B, each (n, 3)."""
    n = len(points)
    f = _orthonormal_frames(frames, n)
    det = np.linalg.det(f)
    if (det < 0).any():
        i = int(np.argmax(det < 0))
        raise ValueError(f"frame {i} is left-handed; columns must be (T, N, B) with T x N = B")
    t, nn, b = f[:, :, 0], f[:, :, 1], f[:, :, 2]
    # Faces are oriented from the frames, so T has to point along the curve.
    seg = np.diff(points, axis=0, append=points[:1]) if closed else np.diff(points, axis=0)
    nxt = np.roll(t, -1, axis=0)[: len(seg)]
    bad = (np.sum(seg * t[: len(seg)], axis=1) <= 0) | (np.sum(seg * nxt, axis=1) <= 0)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(
            f"frame tangents must point along the curve: T at point {i} or {(i + 1) % n} points against segment {i}"
        )
    return t, nn, b


def _colours(colours, n: int):
    if colours is None:
        return None
    c = np.asarray(colours, dtype=np.float64)
    if c.shape != (n, 3):
        raise ValueError(f"colours must have shape ({n}, 3) (one linear RGB per point), got {c.shape}")
    if not np.isfinite(c).all() or (c < 0).any() or (c > 1).any():
        raise ValueError("colours must be finite linear RGB values in [0, 1]")
    return c


def _sweep(centres, t, n, b, profile, pnormals, edges, closed, caps, cap_outline, seam_map=None):
    """Sweep a 2D cross-section along a framed polyline.

    centres (n, 3); n, b (n, 3) the cross-section basis at each sample and t (n, 3)
    the unit normal of the end caps, along ``n x b`` (for a tube: the frame's T, N,
    B); profile (m, 2) cross-section points in (n, b) coordinates,
    counter-clockwise about n x b; pnormals (m, 2) their outward unit normals;
    edges (e, 2) profile index pairs (a, b), a -> b counter-clockwise, joined
    along the sweep; seam_map (m,) for closed sweeps:
    profile point a of the last row joins point seam_map[a] of row 0.
    cap_outline (k, 2): counter-clockwise polygon for the flat end caps.

    Returns vertices (V, 3), faces (F, 3), normals (V, 3), sample index per
    vertex (V,), profile index per vertex (V,; -1 on caps).
    """
    rows, m = len(centres), len(profile)
    px, py = profile[:, 0], profile[:, 1]
    verts = centres[:, None, :] + px[None, :, None] * n[:, None, :] + py[None, :, None] * b[:, None, :]
    norms = pnormals[None, :, 0, None] * n[:, None, :] + pnormals[None, :, 1, None] * b[:, None, :]
    verts, norms = verts.reshape(-1, 3), norms.reshape(-1, 3)
    sample = np.repeat(np.arange(rows), m)
    prof = np.tile(np.arange(m), rows)

    ea, eb = edges[:, 0], edges[:, 1]
    i = np.arange(rows - 1)[:, None]
    lo_a, lo_b = i * m + ea, i * m + eb
    hi_a, hi_b = (i + 1) * m + ea, (i + 1) * m + eb
    quads = [(lo_a, lo_b, hi_a, hi_b)]
    if closed:
        last = (rows - 1) * m
        quads.append((last + ea, last + eb, seam_map[ea], seam_map[eb]))
    faces = []
    for quad in quads:
        la, lb, ha, hb = (x.ravel() for x in np.broadcast_arrays(*quad))
        faces.append(np.stack([la, lb, ha], axis=1))
        faces.append(np.stack([lb, hb, ha], axis=1))
    faces = np.concatenate(faces)

    if caps and not closed:
        k = len(cap_outline)
        extra_v, extra_n, extra_f, extra_s = [], [], [], []
        base = len(verts)
        for row, sign in ((0, -1.0), (rows - 1, 1.0)):
            ring = centres[row] + cap_outline[:, :1] * n[row] + cap_outline[:, 1:] * b[row]
            extra_v += [ring, centres[row][None]]
            extra_n.append(np.repeat(sign * t[row][None], k + 1, axis=0))
            extra_s.append(np.full(k + 1, row))
            j = np.arange(k)
            ring_i, centre_i = base + j, base + k
            if sign > 0:  # end cap faces +T: counter-clockwise about T
                extra_f.append(np.stack([np.full(k, centre_i), ring_i, base + (j + 1) % k], axis=1))
            else:
                extra_f.append(np.stack([np.full(k, centre_i), base + (j + 1) % k, ring_i], axis=1))
            base += k + 1
        verts = np.concatenate([verts, *extra_v])
        norms = np.concatenate([norms, *extra_n])
        faces = np.concatenate([faces, *extra_f])
        sample = np.concatenate([sample, *extra_s])
        prof = np.concatenate([prof, np.full(len(verts) - len(prof), -1)])
    return verts, faces, norms, sample, prof


def _seam_steps(points, frames, closed, steps):
    """For a closed sweep: the cross-section rotation (in units of 2π/steps) that best
    matches the last frame, carried across the closing segment, to frame 0."""
    if not closed:
        return 0
    alpha = closing_twist(points, frames)
    return int(np.rint(alpha / (2 * np.pi / steps))) % steps


def _mesh(verts, faces) -> trimesh.Trimesh:
    return trimesh.Trimesh(vertices=verts, faces=faces, process=False, validate=False)


def frame_tube(
    points,
    frames,
    radius: float = 0.05,
    *, sides: int = 24,
    closed: bool = False,
    caps: bool = True,
    material: str | Material = "curve",
    colours=None,
    stripe: str | Material | None = None,
    stripe_radius: float | None = None,
    name: str = "frame_tube",
) -> list[Shape]:
    """A round tube swept along ``points`` (n, 3) using exactly ``frames`` (n, 3, 3): ``[tube]``, or
    ``[tube, stripe]`` with a stripe.

    Ring i is the circle of ``radius`` about ``points[i]`` in the plane spanned by
    ``N_i, B_i`` (columns 1 and 2 of ``frames[i]``); ring vertex j sits at angle
    ``2πj/sides`` from ``N_i`` towards ``B_i``.  The frames must be orthonormal,
    right-handed and have T pointing along the curve (``T·(p[i+1]-p[i]) > 0``);
    ValueError otherwise.

    closed: join the last ring to the first (``points`` must not repeat the first
        point).  When the frames do not close (e.g. parallel transport with a
        closing twist α), ring n-1 is joined to ring 0 with the index offset
        ``round(α / (2π/sides))``, so the seam stays watertight and its quads are
        skewed by at most half a side (π/sides); the twist is not smoothed away.
    caps: flat end discs for open tubes (split vertices, normals ∓T).
    colours: optional (n, 3) linear RGB per sample -> per-vertex colours.
    stripe: None, or a material name / Material: also build a thin tube of
        ``stripe_radius`` (default 0.3·radius) along ``points + radius·N`` with
        the same frames, half sunk into the wall, so the framing's twist shows.

    Vertices: n·sides (+ 2·(sides+1) for caps); faces 2·sides per segment.
    """
    p = as_curve(points, closed)
    radius = positive(radius, "radius")
    sides = int(sides)
    if sides < 3:
        raise ValueError(f"sides must be at least 3, got {sides}")
    t, n, b = _check_frames(frames, p, closed)
    col = _colours(colours, len(p))

    theta = 2 * np.pi * np.arange(sides) / sides
    unit = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    edges = np.stack([np.arange(sides), (np.arange(sides) + 1) % sides], axis=1)
    shift = _seam_steps(p, np.stack([t, n, b], axis=2), closed, sides)
    seam_map = (np.arange(sides) + shift) % sides
    v, f, nrm, sample, _ = _sweep(p, t, n, b, radius * unit, unit, edges, closed, caps, radius * unit, seam_map)
    tube = Shape(_mesh(v, f), material, nrm, None if col is None else col[sample], name)
    if stripe is None:
        return [tube]
    sr = 0.3 * radius if stripe_radius is None else positive(stripe_radius, "stripe_radius")
    (strip,) = frame_tube(
        p + radius * n,
        np.stack([t, n, b], axis=2),
        radius=sr,
        sides=max(8, sides // 2),
        closed=closed,
        caps=caps,
        material=stripe,
        name=f"{name}.stripe",
    )
    return [tube, strip]


def curve_tube(
    points,
    radius: float = 0.05,
    *, closed: bool = False,
    material: str | Material = "curve",
    colours=None,
    sides: int = 24,
    caps: bool = True,
    name: str = "curve_tube",
) -> Shape:
    """A plain round tube along ``points`` (n, 3), twist-free.

    Frames come from ``discrete_parallel_transport``.  For ``closed=True`` its
    closing twist α is spread uniformly over arc length (frame i turned by
    ``-α·s_i/L`` about T, s_i the arc length to point i, L the closed length), so
    the closing segment twists no more than any other and the seam joins ring
    n-1 to ring 0 index for index, as smooth as the rest of the tube.
    Other arguments as in ``frame_tube``.
    """
    p = as_curve(points, closed)
    frames = discrete_parallel_transport(p, closed=closed)
    if closed:
        seg = np.linalg.norm(np.diff(p, axis=0, append=p[:1]), axis=1)
        s = np.concatenate([[0.0], np.cumsum(seg)[:-1]])
        frames = twist_frames(frames, -closing_twist(p, frames) * s / seg.sum())
    (tube,) = frame_tube(p, frames, radius, sides=sides, closed=closed, caps=caps, material=material,
                         colours=colours, name=name)
    return tube


def _rgb(spec) -> np.ndarray:
    """A palette name, a Material, or an RGB triple -> linear RGB (3,)."""
    if isinstance(spec, (str, Material)):
        return np.asarray(resolve_material(spec).colour, dtype=np.float64)
    c = np.asarray(spec, dtype=np.float64)
    if c.shape != (3,) or not np.isfinite(c).all() or (c < 0).any() or (c > 1).any():
        raise ValueError(f"a colour must be a palette name or 3 linear RGB values in [0, 1], got {spec!r}")
    return c


def ribbon(
    points,
    frames,
    *, axis: int = 1,
    width: float = 0.2,
    thickness: float = 0.01,
    material: str | Material = "curve",
    colours=None,
    two_tone=None,
    closed: bool = False,
    width_segments: int | None = None,
    name: str = "ribbon",
) -> Shape:
    """A thin flat strip along ``points`` (n, 3) whose width follows a frame column.

    The strip's centre line is the curve; at sample i it spans exactly
    ``points[i] ± width/2 · W_i``, W = ``frames[:, :, axis]`` (1 = N, 2 = B).  Its
    ``thickness`` is measured along the strip's own surface normal
    ``M_i ∝ ±W_i × T̂_i`` (T̂ the curve tangent from ``frames.tangents``), one sign
    for the whole strip, chosen so that M agrees on the whole with the other frame
    column (``3 - axis``).  For frames whose T is the curve tangent (Frenet,
    parallel transport, ...) M is that other column (exactly when T equals
    ``tangents(points)``, as for ``discrete_parallel_transport``) and the
    cross-section lies in the frame's (N, B) plane.  Frames that are only an
    orientation (a belt's cross-sections along a straight line, T not along the
    curve, even reversed) still give a proper strip, with consistent sides; the
    only requirement is that W never lies along the curve (ValueError).

    The cross-section is a ``width x thickness`` rectangle, so the ribbon is a
    closed solid (flat end caps when open).  Each of the four long faces and each
    cap has its own vertices with flat normals (sharp edges).  A twisting strip's
    wide faces are non-planar between samples; they are split into
    ``width_segments`` strips across the width (default: just enough that the
    fold of the triangulation stays below thickness/16, 1 for an untwisted
    ribbon, at most 32), so the two faces never cut through each other.

    colours: optional (n, 3) linear RGB per sample, on every face.
    two_tone: optional ``(front, back)`` or just ``back`` (the front then keeps
        the material colour): palette names, Materials or RGB triples.  ``front``
        colours the face on the +M side, ``back`` the opposite face; the thin edges
        and caps keep the material colour.  The sides are the strip's physical
        sides, so they never swap along it.  Mutually exclusive with ``colours``.
    closed: join the ends.  The seam joins the last cross-section to the first
        turned by 0 or π, whichever fits better (a belt with an odd number of
        half-twists closes like a Möbius band: with two_tone the front colour
        then fades into the back across the last segment).
    """
    p = as_curve(points, closed)
    if axis not in (1, 2):
        raise ValueError(f"axis must be 1 (width along N) or 2 (width along B), got {axis!r}")
    width = positive(width, "width")
    thickness = positive(thickness, "thickness")
    f = _orthonormal_frames(frames, len(p))
    if colours is not None and two_tone is not None:
        raise ValueError("give colours or two_tone, not both")
    col = _colours(colours, len(p))

    w_dir, other = f[:, :, axis], f[:, :, 3 - axis]
    m_raw = np.cross(w_dir, tangents(p, closed))
    m_len = np.linalg.norm(m_raw, axis=1)
    if (m_len < 1e-6).any():
        i = int(np.argmax(m_len < 1e-6))
        raise ValueError(f"ribbon width direction (frame column {axis}) lies along the curve at point {i}")
    m_raw /= m_len[:, None]
    sign = 1.0 if np.sum(m_raw * other) >= 0 else -1.0
    m_dir = sign * m_raw
    # A 2D basis (X, Y) of each cross-section with X x Y along the direction of travel.
    if sign > 0:
        x_dir, y_dir, hx, hy, front_2d = m_dir, w_dir, thickness / 2, width / 2, np.array([1.0, 0.0])
    else:
        x_dir, y_dir, hx, hy, front_2d = w_dir, m_dir, width / 2, thickness / 2, np.array([0.0, 1.0])
    cap_dir = np.cross(x_dir, y_dir)
    cap_dir /= np.linalg.norm(cap_dir, axis=1, keepdims=True)

    corners = np.array([[hx, -hy], [hx, hy], [-hx, hy], [-hx, -hy]])  # counter-clockwise
    d = np.roll(corners, -1, axis=0) - corners
    face_normal = np.stack([d[:, 1], -d[:, 0]], axis=1)
    face_normal /= np.linalg.norm(face_normal, axis=1, keepdims=True)
    wide = (0, 2) if sign > 0 else (1, 3)  # the two faces that are `width` across

    def section(i, c):
        return p[i] + c[..., :1] * x_dir[i] + c[..., 1:] * y_dir[i]

    if width_segments is None:
        # A twisting wide face is a non-planar quad per segment; split it across
        # the width until the fold of its triangulation is below thickness/16.
        a, b = corners[wide[0]], corners[(wide[0] + 1) % 4]
        rows = np.arange(len(p))
        nxt = (rows + 1) % len(p) if closed else rows[1:]
        rows = rows[: len(nxt)]
        a0, b0, a1, b1 = section(rows, a), section(rows, b), section(nxt, a), section(nxt, b)
        plane = np.cross(b0 - a0, a1 - a0)
        off = np.abs(np.sum(plane * (b1 - a0), axis=1)) / np.linalg.norm(plane, axis=1)
        width_segments = int(np.clip(np.ceil(4 * off.max() / thickness), 1, 32))
    elif int(width_segments) < 1:
        raise ValueError(f"width_segments must be at least 1, got {width_segments!r}")
    # Split representation: every face owns its own row of profile points, flat normals.
    profile, pnormals, face_of, edges = [], [], [], []
    for k in range(4):
        segs = int(width_segments) if k in wide else 1
        start = sum(len(x) for x in profile)
        tt = np.linspace(0.0, 1.0, segs + 1)[:, None]
        profile.append(corners[k] + tt * d[k])
        pnormals.append(np.repeat(face_normal[k][None], segs + 1, axis=0))
        face_of += [k] * (segs + 1)
        edges.append(np.stack([start + np.arange(segs), start + np.arange(segs) + 1], axis=1))
    half = len(profile[0]) + len(profile[1])  # a half-turn maps face k onto face k + 2
    outline = np.concatenate([x[:-1] for x in profile])  # caps must share every rim vertex
    profile, pnormals, edges = np.concatenate(profile), np.concatenate(pnormals), np.concatenate(edges)
    face_of = np.asarray(face_of)

    half_turns = 0
    if closed:  # join to the first section turned by 0 or π, whichever is nearer
        last, first = section(-1, corners), section(0, corners)
        cost = [np.sum((last - np.roll(first, -2 * k, axis=0)) ** 2) for k in (0, 1)]
        half_turns = int(np.argmin(cost))
    seam_map = (np.arange(len(profile)) + half * half_turns) % len(profile)
    v, fc, nrm, sample, prof = _sweep(
        p, cap_dir, x_dir, y_dir, profile, pnormals, edges, closed, True, outline, seam_map
    )

    vc = None
    if col is not None:
        vc = col[sample]
    elif two_tone is not None:
        base = np.asarray(resolve_material(material).colour, dtype=np.float64)
        if isinstance(two_tone, (tuple, list)) and len(two_tone) == 2:  # (front, back); RGB has 3
            front, back = _rgb(two_tone[0]), _rgb(two_tone[1])
        elif isinstance(two_tone, (str, Material)) or (
            isinstance(two_tone, (tuple, list, np.ndarray)) and len(two_tone) == 3 and np.isreal(two_tone).all()
        ):
            front, back = base, _rgb(two_tone)
        else:
            raise ValueError(f"two_tone must be a back colour or a pair (front, back), got {two_tone!r}")
        face = face_of[np.maximum(prof, 0)]
        align = np.where(prof >= 0, face_normal[face] @ front_2d, 0.0)
        vc = np.tile(base, (len(v), 1))
        vc[align > 0.5] = front
        vc[align < -0.5] = back
    return Shape(_mesh(v, fc), material, nrm, vc, name)
