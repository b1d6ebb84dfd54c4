"""pipeline.algebra.curves: analytic test curves, curvature/torsion, finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.algebra import curves as C

CURVES = [
    C.helix(1.0, 0.4),
    C.helix(0.7, -0.3),
    C.circle(2.0),
    C.torus_knot(2, 3, 1.0, 0.4),
    C.torus_knot(3, 5, 1.2, 0.5),
    C.cubic(1.5),
    C.sine_wave(0.8, 2.0),
    C.viviani(1.3),
]
IDS = [c.name for c in CURVES]


@pytest.mark.parametrize("curve", CURVES, ids=IDS)
def test_analytic_derivatives_match_numerical_differentiation_of_the_lower_one(curve):
    t = np.linspace(*curve.domain, 37)
    h = 1e-5
    for k in (1, 2, 3):
        lo = curve.derivative
        num = (lo(t + h, k - 1) - lo(t - h, k - 1)) / (2 * h)
        np.testing.assert_allclose(curve.derivative(t, k), num, atol=2e-8 * max(1.0, np.abs(num).max()))


@pytest.mark.parametrize("curve", [c for c in CURVES if c.closed], ids=[c.name for c in CURVES if c.closed])
def test_closed_curves_are_periodic(curve):
    t = np.linspace(0, curve.period, 11)
    for k in range(4):
        np.testing.assert_allclose(curve.derivative(t + curve.period, k), curve.derivative(t, k), atol=1e-11)
    ts = curve.parameters(10)
    assert ts[-1] < curve.period and len(ts) == 10  # end point not repeated


def test_helix_curvature_torsion_speed():
    a, b = 0.7, -0.3
    h = C.helix(a, b)
    t = np.linspace(0, 10, 50)
    np.testing.assert_allclose(h.curvature(t), a / (a * a + b * b), rtol=1e-14)
    np.testing.assert_allclose(h.torsion(t), b / (a * a + b * b), rtol=1e-13)
    np.testing.assert_allclose(h.speed(t), np.hypot(a, b), rtol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(h.tangent(t), axis=-1), 1.0, rtol=1e-15)
    # broadcasting over arbitrary parameter shapes
    assert h(t.reshape(5, 10)).shape == (5, 10, 3)
    assert h.curvature(t.reshape(5, 10)).shape == (5, 10)


def test_viviani_closed_forms():
    a = 1.3
    v = C.viviani(a)
    t = np.linspace(0, 4 * np.pi, 101)
    np.testing.assert_allclose(np.linalg.norm(v(t), axis=-1), 2 * a, rtol=1e-14)  # on the sphere
    np.testing.assert_allclose(v.curvature(t), np.sqrt(13 + 3 * np.cos(t)) / (a * (3 + np.cos(t)) ** 1.5), rtol=1e-12)
    np.testing.assert_allclose(v.torsion(t), 6 * np.cos(t / 2) / (a * (13 + 3 * np.cos(t))), atol=1e-13)
    assert v.curvature(t).min() >= 1 / (2 * a) - 1e-12


def test_circle_and_planar_curves_have_zero_torsion_where_defined():
    c = C.circle(2.0)
    t = np.linspace(0, 6, 20)
    np.testing.assert_allclose(c.curvature(t), 0.5, rtol=1e-14)
    np.testing.assert_allclose(c.torsion(t), 0.0, atol=1e-15)
    s = C.sine_wave(0.8, 2.0)
    ts = np.array([0.3, 1.0, 2.0])
    np.testing.assert_allclose(s.torsion(ts), 0.0, atol=1e-15)


def test_cubic_curvature_vanishes_at_the_inflection_and_torsion_refuses():
    c = C.cubic(1.5)
    t = np.array([-0.5, 0.0, 0.5])
    k = c.curvature(t)
    assert k[1] == 0.0 and k[0] > 0.1 and k[2] > 0.1
    np.testing.assert_allclose(k[2], 6 * 1.5 * 0.5 / (1 + 9 * 1.5**2 * 0.5**4) ** 1.5, rtol=1e-14)
    with pytest.raises(ValueError, match="torsion undefined at flat index 1"):
        c.torsion(t)
    np.testing.assert_array_equal(c.torsion(t, at_zero_curvature="zero"), 0.0)


def test_formula_functions_validate():
    with pytest.raises(ValueError, match="zero speed"):
        C.curvature([[0.0, 0, 0]], [[1.0, 0, 0]])
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3\)"):
        C.speed([1.0, 2.0])
    with pytest.raises(ValueError, match="r < R"):
        C.torus_knot(2, 3, 1.0, 1.5)
    with pytest.raises(ValueError, match="positive"):
        C.helix(-1.0)
    with pytest.raises(ValueError, match="order"):
        C.helix().derivative(0.0, 4)


# --- finite differences -----------------------------------------------------------


def fd_errors(curve, n, order=4):
    t, p = curve.sample(n)
    fd = C.finite_difference_derivatives(p, t, closed=curve.closed, order=order)
    return [np.abs(a - b).max() for a, b in zip(fd, curve.derivatives(t)[1:], strict=True)]


@pytest.mark.parametrize(
    "curve", [C.helix(1.0, 0.4), C.torus_knot(2, 3), C.viviani(), C.sine_wave(0.8, 2.0)], ids=lambda c: c.name
)
def test_finite_differences_match_analytic_and_are_fourth_order(curve):
    e1 = np.array(fd_errors(curve, 200))
    e2 = np.array(fd_errors(curve, 400))
    scale = np.array([np.abs(d).max() for d in curve.derivatives(curve.parameters(50))[1:]])
    assert (e2 / scale < [1e-6, 1e-5, 1e-3]).all(), e2 / scale
    # Order of accuracy: halving h divides the error by >= 2^4 (x' and x'' converge faster
    # in the interior; the third derivative is exactly 4th order).
    ratio = e1 / e2
    assert (ratio > 12.0).all(), ratio
    assert 12.0 < ratio[2] < 20.0


def test_finite_differences_open_curve_ends_are_accurate():
    h = C.helix(1.0, 0.4)
    t, p = h.sample(300)
    d1, d2, d3 = C.finite_difference_derivatives(p, t)
    _, a1, a2, a3 = h.derivatives(t)
    for d, a, tol in ((d1, a1, 1e-7), (d2, a2, 1e-5), (d3, a3, 2e-3)):
        assert np.abs(d[:3] - a[:3]).max() < tol and np.abs(d[-3:] - a[-3:]).max() < tol


def test_finite_differences_exact_for_cubic_and_nonuniform_grids():
    c = C.cubic(1.5)
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(-1, 1, 40))
    t[0], t[-1] = -1.0, 1.0
    fd = C.finite_difference_derivatives(c(t), t)
    for d, a in zip(fd, c.derivatives(t)[1:], strict=True):
        np.testing.assert_allclose(d, a, atol=1e-7)  # a cubic is differentiated exactly (up to rounding)


def test_finite_differences_closed_nonuniform_needs_period():
    v = C.viviani()
    t = np.sort(np.random.default_rng(0).uniform(0, 4 * np.pi, 300))
    with pytest.raises(ValueError, match="explicit period"):
        C.finite_difference_derivatives(v(t), t, closed=True)
    d1, _, _ = C.finite_difference_derivatives(v(t), t, closed=True, period=4 * np.pi)
    np.testing.assert_allclose(d1, v.derivative(t, 1), atol=1e-4)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"points": np.zeros((10, 2)), "t": np.arange(10.0)}, r"shape \(n, 3\)"),
        ({"points": np.zeros((10, 3)), "t": np.arange(9.0)}, r"shape \(10,\)"),
        ({"points": np.zeros((10, 3)), "t": np.r_[0.0, 0.0, np.arange(2.0, 10.0)]}, "strictly increasing"),
        ({"points": np.zeros((5, 3)), "t": np.arange(5.0)}, "at least 7 samples"),
    ],
)
def test_finite_differences_validate(kwargs, match):
    with pytest.raises(ValueError, match=match):
        C.finite_difference_derivatives(**kwargs)
