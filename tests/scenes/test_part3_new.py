"""New Part III figures: the geometry each scene draws agrees with the mathematics it claims."""

import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pipeline.algebra import quaternion as quat
from pipeline.algebra import surface_optimization as so
from pipeline.figures import discover
from scenes.part3 import surface_optimization as fig_so

REG = discover()


def arrows_named(stage, name):
    return [s for s in stage.objects if s.name == name]


def arrow_ends(shape):
    """(base, tip) of an arrow read from its mesh: the apex and the centre of the flat base (the
    vertices at the two extremes along the principal axis)."""
    v = np.asarray(shape.mesh.vertices)
    c = v.mean(axis=0)
    _, _, vt = np.linalg.svd(v - c)
    t = (v - c) @ vt[0]
    lo, hi = v[t < t.min() + 1e-9].mean(axis=0), v[t > t.max() - 1e-9].mean(axis=0)
    return (lo, hi) if np.ptp(v[t < t.min() + 1e-9], axis=0).max() > 0 else (hi, lo)


@pytest.mark.parametrize("step", [0, 1])
def test_surface_optimization_draws_the_frames_of_its_framing_on_the_cap(step):
    stage = REG.figures["part3/surface_optimization"].stage(step)
    o = fig_so.solved()
    M = fig_so.display_rotation()
    # the display turn is a rotation taking the cap's centre to the facing direction
    assert np.allclose(M.T @ M, np.eye(3), atol=1e-12) and np.linalg.det(M) == pytest.approx(1.0)
    assert np.allclose(M @ fig_so.CENTRE, fig_so.FACING / np.linalg.norm(fig_so.FACING), atol=1e-12)
    q = o.patch.q_ref if step == 0 else o.q
    e1 = arrows_named(stage, "e1")
    sub = list(range(0, fig_so.GRID, fig_so.EVERY))
    assert len(e1) == len(sub) ** 2
    pts = fig_so.cap_points()
    # oracle for the frames: scipy's rotation of the quaternion (scalar-last there)
    r = Rotation.from_quat(q.reshape(-1, 4)[:, [1, 2, 3, 0]]).as_matrix().reshape(q.shape[:2] + (3, 3))
    k = 0
    for i in sub:
        for j in sub:
            base, tip = arrow_ends(e1[k])
            k += 1
            d = (tip - base) / np.linalg.norm(tip - base)
            assert np.allclose(d, M @ r[i, j][:, 0], atol=1e-6)
            # drawn on the cap, tangent to it: e1 is perpendicular to the displayed normal
            n = (pts[i, j] - fig_so.CAP_AT) / fig_so.CAP_SCALE
            assert abs(d @ n) < 1e-6 and np.linalg.norm(base - pts[i, j]) < 0.02
    assert np.allclose(np.linalg.norm(pts - fig_so.CAP_AT, axis=-1), fig_so.CAP_SCALE)
    # the map drawn in the ball is the vector part of q
    m = [s for s in stage.objects if s.name == "map"][0]
    assert np.allclose(np.asarray(m.mesh.vertices), (fig_so.BALL_AT + fig_so.BALL * q[..., 1:]).reshape(-1, 3))
    if step == 0:
        assert np.abs(q[..., 3]).max() < 1e-15  # the reference map is flat: q3 = 0
    else:
        assert np.abs(q[..., 3]).max() > 0.2  # the optimum leaves that plane


def test_surface_optimization_captions_state_the_computed_energies():
    o = fig_so.solved()
    c0 = REG.figures["part3/surface_optimization"].stage(0).caption
    c1 = REG.figures["part3/surface_optimization"].stage(1).caption
    assert f"{o.reference_energy:.3f}" in c0
    assert f"{o.energy:.3f}" in c1 and f"{o.reference_energy:.3f}" in c1
    # independently recomputed: the cotangent energy of the drawn quaternions, and its optimum by
    # a different optimizer (L-BFGS-B from a random start) on the same discrete energy
    assert so.dirichlet_energy(o.q, o.patch.points) == pytest.approx(o.energy, rel=1e-12)
    from scipy.optimize import minimize

    rng = np.random.default_rng(0)

    def f(x):
        E, g = so.energy_and_gradient(x, o.patch.q_ref, o.patch.points)
        return E, g

    res = minimize(f, rng.normal(scale=0.3, size=o.theta.size), jac=True, method="L-BFGS-B",
                   options={"maxiter": 5000, "gtol": 1e-9, "ftol": 1e-14})
    assert res.fun == pytest.approx(o.energy, rel=1e-7)
    twist = float(re.search(r"twist range (\d+)°", c1).group(1))
    assert twist == pytest.approx(np.degrees(np.ptp(o.theta)), abs=0.5)


# --- part3/three_framings ----------------------------------------------------------------------

from scenes.part3 import three_framings as fig_tf  # noqa: E402


