"""S³ in the ball: hemisphere colours and curves cut where q0 changes sign."""

import numpy as np
import pytest

from pipeline import palette
from pipeline.algebra import quaternion
from pipeline.geometry.ball import ball_points, hemisphere_colours, signed_pieces, split_by_sign


def test_hemisphere_colours_from_quaternions_or_signs():
    q = quaternion.from_axis_angle([0, 0, 1], np.array([0.0, 3.0, 3.5, 6.0]))  # q0 = cos(θ/2)
    cols = hemisphere_colours(q)
    np.testing.assert_array_equal(cols, [palette.NORTH, palette.NORTH, palette.SOUTH, palette.SOUTH])
    np.testing.assert_array_equal(hemisphere_colours(np.sign(q[:, 0])), cols)
    with pytest.raises(ValueError, match="quaternions or"):
        hemisphere_colours(np.zeros((2, 3)))


def test_one_parameter_rotation_is_cut_on_the_boundary_sphere():
    theta = np.linspace(0, 4 * np.pi, 401)[:-1]
    q = quaternion.from_axis_angle([0, 0, 1], theta)
    x, sign = ball_points(q, centre=(1, 0, 0), radius=2.0)
    np.testing.assert_allclose(x[:, 2], 2 * np.sin(theta / 2), atol=1e-12)
    assert [s for _, _, s in split_by_sign(sign)] == [1.0, -1.0, 1.0]
    pieces = signed_pieces(q)
    assert [s for _, s in pieces] == [1.0, -1.0, 1.0]
    # Consecutive pieces meet exactly on the boundary sphere (|x| = 1), at +n then at -n.
    for (a, _), (b, _), end in zip(pieces[:-1], pieces[1:], ([0, 0, 1], [0, 0, -1]), strict=True):
        np.testing.assert_allclose(a[-1], b[0], atol=1e-12)
        np.testing.assert_allclose(a[-1], end, atol=1e-12)
