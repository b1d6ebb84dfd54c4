"""Argument checks shared by every layer: errors that name the argument, its shape and the bad entry.

The one home for validating arrays handed to public functions (docs/design.md §3); numpy only.
"""

from __future__ import annotations

import numpy as np

#: How far from 1 a norm may be before a "unit" argument is refused (then it is renormalized exactly).
UNIT_ATOL = 1e-8


def _first_bad(mask: np.ndarray) -> tuple[int, ...]:
    return tuple(int(i) for i in np.argwhere(mask)[0])


def as_array(x, name: str, dim: int) -> np.ndarray:
    """`x` as float64 of shape ``(..., dim)`` with finite entries, else ValueError naming `name`."""
    a = np.asarray(x, dtype=np.float64)
    if a.ndim == 0 or a.shape[-1] != dim:
        raise ValueError(f"{name} must have shape (..., {dim}), got shape {a.shape}")
    finite = np.isfinite(a)
    if not finite.all():
        raise ValueError(f"{name} must be finite; non-finite entry at index {_first_bad(~finite)}")
    return a


def as_vec3(x, name: str, *, allow_scalar: bool = False) -> np.ndarray:
    """One finite 3-vector (a scalar s means (s, s, s) when `allow_scalar`), else ValueError."""
    a = np.asarray(x, dtype=np.float64)
    if allow_scalar and a.shape == ():
        a = np.full(3, float(a))
    if a.shape != (3,) or not np.isfinite(a).all():
        raise ValueError(f"{name} must be a finite 3-vector, got {x!r}")
    return a


def as_unit_vec3(x, name: str) -> np.ndarray:
    """A non-zero finite 3-vector, normalized."""
    a = as_vec3(x, name)
    norm = np.linalg.norm(a)
    if norm < 1e-12:
        raise ValueError(f"{name} must be non-zero, got {x!r}")
    return a / norm


def as_unit(x, name: str, dim: int, atol: float = UNIT_ATOL) -> np.ndarray:
    """`x` of shape ``(..., dim)`` checked to be unit within `atol`, then renormalized exactly."""
    a = as_array(x, name, dim)
    n = np.sqrt(np.einsum("...i,...i->...", a, a))
    bad = np.abs(n - 1.0) > atol
    if np.any(bad):
        idx = _first_bad(bad)
        raise ValueError(
            f"{name} must be unit (| |{name}| - 1 | <= {atol:g}); got norm {float(n[idx]):.6g} at index {idx}; "
            "normalize it first (quaternion.normalize)"
        )
    return a / n[..., None]


def positive(x, name: str) -> float:
    """A positive finite number, else ValueError naming `name`."""
    v = float(x)
    if not np.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} must be a positive finite number, got {x!r}")
    return v