def test_three_framings_are_the_framings_they_claim():
    f, flip = fig_tf.framings()
    t = fig_tf.T_SAMPLES
    x = fig_tf.CURVE
    d1, d2 = x.derivative(t, 1), x.derivative(t, 2)
    # oracles from the curve's derivatives: T = x'/|x'|, Frenet B along x' × x''
    T = d1 / np.linalg.norm(d1, axis=1, keepdims=True)
    B = np.cross(d1, d2)
    B /= np.linalg.norm(B, axis=1, keepdims=True)
    for name in fig_tf.NAMES:
        R = Rotation.from_quat(f[name].q[:, [1, 2, 3, 0]]).as_matrix()
        assert np.allclose(R[:, :, 0], T, atol=1e-8), name
    Rf = Rotation.from_quat(f["frenet"].q[:, [1, 2, 3, 0]]).as_matrix()
    assert np.allclose(Rf[:, :, 2], B, atol=1e-8)
    # the geodesic reference is the smallest turn from ẑ to T, after the fixed x̂ -> ẑ turn
    Rg = Rotation.from_quat(f["geodesic"].q[:, [1, 2, 3, 0]]).as_matrix()
    Rmin = Rg @ Rotation.from_quat([-0.5, -0.5, -0.5, 0.5]).as_matrix().T  # undo q_fix = (1, -1, -1, -1)/2
    axis = np.cross([0, 0, 1.0], T)
    assert np.allclose(Rmin @ [0, 0, 1.0], T, atol=1e-9)
    assert np.allclose(np.einsum("nij,nj->ni", Rmin, axis / np.linalg.norm(axis, axis=1, keepdims=True)),
                       axis / np.linalg.norm(axis, axis=1, keepdims=True), atol=1e-9)  # turned about ẑ × T
    # parallel transport: N does not turn about T (N' ∥ T), by finite differences along the samples
    N = Rotation.from_quat(f["parallel"].q[:, [1, 2, 3, 0]]).as_matrix()[:, :, 1]
    dN = np.gradient(N, t, axis=0)
    Bp = np.cross(T, N)
    assert np.abs(np.sum(dN * Bp, axis=1))[2:-2].max() < 1e-3
    # the quaternion curves are continuous except Frenet's, which jumps at the inflection only
    for name in ("geodesic", "parallel"):
        assert np.min(np.sum(f[name].q[1:] * f[name].q[:-1], axis=1)) > 0.99
    dots = np.sum(f["frenet"].q[1:] * f["frenet"].q[:-1], axis=1)
    assert np.argmin(np.abs(dots)) == flip and abs(dots[flip]) < 0.05 and np.delete(np.abs(dots), flip).min() > 0.99


def test_three_framings_ball_curves_are_the_framings_after_one_fixed_turn():
    f, flip = fig_tf.framings()
    c = fig_tf.TURN
    assert np.isclose(np.linalg.norm(c), 1.0, atol=1e-15)
    Rc = Rotation.from_quat(c[[1, 2, 3, 0]]).as_matrix()
    stage = REG.figures["part3/three_framings"].stage(0)
    for name in fig_tf.NAMES:
        drawn = fig_tf.turned(f[name].q)
        # oracle: R(c q) = R(c) R(q), by scipy
        R = Rotation.from_quat(f[name].q[:, [1, 2, 3, 0]]).as_matrix()
        assert np.allclose(Rotation.from_quat(drawn[:, [1, 2, 3, 0]]).as_matrix(), Rc @ R, atol=1e-9), name
        # inside the ball, not along its boundary (the docstring's |q⃗| <= 0.93)
        assert np.linalg.norm(drawn[:, 1:], axis=1).max() <= 0.93, name
        # the drawn tubes run through those points (a tube's vertices lie within its radius of its axis)
        pts = fig_tf.BALL_AT + fig_tf.BALL * drawn[:, 1:]
        tubes = [s for s in stage.objects if s.material == name and s.name == "curve_tube"]
        v = np.concatenate([np.asarray(s.mesh.vertices) for s in tubes])
        d = np.linalg.norm(v[:, None, :] - pts[None, :, :], axis=2).min(axis=1)
        assert len(tubes) == 2 and d.max() < 0.036 * 1.5, name
    # the flip stays a right factor i: c (a i) = (c a) i
    a, b, ai = fig_tf.jump()
    i = np.array([0.0, 1.0, 0.0, 0.0])
    assert np.allclose(quat.multiply(fig_tf.turned(a), i), fig_tf.turned(ai), atol=1e-12)


def test_the_frenet_flip_drawn_is_right_multiplication_by_i():
    a, b, ai = fig_tf.jump()
    # q(after) = ± q(before) i, to the sampling step (t = ∓0.005); the frames: T kept, N and B reversed
    assert np.linalg.norm(b - ai) < 1e-3
    Ra, Rb = (Rotation.from_quat(q[[1, 2, 3, 0]]).as_matrix() for q in (a, b))
    assert np.allclose(Ra.T @ Rb, np.diag([1.0, -1.0, -1.0]), atol=2e-3)
    stage = REG.figures["part3/three_framings"].stage(0)
    assert any("q \\to q\\,i" in lab.text for lab in stage.labels)
