"""Open curves with fixed end frames: the closed-form shortest twist against a direct minimiser."""

import numpy as np
import pytest

from pipeline.algebra import curves, frames, optimal
from pipeline.algebra import open_framing as OF
from pipeline.algebra import quaternion as Q

HELIX = curves.helix(1.0, 0.5, turns=1.0)


def ends(points, a, b):
    """A start frame at points[0] turned by a about T and an end frame at points[-1] turned by b,
    both from an arbitrary (not transported) normal: built by hand, not by the code under test."""
    T = frames.tangents(points)
    out = []
    for t, ang in ((T[0], a), (T[-1], b)):
        n = np.cross(t, [0.3, -0.2, 0.9])
        n /= np.linalg.norm(n)
        n = np.cos(ang) * n + np.sin(ang) * np.cross(t, n)
        out.append(np.stack([t, n, np.cross(t, n)], axis=1))
    return out


@pytest.mark.parametrize("a,b", [(0.4, 2.9), (-1.0, -2.5)])
def test_closed_form_meets_the_end_frames_and_matches_a_direct_minimiser(a, b):
    pts = HELIX(HELIX.parameters(30))
    fa, fb = ends(pts, a, b)
    o = OF.open_framing(pts, fa, fb)
    qb = Q.from_matrix(fb)
    assert len(o.classes) == 2 and o.classes[0].length <= o.classes[1].length
    assert abs(o.classes[0].delta) <= np.pi + 1e-12
    for c in o.classes:
        assert np.allclose(c.frames[0], fa, atol=1e-12) and np.allclose(c.frames[-1], fb, atol=1e-10)
        assert np.allclose(c.q[-1], c.sign * qb, atol=1e-10)  # class +1 ends at +q_b, -1 at -q_b
        assert np.allclose(c.frames[:, :, 0], frames.tangents(pts), atol=1e-9)  # T stays the tangent
        # the direct minimiser over the inner twists, pinned to this class's end quaternion
        phi, length, res = OF.minimize_open_twist(o.parallel_q, c.q[-1])
        cf = optimal.discrete_s3_length(c.q)
        assert length <= cf + 1e-9 and cf / length - 1 < 2e-3, (cf, length)
        assert abs(length / c.length - 1) < 0.01
        assert np.abs(phi - c.twist).max() < 0.05 * max(1.0, abs(c.delta))
    # the two classes end at opposite quaternions: the same frame, the two classes of paths
    assert np.allclose(o.classes[0].q[-1], -o.classes[1].q[-1], atol=1e-10)


def test_the_shorter_class_is_the_global_minimum_from_random_starts():
    pts = HELIX(HELIX.parameters(24))
    fa, fb = ends(pts, 0.7, -2.0)
    o = OF.open_framing(pts, fa, fb)
    best = o.classes[0]
    rng = np.random.default_rng(5)
    for _ in range(2):
        start = np.concatenate([[0.0], rng.normal(scale=1.0, size=22), [0.0]])
        for c in o.classes:
            _, length, _ = OF.minimize_open_twist(o.parallel_q, c.q[-1], phi0=start)
            assert length >= best.length * (1 - 0.01)


def test_validation():
    pts = HELIX(HELIX.parameters(20))
    fa, fb = ends(pts, 0.0, 0.0)
    with pytest.raises(ValueError, match="start_frame's first column"):
        OF.open_framing(pts, fb, fb)
    with pytest.raises(ValueError, match="end_frame must be a 3x3"):
        OF.open_framing(pts, fa, np.eye(2))
    with pytest.raises(ValueError, match="no curvature"):
        line = np.linspace(0, 1, 10)[:, None] * np.array([1.0, 0, 0])
        OF.open_framing(line, np.eye(3), np.eye(3))
