"""The Frenet flip is exactly right multiplication by i (up to sign), in the limit across an inflection."""

import numpy as np
import pytest

from pipeline.algebra import curves
from pipeline.algebra.curves import Curve
from pipeline.algebra.frenet_flip import frenet_jump


def inflected(a=0.0):
    """(t, t³ + a t⁴, t⁵): x'' = (0, 6t + 12 a t², 20t³) vanishes at t = 0 and turns round; a
    non-planar curve, point-symmetric about 0 for a = 0 (then the jump is i at every eps)."""
    def f(t, k):
        c = [(t, t ** 3 + a * t ** 4, t ** 5), (1 + 0 * t, 3 * t ** 2 + 4 * a * t ** 3, 5 * t ** 4),
             (0 * t, 6 * t + 12 * a * t ** 2, 20 * t ** 3), (0 * t, 6 + 24 * a * t, 60 * t ** 2)][k]
        return np.stack(c, axis=-1)
    return Curve("inflected", f, (-1.0, 1.0))


@pytest.mark.parametrize("curve,t0", [(curves.sine_wave(1.0, 1.0), np.pi), (inflected(0.0), 0.0),
                                      (inflected(0.7), 0.0)])
def test_the_jump_across_an_inflection_tends_to_i(curve, t0):
    i = np.array([0.0, 1.0, 0.0, 0.0])
    errs = [np.linalg.norm(frenet_jump(curve, t0, eps) - i) for eps in (1e-2, 1e-3, 1e-4)]
    assert errs[2] < 2e-3 and errs[2] <= errs[1] + 1e-15 <= errs[0] + 2e-15  # converges to i
    # oracle: the frames either side differ by diag(1, -1, -1) (T kept, N and B reversed)
    from pipeline.algebra.frames import frenet_frames

    f = frenet_frames(curve, np.array([t0 - 1e-5, t0 + 1e-5]))
    assert np.allclose(f[0].T @ f[1], np.diag([1.0, -1.0, -1.0]), atol=1e-3)


def test_without_symmetry_the_jump_converges_to_i():
    c = inflected(0.7)
    i = np.array([0.0, 1.0, 0.0, 0.0])
    e1, e2 = (np.linalg.norm(frenet_jump(c, 0.0, eps) - i) for eps in (1e-2, 1e-3))
    assert e2 > 0 and e1 / e2 > 100  # not exact at finite eps, and the error vanishes fast: the limit is i


def test_at_a_regular_point_there_is_no_jump():
    j = frenet_jump(curves.helix(), 1.0, 1e-5)
    assert abs(abs(j[0]) - 1) < 1e-8  # q+ = ±q-: no flip
