"""The belt trick: a ribbon between fixed plates whose frames are a path on S³ (docs/design.md §4, Part I).

The oracles are independent of the construction: the tangent is checked by integrating it back to the
points and by finite differences, the twist by the frames' own angular velocity, the writhe against a
midpoint Gauss double integral, and Călugăreanu's Lk = Tw + Wr with the exact polygon linking number.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import cumulative_simpson
from scipy.spatial import cKDTree

from pipeline.algebra import belt, quaternion
from pipeline.algebra.curves import finite_difference_derivatives, torus_knot
from pipeline.algebra.hopf import linking_number
from pipeline.algebra.integrators import angular_velocity

TIMES = np.round(np.linspace(0.0, 1.0, 11), 12)
RIGHT_PLATE = np.array([belt.SPAN, 0.0, 0.0])
U = np.linspace(0.0, 1.0, 501)


class _States(dict):
    """(s, full_turns) -> Belt with 1201 samples (the figure's sampling), computed once."""

    def __missing__(self, key):
        s, k = key
        self[key] = value = belt.belt(round(float(s), 12), k, samples=1201)
        return value


@pytest.fixture(scope="module")
def states():
    return _States()


# ----------------------------------------------------------------------------------------------
# plates, ends, norms


@pytest.mark.parametrize("s", TIMES)
def test_plates_are_fixed_and_the_paths_end_at_plus_and_minus_one(states, s):
    for k, end in ((2, [1.0, 0, 0, 0]), (1, [-1.0, 0, 0, 0])):
        b = states[s, k]
        np.testing.assert_allclose(b.points[0], 0.0, atol=1e-12)
        np.testing.assert_allclose(b.points[-1], RIGHT_PLATE, atol=1e-9)
        np.testing.assert_allclose(b.q[0], [1.0, 0, 0, 0], atol=1e-15)
        np.testing.assert_allclose(b.q[-1], end, atol=1e-8)  # 4π: a closed loop; 2π: ends at -1
        np.testing.assert_allclose(b.frames[0], np.eye(3), atol=1e-12)
        np.testing.assert_allclose(b.frames[-1], np.eye(3), atol=1e-8)
        np.testing.assert_allclose(np.linalg.norm(b.q, axis=1), 1.0, atol=1e-12)
        # sign-continuous: a path, not a cloud of ±q
        assert np.min(np.sum(b.q[1:] * b.q[:-1], axis=1)) > 0.9


def test_both_belts_make_the_same_motion_and_end_in_their_starting_shape(states):
    for s in TIMES:
        np.testing.assert_allclose(states[s, 1].points, states[s, 2].points, atol=1e-12)
    np.testing.assert_allclose(states[1.0, 2].points, states[0.0, 2].points, atol=1e-9)
    assert not np.allclose(states[0.5, 2].points, states[0.0, 2].points, atol=0.5)  # it does move


def test_twist_goes_from_two_turns_to_none_and_from_one_turn_to_minus_one(states):
    four = np.array([states[s, 2].turns for s in TIMES])
    two = np.array([states[s, 1].turns for s in TIMES])
    assert np.isclose(four[0], 2.0, atol=1e-12) and np.isclose(four[-1], 0.0, atol=1e-6)
    np.testing.assert_allclose(two, four - 1.0, atol=1e-12)
    assert np.all(np.diff(four) < 0)  # the twist drains steadily into the loop
    assert np.isclose(states[0.5, 2].turns, 1.0, atol=1e-6)  # half way: one turn left, one in the loop


def test_holonomy_is_continuous_and_gains_two_full_turns():
    betas, _, gamma = belt._family()
    assert np.max(np.abs(np.diff(gamma))) < np.pi / 3  # fine enough for an unambiguous unwrap
    assert np.isclose(gamma[0], 0.0, atol=1e-9)
    assert np.isclose(gamma[-1], 4 * np.pi, atol=1e-6)
    s = np.linspace(0, 1, 41)
    g = np.array([belt.holonomy(x) for x in s])
    assert np.max(np.abs(np.diff(g))) < np.pi / 3
    assert np.all(np.diff(g) >= -1e-9)


# ----------------------------------------------------------------------------------------------
# an inextensible ribbon whose tangent is the frame's T


@pytest.mark.parametrize("s", [0.0, 0.2, 0.45, 0.5, 0.7, 1.0])
def test_length_is_fixed_and_the_samples_are_at_equal_arclength(states, s):
    b = states[s, 2]
    seg = np.linalg.norm(np.diff(b.points, axis=0), axis=1)
    h = belt.LENGTH / (len(seg))
    # a chord of an arc of length h falls short by about κ²h³/24: under 1e-3 h for κ < 15 here
    np.testing.assert_allclose(seg, h, rtol=1e-3)
    coarse = belt.belt(s, 2, samples=601).points
    l1, l2 = np.sum(np.linalg.norm(np.diff(coarse, axis=0), axis=1)), seg.sum()
    assert abs((4 * l2 - l1) / 3 - belt.LENGTH) < 1e-6  # Richardson: the smooth curve's length


@pytest.mark.parametrize("s", [0.0, 0.2, 0.4, 0.6, 0.8])
def test_centreline_is_the_integral_of_the_frames_T_column(states, s):
    """x(σ) = x(0) + ∫ T dσ, with T the first column of R(q) from the integrated frames."""
    b = states[s, 1]
    sig = b.u * belt.LENGTH
    T = b.frames[:, :, 0]
    x = cumulative_simpson(T, x=sig, axis=0, initial=0.0)
    np.testing.assert_allclose(x, b.points, atol=2e-5)
    # and by finite differences of the drawn points (4th order), samples away from nothing
    d1 = finite_difference_derivatives(b.points, sig)[0]
    np.testing.assert_allclose(d1 / np.linalg.norm(d1, axis=1)[:, None], T, atol=2e-3)


@pytest.mark.parametrize("s", np.round(np.linspace(0.0, 1.0, 21), 12))
def test_width_direction_is_perpendicular_to_the_drawn_tangent(states, s):
    """|N·T| with T from 4th-order finite differences of the points: below 1e-3 at the figure's
    times; on the whole family below 4e-3, the differencing error where the curvature jumps at J
    (largest for a small loop, s near 0 or 1)."""
    b = states[s, 2]
    d1 = finite_difference_derivatives(b.points, b.u * belt.LENGTH)[0]
    t = d1 / np.linalg.norm(d1, axis=1)[:, None]
    figure_time = np.isclose(s * 5, round(s * 5))
    assert np.max(np.abs(np.sum(t * b.frames[:, :, 1], axis=1))) < (1e-3 if figure_time else 4e-3)


@pytest.mark.parametrize("s", [0.2, 0.5, 0.8])
def test_frames_twist_only_on_the_hanging_part_and_by_phi(states, s):
    """Twist rate ω·T from the quaternions' own angular velocity: it integrates to Tw·2π, and it is
    zero on the loop and the neck (parallel transport there)."""
    for k in (1, 2):
        b = states[s, k]
        sig = b.u * belt.LENGTH
        rate = angular_velocity(b.q, sig, frame="body")[:, 0]
        total = np.sum(0.5 * (rate[1:] + rate[:-1]) * np.diff(sig))
        assert abs(total - 2 * np.pi * b.turns) < 2e-3
        past = sig > b.hanging + 0.05
        assert np.max(np.abs(rate[past])) < 5e-3  # 0 exactly; finite differences of q leave ~h²|ω|³


# ----------------------------------------------------------------------------------------------
# it never passes through itself or through a plate


def _surface(b, width=0.22, thickness=0.03, across=7):
    N, B = b.frames[:, :, 1], b.frames[:, :, 2]
    pts = [b.points + a * N + t * B for a in np.linspace(-width / 2, width / 2, across)
           for t in (-thickness / 2, thickness / 2)]
    return np.concatenate(pts), np.tile(np.arange(len(b.points)), 2 * across)


@pytest.mark.parametrize("s", np.linspace(0.0, 1.0, 21))
def test_ribbon_never_comes_near_itself_or_the_plates(s):
    b = belt.belt(s, 2, samples=1201)
    surf, idx = _surface(b)
    h = belt.LENGTH / (len(b.points) - 1)
    pairs = cKDTree(surf).query_pairs(0.2, output_type="ndarray")
    far = np.abs(idx[pairs[:, 0]] - idx[pairs[:, 1]]) * h > 0.6  # more than 0.6 apart along the belt
    closest = np.min(np.linalg.norm(surf[pairs[far, 0]] - surf[pairs[far, 1]], axis=1), initial=np.inf)
    assert closest > 0.15  # five times the belt's thickness
    # The right plate fits in the ball of radius 0.23 about its centre; only the neck comes closer.
    away = idx * h < belt.LENGTH - belt.R_IN
    assert np.min(np.linalg.norm(surf[away] - RIGHT_PLATE, axis=1)) > 0.32
    # The left plate is at the origin and the belt leaves it along +x̂ only.
    near = np.linalg.norm(surf, axis=1) < 0.3
    assert np.all(idx[near] * h < 0.35)


def test_loop_points_get_strictly_closer_to_the_plate():
    """The reason the loop cannot meet itself: its distance from P falls strictly along it."""
    for beta in np.linspace(0.0, np.pi, 13):
        t = np.linspace(0.0, 1.0, 2001)
        r = np.linalg.norm(belt._loop(t, beta)[0] - RIGHT_PLATE, axis=1)
        assert np.all(np.diff(r) < 0)
        assert r[-1] == pytest.approx(belt.R_IN) and r[0] == pytest.approx(belt.R_OUT)


# ----------------------------------------------------------------------------------------------
# Lk = Tw + Wr


def _midpoint_writhe(c):
    """Writhe of a closed polyline by the midpoint rule for the Gauss double integral (oracle)."""
    d = np.roll(c, -1, axis=0) - c
    m = c + 0.5 * d
    r = m[:, None, :] - m[None, :, :]
    dist = np.linalg.norm(r, axis=-1)
    np.fill_diagonal(dist, np.inf)
    cross = np.cross(d[:, None, :], d[None, :, :])
    return float(np.sum(np.einsum("ijk,ijk->ij", r, cross) / dist**3) / (4 * np.pi))


def test_writhe_of_polygons_against_the_gauss_integral():
    t = np.linspace(0, 2 * np.pi, 700, endpoint=False)
    knot = torus_knot(2, 3, 1.0, 0.4)(t)
    assert belt.writhe(knot) == pytest.approx(_midpoint_writhe(knot), abs=2e-3)
    assert abs(belt.writhe(knot)) > 1.0  # a trefoil writhes
    circle = np.stack([np.cos(t), np.sin(t), 0 * t], axis=1)
    assert abs(belt.writhe(circle)) < 1e-12  # planar


@pytest.mark.parametrize("s", [0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
def test_calugareanu_linking_is_twist_plus_writhe(s):
    """Close the centreline and an edge of the ribbon with the same planar return path (the edge
    offset along ŷ, the frames' N at both plates): Lk = Tw + Wr, an integer that drops by 2 when the
    loop passes over the right plate (it crosses the return path at s = 1/2)."""
    back = belt.closure()
    eps = 0.02
    for k in (1, 2):
        b = belt.belt(s, k, samples=601)
        centre = np.concatenate([b.points, back])
        edge = np.concatenate([b.points + eps * b.frames[:, :, 1], back + [0.0, eps, 0.0]])
        lk = linking_number(centre, edge)
        wr = belt.writhe(centre)
        assert abs(lk - round(lk)) < 1e-6
        expected = k if s < 0.5 else k - 2  # 4π: 2 -> 0; 2π: 1 -> -1
        assert round(lk) == expected
        assert abs(lk - (b.turns + wr)) < 2e-3


# ----------------------------------------------------------------------------------------------
# arguments


def test_rejects_bad_arguments():
    with pytest.raises(ValueError, match="animation time s"):
        belt.belt(1.5)
    with pytest.raises(ValueError, match="animation time s"):
        belt.loop_angle(-0.1)
    with pytest.raises(ValueError, match="full_turns"):
        belt.belt(0.3, full_turns=1.5)
    with pytest.raises(ValueError, match="samples"):
        belt.belt(0.3, samples=4)


@settings(max_examples=12, deadline=None)
@given(st.floats(0.0, 1.0), st.integers(0, 3))
def test_any_time_and_twist_keeps_the_plates(s, k):
    b = belt.belt(s, k, samples=200)
    np.testing.assert_allclose(b.q[-1], [(-1.0) ** k, 0, 0, 0], atol=1e-8)
    np.testing.assert_allclose(b.points[-1], RIGHT_PLATE, atol=1e-9)
    assert b.turns == pytest.approx(k - belt.holonomy(s) / (2 * np.pi), abs=1e-9)


# ----------------------------------------------------------------------------------------------
# the abstract homotopy on S³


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
