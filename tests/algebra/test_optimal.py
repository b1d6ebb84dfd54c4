"""pipeline.algebra.optimal: closure defect, the two optimal closing classes, numerical cross-check."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from pipeline.algebra import curves as C
from pipeline.algebra import frames as F
from pipeline.algebra import optimal as O
from pipeline.algebra import quaternion as Q

KNOT = C.torus_knot(2, 3)
KNOT35 = C.torus_knot(3, 5, 1.0, 0.5)


def integral(curve, f):
    return quad(lambda s: float(f(np.array([s]))[0]), 0.0, curve.period, limit=500, epsabs=1e-13, epsrel=1e-13)[0]


def wrap(a):
    return float(np.angle(np.exp(1j * a)))


@pytest.fixture(scope="module")
def knot_fine():
    return O.optimal_framing(KNOT, 400)


def test_defect_and_total_curvature_of_an_analytic_curve(knot_fine):
    of = knot_fine
    tot_tau = integral(KNOT, lambda s: KNOT.speed(s) * KNOT.torsion(s))
    k_tot = integral(KNOT, lambda s: KNOT.speed(s) * KNOT.curvature(s))
    assert abs(wrap(of.defect + tot_tau)) < 1e-9
    assert -np.pi < of.defect <= np.pi and abs(of.defect) > 0.3
    assert of.K_total == pytest.approx(k_tot, rel=1e-12)
    assert of.K[0] == 0.0 and np.all(np.diff(of.K) > 0) and of.K[-1] < of.K_total
    np.testing.assert_allclose(of.holonomy[2:], 0.0, atol=1e-9)  # a rotation about T
    assert of.points.shape == (400, 3) and of.parallel.q.shape == (400, 4)


def test_two_classes_lengths_signs_and_windings(knot_fine):
    of = knot_fine
    plus, minus = of.closing(1), of.closing(-1)
    assert {c.sign for c in of.classes} == {1, -1}
    assert of.classes[0].length <= of.classes[1].length
    for c in of.classes:
        assert c.delta == pytest.approx(of.defect + 2 * np.pi * c.n, abs=1e-12)
        assert c.length == pytest.approx(0.5 * np.hypot(of.K_total, c.delta), rel=1e-14)
        np.testing.assert_allclose(c.twist, -c.delta * of.K / of.K_total, atol=1e-14)
        # closure on S³: the continued twisted end is sign * q(0)
        end = Q.multiply(of.holonomy, [np.cos(-c.delta / 2), np.sin(-c.delta / 2), 0, 0])
        np.testing.assert_allclose(end, [c.sign, 0, 0, 0], atol=1e-9)
        np.testing.assert_allclose(Q.to_matrix(c.q), c.frames, atol=1e-13)
        np.testing.assert_allclose(c.frames[:, :, 0], of.parallel.frames[:, :, 0], atol=1e-14)
        # the discrete S³ length converges to the closed form
        assert O.discrete_s3_length(c.q, closed=True) == pytest.approx(c.length, rel=2e-4)
    assert abs(abs(plus.delta - minus.delta) - 2 * np.pi) < 1e-12
    assert min(abs(plus.delta), abs(minus.delta)) <= np.pi
    # the shorter class is the one with |delta| <= pi
    assert abs(of.classes[0].delta) <= np.pi


def test_parallel_transport_length_is_half_total_curvature(knot_fine):
    of = knot_fine
    # the polygon through n samples, closed through the transported end point
    assert O.discrete_s3_length(of.parallel.q) == pytest.approx(0.5 * of.K[-1], rel=1e-4)
    fine = O.optimal_framing(KNOT, 4000)
    assert O.discrete_s3_length(fine.parallel.q) == pytest.approx(0.5 * fine.K[-1], rel=1e-6)


def test_parallel_transport_is_the_shortest_open_framing(knot_fine):
    q = knot_fine.parallel.q
    base = O.discrete_s3_length(q)
    rng = np.random.default_rng(5)
    s = np.linspace(0, 1, len(q))
    for _ in range(5):
        bump = rng.normal() * np.sin(np.pi * s * rng.integers(1, 4))  # fixed ends
        assert O.discrete_s3_length(O.twist_quaternions(q, bump)) > base


def test_polyline_input_gives_the_same_defect_and_closes_its_frames():
    pts = KNOT(KNOT.parameters(2000))
    of = O.optimal_framing(pts)
    tot_tau = integral(KNOT, lambda s: KNOT.speed(s) * KNOT.torsion(s))
    assert abs(wrap(of.defect + tot_tau)) < 1e-6
    assert abs(wrap(of.defect - F.closing_twist(pts, of.parallel.frames))) < 1e-12
    for c in of.classes:
        # what is left at the closing segment is its own share of the twist
        share = c.delta * (of.K_total - of.K[-1]) / of.K_total
        assert abs(wrap(F.closing_twist(pts, c.frames) - share)) < 1e-9
        end = Q.multiply(of.holonomy, [np.cos(-c.delta / 2), np.sin(-c.delta / 2), 0, 0])
        np.testing.assert_allclose(end, [c.sign, 0, 0, 0], atol=1e-9)


def test_viviani_closes_untwisted_in_the_plus_class():
    of = O.optimal_framing(C.viviani(), 300)
    assert abs(of.defect) < 1e-9  # a spherical curve: total torsion 0
    plus, minus = of.closing(1), of.closing(-1)
    assert abs(plus.delta) < 1e-9 and plus.length == pytest.approx(0.5 * of.K_total)
    assert abs(minus.delta) == pytest.approx(2 * np.pi)
    np.testing.assert_allclose(plus.q, of.parallel.q, atol=1e-9)


@pytest.mark.parametrize("curve, n", [(KNOT, 60), (KNOT35, 100)], ids=["knot23-60", "knot35-100"])
def test_numerical_minimiser_agrees_with_the_closed_form(curve, n):
    """Acceptance: L-BFGS-B on the discrete S³ length over per-sample twists, started from zero
    twist, finds the closed-form class lengths 1/2 sqrt(K_tot² + Delta_n²) within 1%.

    The discrete polygon is shorter than the smooth curve by O(h²) (chords); the (3,5) knot
    turns twice as fast, so it needs 100 samples (at 60 it is 1.2% short)."""
    of = O.optimal_framing(curve, n)
    for c in of.classes:
        phi, length, res = O.minimize_closing_twist(of.parallel.q, c.sign)
        assert res.success, res.message
        assert abs(length / c.length - 1) < 0.01, (length, c.length)
        # the closed-form twist is (discretely) near-optimal, and the optimum has its shape
        cf = O.discrete_s3_length(c.q, closed=True)
        assert length <= cf + 1e-9 and cf / length - 1 < 2e-3
        assert np.abs(phi - c.twist).max() < 0.05 * max(1.0, abs(c.delta))
        # the optimized loop closes in the requested class: continuity up to sign * q(0)
        qt = O.twist_quaternions(of.parallel.q, phi)
        assert np.sum(qt[1:] * qt[:-1], axis=1).min() > 0.9
        assert c.sign * (qt[-1] @ qt[0]) > 0.9


def test_minimiser_on_polyline_input():
    pts = KNOT(KNOT.parameters(60))
    of = O.optimal_framing(pts)
    best = of.classes[0]
    phi, length, _ = O.minimize_closing_twist(of.parallel.q, best.sign, phi0=np.zeros(60))
    assert abs(length / best.length - 1) < 0.01


def test_discrete_s3_length():
    a = np.linspace(0, 3.0, 50)
    q = Q.from_axis_angle([0, 0, 1], a)
    assert O.discrete_s3_length(q) == pytest.approx(1.5, rel=1e-13)  # half the rotation angle
    flips = np.where(np.random.default_rng(1).random(50) < 0.5, -1.0, 1.0)[:, None]
    assert O.discrete_s3_length(q * flips) == pytest.approx(1.5, rel=1e-13)  # sign-independent
    loop = Q.from_axis_angle([0, 0, 1], np.linspace(0, 2 * np.pi, 40, endpoint=False))
    assert O.discrete_s3_length(loop, closed=True) == pytest.approx(np.pi, rel=1e-13)
    with pytest.raises(ValueError, match=r"shape \(n, 4\)"):
        O.discrete_s3_length(np.ones((1, 4)))


def test_optimal_framing_validates():
    with pytest.raises(ValueError, match="not a closed curve"):
        O.optimal_framing(C.helix(), 50)
    with pytest.raises(ValueError, match="n .* is required"):
        O.optimal_framing(KNOT)
    with pytest.raises(ValueError, match="sign must be"):
        O.minimize_closing_twist(np.tile([1.0, 0, 0, 0], (5, 1)), sign=0)
