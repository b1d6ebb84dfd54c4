"""part3/ring_tube: the band is the rings of frames with each point's tangent, the framings drawn lie
on it, and the optimal one is the shortest way across it to the prescribed end frame."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from pipeline.algebra import open_framing, optimal
from pipeline.algebra import quaternion as quat
from pipeline.figures import discover
from scenes.part3 import ring_tube as fig

REG = discover()


def matrices(q):
    """R(q) by scipy (scalar-last there): an oracle independent of pipeline.algebra.quaternion."""
    q = np.asarray(q).reshape(-1, 4)
    return Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix()


def exact_tangents():
    """T at the samples from the helix's closed-form derivative (not the polyline's differences)."""
    d1 = fig.HELIX.derivative(fig.HELIX.parameters(fig.SAMPLES), 1)
    return d1 / np.linalg.norm(d1, axis=1, keepdims=True)


def test_every_ring_of_the_band_is_exactly_the_frames_with_that_tangent():
    rings = fig.band()
    o = fig.framing()
    idx = np.unique(np.append(np.arange(0, fig.SAMPLES, fig.EVERY), fig.SAMPLES - 1))
    assert rings.shape == (len(idx), len(fig.PHI), 4)
    T_disc = o.parallel_q  # the polyline's (central-difference) tangents are the frames' first columns
    for k, i in enumerate(idx):
        R = matrices(rings[k])
        T = matrices(T_disc[i])[0][:, 0]
        assert np.abs(R[:, :, 0] - T).max() < 1e-12
        # ... and the ring is the whole circle of such frames: N runs once round T as φ goes 0 -> 2π,
        # its angle from the ring's first N is φ (mod 2π); φ in [2π, 4π) is the other sheet, q -> -q
        N0, B0 = R[0][:, 1], R[0][:, 2]
        ang = np.arctan2(R[:, :, 1] @ B0, R[:, :, 1] @ N0)
        assert np.allclose(np.angle(np.exp(1j * (ang - fig.PHI))), 0.0, atol=1e-12)
        half = len(fig.PHI) // 2
        assert np.allclose(rings[k, half:], -rings[k, :half], atol=1e-12)
    # the polyline's (central-difference) tangents are the helix's own inside (one-sided at the ends):
    # the band is over this curve
    assert np.abs(matrices(T_disc)[1:-1, :, 0] - exact_tangents()[1:-1]).max() < 1e-4
    assert np.abs(matrices(T_disc)[[0, -1], :, 0] - exact_tangents()[[0, -1]]).max() < 1e-2


@pytest.mark.parametrize("step", range(fig.STEPS))
def test_the_framing_drawn_lies_on_the_band(step):
    _, q = fig.shown(step)
    o = fig.framing()
    # each frame has the tangent of its point: the curve meets every ring (one point per ring) ...
    R = matrices(q)
    T = matrices(o.parallel_q)[:, :, 0]
    assert np.abs(R[:, :, 0] - T).max() < 1e-12
    # ... and it is the transport turned about T: q = q_PT (cos φ/2, sin φ/2, 0, 0)
    h = quat.multiply(quat.conjugate(o.parallel_q), q)
    assert np.abs(h[:, 2:]).max() < 1e-12
    # the tube drawn in the ball is the vector part of q
    stage = REG.figures["part3/ring_tube"].stage(step)
    tube = next(s for s in stage.objects if s.name == "framing")
    v = np.asarray(tube.mesh.vertices)
    centre = fig.BALL_AT + fig.BALL * q[:, 1:]
    d = np.linalg.norm(v[:, None, :] - centre[None, :, :], axis=-1).min(axis=1)
    assert d.max() < 0.03 * 1.6  # every vertex of the drawn tube is within its radius (+ facets) of q
    band = next(s for s in stage.objects if s.name == "band")
    assert np.allclose(np.asarray(band.mesh.vertices), (fig.BALL_AT + fig.BALL * fig.band()[..., 1:]).reshape(-1, 3))


def test_parallel_transport_is_transport_from_the_start_frame():
    """The teal curve is parallel transport: it starts at the start frame, no step turns the frame about
    the tangent (the rotation vector of each step, by scipy, is ⊥ the mean tangent to O(h³): double
    reflection), and it follows the transport ODE N' = -(T'·N) T on the helix's exact tangent (scipy
    solve_ivp, started at the second sample: the end tangents are one-sided)."""
    q = fig.framing().parallel_q
    R = matrices(q)
    assert np.allclose(R[0], fig.end_frames()[0], atol=1e-12)
    T = R[:, :, 0]
    step = Rotation.from_matrix(np.einsum("nij,nkj->nik", R[1:], R[:-1])).as_rotvec()
    axis = np.cross(T[:-1], T[1:])
    mid = T[:-1] + T[1:]
    twist = np.abs(np.sum(step * mid, axis=1)) / np.linalg.norm(mid, axis=1)
    assert twist.max() < 1e-6 < np.linalg.norm(step, axis=1).min()
    assert np.allclose(np.linalg.norm(step, axis=1), np.linalg.norm(axis, axis=1), rtol=1e-3)
    t = fig.HELIX.parameters(fig.SAMPLES)[1:-1]

    def rhs(s, n):
        d1, d2 = fig.HELIX.derivative(s, 1), fig.HELIX.derivative(s, 2)
        v = np.linalg.norm(d1)
        T = d1 / v
        dT = (d2 - (d2 @ T) * T) / v  # dT/dt
        return -(dT @ n) * T

    sol = solve_ivp(rhs, (t[0], t[-1]), R[1][:, 1], t_eval=t, rtol=1e-11, atol=1e-12)
    assert np.abs(R[1:-1, :, 1] - sol.y.T).max() < 1e-3


def test_the_optimal_classes_end_at_the_end_frame_and_are_the_shortest_across_the_band():
    o = fig.framing()
    fa, fb = fig.end_frames()
    L_pt = optimal.discrete_s3_length(o.parallel_q)
    # the end frame is not transport's (the point of the figure) ...
    assert np.abs(matrices(o.parallel_q[-1])[0] - fb).max() > 0.5
    lengths = []
    for c in o.classes:
        R = matrices(c.q)
        assert np.allclose(R[0], fa, atol=1e-12) and np.allclose(R[-1], fb, atol=1e-12)
        # class +1 ends at q_b (drawn at end_q for the shorter class), class -1 at -q_b
        assert np.allclose(c.q[-1], c.sign * o.classes[0].sign * fig.end_q(), atol=1e-12)
        L = optimal.discrete_s3_length(c.q)
        lengths.append(L)
        # parallel transport is the shortest curve across the band (its ends free): every class is longer
        assert L_pt < L
        # the closed form 1/2 sqrt(K² + δ²) against the drawn polygon's length
        assert L == pytest.approx(0.5 * np.hypot(o.K_total, c.delta), rel=2e-3)
        # a direct minimiser (scipy, from a different start) finds no shorter framing of this class
        # a direct minimiser (scipy, from the uniform twist) finds no shorter framing of this class
        sub = o.parallel_q[::6]
        phi, L_min, res = open_framing.minimize_open_twist(sub, c.q[::6][-1], phi0=np.linspace(0, c.delta, len(sub)))
        assert L_min >= optimal.discrete_s3_length(c.q[::6]) - 1e-6
        assert L_min == pytest.approx(optimal.discrete_s3_length(c.q[::6]), abs=1e-4)
        # ... and a worse choice of points on the rings (all the twist uniform in the parameter) is longer
        uniform = optimal.twist_quaternions(o.parallel_q, np.linspace(0.0, c.delta, fig.SAMPLES))
        assert optimal.discrete_s3_length(uniform) >= L - 1e-9
    assert lengths[0] < lengths[1]  # shortest first, as the figure's steps 2 and 3 show them
    # the two classes end at antipodes of S³: the same end frame on opposite sheets
    assert np.allclose(o.classes[0].q[-1], -o.classes[1].q[-1], atol=1e-12)


def test_captions_state_the_computed_lengths():
    o = fig.framing()
    caps = [REG.figures["part3/ring_tube"].stage(k).caption for k in range(fig.STEPS)]
    assert f"{o.K_total / 2:.2f}" in caps[0] and f"{np.degrees(o.D):.0f}°" in caps[0]
    for k, c in enumerate(o.classes, 1):
        assert f"{c.length:.2f}" in caps[k]


def test_one_camera_for_all_steps():
    cams = {REG.figures["part3/ring_tube"].stage(k).camera for k in range(fig.STEPS)}
    assert len(cams) == 1
