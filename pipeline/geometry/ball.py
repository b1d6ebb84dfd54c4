"""S³ drawn in the ball: the spherical projection trick as geometry (docs/design.md §4, Part II).

A unit quaternion q is drawn at its vector part (q1, q2, q3) (``projections.ball``); the lost
coordinate q0 = ±√(1 − |q|²) is shown as colour: warm (palette.NORTH) for q0 ≥ 0, cool
(palette.SOUTH) for q0 < 0.  Curves crossing q0 = 0 meet the boundary sphere there.
"""

from __future__ import annotations

import numpy as np

import pipeline.palette as palette
from pipeline.algebra import projections
from pipeline.geometry.surfaces import great_circle, shell


def hemisphere_colours(values) -> np.ndarray:
    """Linear RGB (n, 3) by hemisphere: NORTH where q0 >= 0, SOUTH where q0 < 0.

    values: unit quaternions (n, 4), or (n,) scalar parts q0 or their signs (as ``projections.ball``
    returns them).
    """
    v = np.asarray(values, dtype=float)
    q0 = v[..., 0] if v.ndim == 2 and v.shape[-1] == 4 else v
    if q0.ndim != 1:
        raise ValueError(f"hemisphere_colours needs (n, 4) quaternions or (n,) signs, got shape {v.shape}")
    return np.where(q0[:, None] >= 0, np.array(palette.NORTH), np.array(palette.SOUTH))


def ball_points(q, centre=(0.0, 0.0, 0.0), radius: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Unit quaternions (n, 4) -> (points (n, 3) in a ball of `radius` at `centre`, q0 signs (n,))."""
    x, sign = projections.ball(q)
    return np.asarray(centre, float) + radius * x, sign


def split_by_sign(sign) -> list[tuple[int, int, float]]:
    """Index runs [(start, stop, sign)] where the sign of q0 is constant (stop exclusive)."""
    s = np.asarray(sign)
    cuts = np.flatnonzero(s[1:] != s[:-1]) + 1
    starts = np.concatenate([[0], cuts])
    stops = np.concatenate([cuts, [len(s)]])
    return [(int(a), int(b), float(s[a])) for a, b in zip(starts, stops, strict=True)]


def signed_pieces(q, tol: float = 1e-9) -> list[tuple[np.ndarray, float]]:
    """A sampled quaternion curve (n, 4) cut where q0 changes sign: [(ball points (m, 3), sign)].

    The crossing point (q0 = 0 on the chord between the two samples, renormalised, so |x| = 1) ends
    one piece and starts the next: each piece runs up to the boundary sphere and the next leaves
    from the same point.
    """
    q = np.asarray(q, dtype=float)
    x, sign = projections.ball(q)
    runs = split_by_sign(sign)
    crossings = []
    for _, b, _ in runs[:-1]:
        i = b - 1
        t = q[i, 0] / (q[i, 0] - q[i + 1, 0])
        c = (1 - t) * q[i] + t * q[i + 1]
        crossings.append(c[1:] / np.linalg.norm(c[1:]))
    pieces = []
    for k, (a, b, s) in enumerate(runs):
        pts = [x[a:b]]
        if k > 0 and np.linalg.norm(crossings[k - 1] - x[a]) > tol:
            pts.insert(0, crossings[k - 1][None])
        if k < len(runs) - 1 and np.linalg.norm(crossings[k] - x[b - 1]) > tol:
            pts.append(crossings[k][None])
        pieces.append((np.concatenate(pts), s))
    return pieces


def ball_outline(centre=(0.0, 0.0, 0.0), radius: float = 1.0, equator="ghost", tube_radius: float = 0.008):
    """The see-through boundary sphere (q0 = 0) of a ball plus its equator as a depth cue, in
    `equator`'s material ("north"/"south" for a hemisphere's ball; None: no equator)."""
    out = [shell(centre, radius, thickness=0.01 * radius, material="shell")]
    if equator is not None:
        out.append(great_circle((0, 0, 1), radius=radius, center=centre, tube_radius=tube_radius, material=equator))
    return out
