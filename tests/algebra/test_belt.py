"""The belt trick's quaternion paths (docs/design.md §4, Part I)."""

import numpy as np
import pytest

from pipeline.algebra import belt, quaternion

U = np.linspace(0.0, 1.0, 501)


@pytest.mark.parametrize("s", np.linspace(0.0, 1.0, 11))
def test_shrinking_family_is_unit_and_closed_for_every_s(s):
    q = belt.shrinking_family(U, s)
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-14)
    np.testing.assert_allclose(q[0], [1, 0, 0, 0], atol=1e-14)
    np.testing.assert_allclose(q[-1], [1, 0, 0, 0], atol=1e-14)


def test_family_ends_are_the_4pi_twist_and_the_identity():
    start = belt.shrinking_family(U, 0.0)
    four_pi = quaternion.from_axis_angle([0, 0, 1], 4 * np.pi * U)
    np.testing.assert_allclose(start, four_pi, atol=1e-12)
    np.testing.assert_allclose(belt.shrinking_family(U, 1.0), np.tile([1.0, 0, 0, 0], (len(U), 1)), atol=1e-15)


def test_family_is_continuous_in_s():
    """A homotopy: nearby s give nearby loops (uniformly in u)."""
    s = np.linspace(0, 1, 201)
    q = belt.shrinking_family(U[None, :], s[:, None])
    jumps = np.max(np.linalg.norm(np.diff(q, axis=0), axis=-1))
    assert jumps < 0.05


def test_2pi_twist_runs_from_1_to_minus_1_but_its_frames_close():
    q = belt.twist(U, turns=1.0)
    np.testing.assert_allclose(q[0], [1, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(q[-1], [-1, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(quaternion.to_matrix(q[-1]), np.eye(3), atol=1e-15)
    # It is a 2π rotation about z along the belt.
    np.testing.assert_allclose(quaternion.to_matrix(q[250]), quaternion.to_matrix(
        quaternion.from_axis_angle([0, 0, 1], np.pi)), atol=1e-12)


def test_rejects_time_outside_unit_interval():
    with pytest.raises(ValueError, match="animation time s"):
        belt.shrinking_family(U, 1.5)
