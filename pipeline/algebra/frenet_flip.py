"""The Frenet flip on S³: across an inflection the Frenet frame jumps by a half turn about T
(docs/design.md §4, Part III).

Where the curvature passes through zero with ``x''`` changing direction, ``N`` and ``B`` change
sign and ``T`` does not: ``R_+ = R_- diag(1, -1, -1)``, a half turn about the body x axis, so
the quaternions jump by right multiplication by ``i = (0, 1, 0, 0)``: ``q_+ = ± q_- i``.
:func:`frenet_jump` measures ``q̄_- q_+`` on the two sides of an inflection.
"""

from __future__ import annotations

import numpy as np

from . import quaternion as quat
from .curves import Curve
from .frames import frenet_frames

__all__ = ["frenet_jump"]


def frenet_jump(curve: Curve, t0: float, eps: float) -> np.ndarray:
    """``q̄(t0 - eps) q(t0 + eps)`` (4,) of the Frenet quaternions either side of ``t0``, the sign of
    the second chosen so the result has a non-negative ``i`` component.  At an inflection it tends
    to ``i = (0, 1, 0, 0)`` as ``eps -> 0`` (the flip); at a regular point to ``1`` up to sign.

    Raises if the curvature vanishes at ``t0 ± eps``."""
    if not eps > 0:
        raise ValueError(f"eps must be positive, got {eps!r}")
    f = frenet_frames(curve, np.array([t0 - eps, t0 + eps]))
    q = quat.from_matrix(f)
    j = quat.multiply(quat.conjugate(q[0]), q[1])
    return -j if j[1] < 0 else j
