"""The belt trick as quaternion paths (docs/design.md §4, Part I).

A belt's cross-section frames along its length u in [0, 1] form a path q(u) on S^3
from the bottom plate (q = 1) to the top plate.  Both plates fixed means both ends
of the path fixed on S^3 (up to the sign at the top: the frame only sees R(q)).

- A 2π twist about z is the path q(u) = (cos πu, 0, 0, sin πu): from 1 to -1.  Its
  end point -1 differs from the start, so no deformation with fixed ends removes it.
- A 4π twist is a closed loop (1 -> 1) and shrinks to the constant path through
  `shrinking_family`.
"""

from __future__ import annotations

import numpy as np


def twist(u, turns: float = 1.0) -> np.ndarray:
    """A belt twisted by `turns` full turns (2π each) about z: q(u) = (cos πtu, 0, 0, sin πtu).

    u: array (...,) in [0, 1].  Returns (..., 4).
    """
    u = np.asarray(u, dtype=float)
    half = np.pi * turns * u
    z = np.zeros_like(u)
    return np.stack([np.cos(half), z, z, np.sin(half)], axis=-1)


def shrinking_family(u, s) -> np.ndarray:
    """The 4π twist undone: q(φ; ψ) = (cos²ψ + sin²ψ cos φ, 0, sinψ cosψ (1 − cos φ), sinψ sin φ).

    φ = 2πu along the belt; ψ = (π/2)(1 − s) for animation time s in [0, 1].
    s = 0 is the 4π turn about z, s = 1 the untwisted belt (the identity everywhere).
    Unit norm and q = 1 at both ends for every s.  u, s broadcast; returns (..., 4).
    """
    u, s = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(s, dtype=float))
    if np.any((s < 0) | (s > 1)):
        raise ValueError("animation time s must lie in [0, 1]")
    phi = 2 * np.pi * u
    psi = 0.5 * np.pi * (1.0 - s)
    c, sn = np.cos(psi), np.sin(psi)
    return np.stack(
        [c * c + sn * sn * np.cos(phi), np.zeros_like(phi), sn * c * (1 - np.cos(phi)), sn * np.sin(phi)], axis=-1
    )
