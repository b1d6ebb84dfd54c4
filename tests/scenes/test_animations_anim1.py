"""Animations of issue 17 built by helper anim1: the belt trick in motion, the Hopf fibration filling in,
the Gauss map's ring sliding.  The drawn geometry is read back from the stage's meshes and checked at
several t against independent mathematics (scipy rotations, finite differences, closed forms, the Gauss
linking integral)."""

import importlib

import numpy as np
import pytest
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from pipeline.figures import discover

REG = discover()


def module(fig_id):
    return importlib.import_module("scenes." + fig_id.replace("/", "."))


def named(stage, name):
    return [s for s in stage.objects if s.name == name]


def beads(shape, per=42):
    """Centres of a bead_path's beads (icospheres of `per` vertices, in order)."""
    return np.asarray(shape.mesh.vertices).reshape(-1, per, 3).mean(axis=1)


def rotation_matrices(q):
    """R(q) for scalar-first unit quaternions (n, 4), by scipy (scalar-last)."""
    q = np.asarray(q, float)
    return Rotation.from_quat(np.c_[q[:, 1:], q[:, :1]]).as_matrix()


# --- part1/belt_trick_motion ---------------------------------------------------------------------

BT_ID = "part1/belt_trick_motion"
BT = module(BT_ID)
BT_TIMES = [0.1, 0.3, 0.45, 0.6, 0.77, 0.9, 1.0]


@pytest.fixture(scope="module")
def belt_stages():
    f = REG.figures[BT_ID].load()
    return {t: f(t=t) for t in [0.0, *BT_TIMES]}


def _drawn_q(centre, north, south, radius):
    """The unit quaternion a bead stands for: vector part from its place in its ball, q0 from |q| = 1."""
    in_north = np.linalg.norm(centre - north, axis=1) < np.linalg.norm(centre - south, axis=1)
    x = (centre - np.where(in_north[:, None], north, south)) / radius
    q0 = np.sqrt(np.clip(1 - np.sum(x * x, axis=1), 0, 1))
    return np.c_[np.where(in_north, q0, -q0), x]


@pytest.mark.parametrize("t", BT_TIMES)
def test_belt_motion_width_is_perpendicular_to_the_drawn_tangent(belt_stages, t):
    """W from the drawn ribbon mesh (the long direction of its cross-section at a sample), T from the
    drawn centreline by central differences: |W·T| < 1e-3 along both belts."""
    st = belt_stages[t]
    _, s = BT.phase(t)
    for k, shape in zip((1, 2), named(st, "belt"), strict=True):
        b = BT.belt_at(s, k)
        centre = BT.ORIGINS[k] + b.points
        v = np.asarray(shape.mesh.vertices)
        h = BT.belts.LENGTH / (len(centre) - 1)
        worst = 0.0
        for i in range(5, len(centre) - 5, 10):
            tan = centre[i + 1] - centre[i - 1]
            tan /= np.linalg.norm(tan)
            rel = v - centre[i]
            section = rel[(np.abs(rel @ tan) < h / 3) & (np.linalg.norm(rel, axis=1) < BT.still.WIDTH)]
            assert len(section) >= 4
            w = np.linalg.svd(section - section.mean(axis=0))[2][0]
            worst = max(worst, abs(w @ tan))
        assert worst < 1e-3, (k, worst)


def test_belt_motion_plates_are_identical_in_every_frame(belt_stages):
    first = named(belt_stages[0.0], "plate")
    assert len(first) == 4
    for t in BT_TIMES:
        for a, b in zip(first, named(belt_stages[t], "plate"), strict=True):
            np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)
        _, s = BT.phase(t)
        for k in (1, 2):  # the belt leaves and enters its plates in the plates' own frame
            bk = BT.belt_at(s, k)
            np.testing.assert_allclose(bk.points[[0, -1]], [[0, 0, 0], [BT.belts.SPAN, 0, 0]], atol=1e-9)
            np.testing.assert_allclose(bk.frames[[0, -1]], [np.eye(3)] * 2, atol=1e-8)


@pytest.mark.parametrize("t", BT_TIMES)
def test_belt_motion_ribbon_keeps_clear_of_itself(t):
    """Surface points across the ribbon's width and thickness: parts of the belt more than 3 widths
    apart along it stay more than a thickness apart in space."""
    _, s = BT.phase(t)
    b = BT.belt_at(s, 2)
    N, B = b.frames[:, :, 1], b.frames[:, :, 2]
    surf = np.concatenate([b.points + a * N + c * B for a in np.linspace(-BT.still.WIDTH / 2, BT.still.WIDTH / 2, 5)
                           for c in (-BT.still.THICKNESS / 2, BT.still.THICKNESS / 2)])
    idx = np.tile(np.arange(len(b.points)), 10)
    h = BT.belts.LENGTH / (len(b.points) - 1)
    pairs = cKDTree(surf).query_pairs(2 * BT.still.WIDTH, output_type="ndarray")
    far = np.abs(idx[pairs[:, 0]] - idx[pairs[:, 1]]) * h > 3 * BT.still.WIDTH
    gap = np.min(np.linalg.norm(surf[pairs[far, 0]] - surf[pairs[far, 1]], axis=1), initial=np.inf)
    assert gap > BT.still.THICKNESS


@pytest.mark.parametrize("t", BT_TIMES)
def test_belt_motion_drawn_frames_are_the_path_shown(belt_stages, t):
    """Read q back from each drawn bead (its place in its ball gives the vector part, the ball the sign
    of q0); scipy's R(q) must be the drawn ribbon's frame at that sample: T along the drawn centreline,
    N along the drawn width.  Beads past the bead on the belt wait under the current marker."""
    st = belt_stages[t]
    u, s = BT.phase(t)
    paths, ends = named(st, "frame path"), named(st, "path end")
    for k, path, end, rib in zip((1, 2), paths, ends, named(st, "belt"), strict=True):
        b = BT.belt_at(s, k)
        north, south = BT.balls(k)
        c = beads(path)
        assert len(c) == len(b.q)
        q = _drawn_q(c, north, south, BT.BALL_RADIUS)
        passed = b.u <= u
        # the end marker is the current frame's bead; the beads ahead sit on it
        np.testing.assert_allclose(c[~passed], np.repeat(end.mesh.vertices.mean(0)[None], (~passed).sum(), 0),
                                   atol=1e-9)
        r = rotation_matrices(q[passed])
        centre = BT.ORIGINS[k] + b.points[passed]
        i = np.arange(1, len(centre) - 1)[::7]
        tan = centre[i + 1] - centre[i - 1]
        tan /= np.linalg.norm(tan, axis=1)[:, None]
        assert np.min(np.sum(tan * r[i, :, 0], axis=1)) > 1 - 1e-4  # T of the drawn q along the drawn belt
        v = np.asarray(rib.mesh.vertices)
        tree = cKDTree(v)
        for j in i[::4]:  # the width edges of the drawn ribbon are centre ± WIDTH/2 N of the drawn q
            for side in (-1, 1):
                d, _ = tree.query(centre[j] + side * BT.still.WIDTH / 2 * r[j, :, 1])
                assert d < BT.still.THICKNESS / 2 + 1e-6


def test_belt_motion_four_pi_loop_shrinks_and_two_pi_path_stays_from_one_to_minus_one(belt_stages):
    """The 2π path runs from q = 1 to q = −1 in every frame; the 4π loop, through −1 at the start of
    the motion, ends as a stretch of one diameter of the northern ball (the flat belt's frames are turns
    about ŷ only: its sag), out from 1 and back: a loop that retracts to the point 1."""
    for t in BT_TIMES[1:]:
        st = belt_stages[t]
        for k, path in zip((1, 2), named(st, "frame path"), strict=True):
            north, south = BT.balls(k)
            q = _drawn_q(beads(path), north, south, BT.BALL_RADIUS)
            np.testing.assert_allclose(q[0], [1, 0, 0, 0], atol=1e-9)
            np.testing.assert_allclose(q[-1], [1, 0, 0, 0] if k == 2 else [-1, 0, 0, 0], atol=1e-6)
    f = REG.figures[BT_ID].load()
    q_start = _drawn_q(beads(named(f(t=BT.INTRO), "frame path")[1]), *BT.balls(2), BT.BALL_RADIUS)
    q_end = _drawn_q(beads(named(belt_stages[1.0], "frame path")[1]), *BT.balls(2), BT.BALL_RADIUS)
    assert q_start[:, 0].min() < -0.99  # s = 0: the 4π loop passes (nearly) through −1
    assert q_end[:, 0].min() > 0.5  # s = 1: in the northern ball, every frame within 120° of the plates'
    np.testing.assert_allclose(q_end[:, [1, 3]], 0.0, atol=1e-9)  # on the ŷ diameter: out and back


def test_belt_motion_moves_evenly():
    """Max per-frame displacement of the moving thing ≤ 3× its mean: the bead on the belt during the
    intro, the belt's centreline during the motion."""
    ts = np.linspace(0, 1, BT.FRAMES)
    intro = [t for t in ts if t <= BT.INTRO]
    bead = np.array([BT._point(BT.belt_at(0.0, 2), BT.phase(t)[0]) for t in intro])
    d = np.linalg.norm(np.diff(bead, axis=0), axis=1)
    assert d.max() <= 3 * d.mean()
    motion = [t for t in ts if t >= BT.INTRO][::3]
    pts = np.array([BT.belts.belt(BT.phase(t)[1], 2, 241).points for t in motion])
    d = np.linalg.norm(np.diff(pts, axis=0), axis=2).max(axis=1)
    assert d.max() <= 3 * d.mean(), (d.max(), d.mean())


# --- part2/hopf_fibration_motion ---------------------------------------------------------------

HF_ID = "part2/hopf_fibration_motion"
HF = module(HF_ID)
HF_TIMES = [0.0, 0.2, 0.45, 0.71, 1.0]


def _ring_centres(shape, sides=24):
    """Centre line of a closed curve_tube: the mean of each ring of `sides` vertices (no caps)."""
    v = np.asarray(shape.mesh.vertices)
    assert len(v) % sides == 0
    return v.reshape(-1, sides, 3).mean(axis=1)


def _inverse_stereographic(x):
    """x = q_vec / (1 + q0) -> q on S³ (closed form): q0 = (1 - |x|²)/(1 + |x|²), q_vec = 2x/(1 + |x|²)."""
    r2 = np.sum(x * x, axis=-1, keepdims=True)
    return np.concatenate([(1 - r2) / (1 + r2), 2 * x / (1 + r2)], axis=-1)


def _gauss_linking(a, b):
    """(1/4π) ∮∮ (r_a − r_b)·(dr_a × dr_b)/|r_a − r_b|³ by the midpoint rule on two closed polylines."""
    ma, da = 0.5 * (a + np.roll(a, -1, 0)), np.roll(a, -1, 0) - a
    mb, db = 0.5 * (b + np.roll(b, -1, 0)), np.roll(b, -1, 0) - b
    r = ma[:, None] - mb[None]
    num = np.einsum("ijk,ijk->ij", r, np.cross(da[:, None], db[None]))
    return float(np.sum(num / np.linalg.norm(r, axis=2) ** 3) / (4 * np.pi))


@pytest.fixture(scope="module")
def hopf_stages():
    f = REG.figures[HF_ID].load()
    return {t: f(t=t) for t in HF_TIMES}


@pytest.mark.parametrize("t", HF_TIMES)
def test_hopf_motion_each_drawn_fibre_is_the_fibre_over_its_base_point(hopf_stages, t):
    """Undo the display turn and the stereographic projection (closed form) on each drawn fibre's centre
    line: every point is a frame whose T = R(q) x̂ (scipy) is the base point the fibre's marker shows,
    and the points go once round the great circle (spin angles about T spread over all of [0, 4π)).
    Fibres not reached yet hide inside the opaque base sphere."""
    st = hopf_stages[t]
    fibres = named(st, "fibre") + named(st, "moving fibre")
    bases = named(st, "base") + named(st, "moving base")
    shown = np.r_[HF.appeared(t), True]
    assert len(fibres) == len(bases) == len(shown) == len(HF.fibre_bases()[0]) + 1
    for fib, base, on in zip(fibres, bases, shown, strict=True):
        if not on:
            v = np.asarray(fib.mesh.vertices)
            assert np.linalg.norm(v - HF.BASE_AT, axis=1).max() < 0.1 * HF.BASE_R
            continue
        p_drawn = (base.mesh.vertices.mean(0) - HF.BASE_AT) / (1.01 * HF.BASE_R) @ HF.M  # undo the turn
        q = _inverse_stereographic(_ring_centres(fib) @ HF.M)
        np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
        tangent = rotation_matrices(q)[:, :, 0]
        np.testing.assert_allclose(tangent, np.repeat(p_drawn[None], len(q), 0), atol=1e-6)
        # q̄_0 q = (cos a/2, sin a/2 x̂): the fibre is q_0 spun about its own T by a; the spins go once round
        w0, v0 = q[0, 0], q[0, 1:]
        r0 = q @ q[0]
        rv = w0 * q[:, 1:] - q[:, :1] * v0 - np.cross(v0, q[:, 1:])
        np.testing.assert_allclose(rv[:, 1:], 0.0, atol=1e-6)
        a = np.sort(np.mod(2 * np.arctan2(rv[:, 0], r0), 4 * np.pi))
        assert np.max(np.diff(np.r_[a, a[0] + 4 * np.pi])) < 4 * np.pi / 50


def test_hopf_motion_fibres_over_distinct_points_link_once(hopf_stages):
    """Every pair of drawn fibres (the last frame: all of them and the moving one) has Gauss linking
    number ±1, one sign for all."""
    st = hopf_stages[1.0]
    curves = [_ring_centres(s) for s in named(st, "fibre") + named(st, "moving fibre")]
    rng = np.random.default_rng(17)
    pairs = [(i, j) for i in range(len(curves)) for j in range(i + 1, len(curves))]
    picks = [pairs[k] for k in rng.choice(len(pairs), 40, replace=False)]
    lk = np.array([_gauss_linking(curves[i], curves[j]) for i, j in picks])
    np.testing.assert_allclose(np.abs(lk), 1.0, atol=0.02)
    assert len(set(np.sign(lk))) == 1


def test_hopf_motion_base_point_moves_evenly_and_fibres_appear_as_it_passes():
    ts = np.linspace(0, 1, HF.FRAMES)
    p = np.array([HF.base_point(t) for t in ts])
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), 1.0, atol=1e-12)
    d = np.linalg.norm(np.diff(p, axis=0), axis=1)
    assert d.max() <= 3 * d.mean()
    count = np.array([HF.appeared(t).sum() for t in ts])
    assert count[0] == 0 and count[-1] == len(HF.fibre_bases()[0]) and np.all(np.diff(count) >= 0)
    # a fibre appears in the frame where p is nearest its base point (within one frame's travel)
    pts = HF.fibre_bases()[0]
    for k, b in enumerate(pts):
        first = int(np.argmax([HF.appeared(t)[k] for t in ts]))
        assert np.linalg.norm(p[first] - b) <= d.max() + 1e-9


# --- part3/gauss_map_rings_motion --------------------------------------------------------------

GM_ID = "part3/gauss_map_rings_motion"
GM = module(GM_ID)
GM_TIMES = [0.0, 0.1, 0.35, 0.5, 0.62, 0.9, 1.0]


def _helix_tangent(s):
    """T(s) of the drawn helix in closed form: the still's helix (a cos s, a sin s, b s) (a = 0.6, b = 0.28)
    differentiated by hand, unit, and laid on its side by the still's fixed rotation TURN."""
    a, b = 0.6, 0.28
    d = np.array([-a * np.sin(s), a * np.cos(s), b]) / np.hypot(a, b)
    return GM.still.TURN @ d


def test_gauss_helix_closed_form_matches_the_curve():
    """The hand-written tangent above is the curve's (finite differences of the drawn points)."""
    pts = GM.curve_points()
    h = GM.S[1] - GM.S[0]
    fd = (pts[2:] - pts[:-2]) / (2 * h)
    want = np.array([_helix_tangent(s) for s in GM.S[1:-1]])
    np.testing.assert_allclose(fd / np.linalg.norm(fd, axis=1)[:, None], want, atol=1e-4)


@pytest.mark.parametrize("t", GM_TIMES)
def test_gauss_motion_ring_is_every_frame_with_the_tangent_and_passes_through_the_frame(t):
    """Every quaternion of the drawn ring has R(q) x̂ (scipy) equal to the drawn frame's T to 1e-12, and to
    the closed-form tangent T(s) to 1e-10 (the frames are integrated); the drawn ring is those quaternions
    in the ball; it passes through the drawn frame's quaternion (read back from the triad's arms by scipy)
    and the marker q(s) lies on it."""
    st = REG.figures[GM_ID].load()(t=t)
    i = GM.sample_of(t)
    s = GM.S[i]
    ring = GM.ring_at(t)
    np.testing.assert_allclose(np.linalg.norm(ring, axis=1), 1.0, atol=1e-14)
    ring_t = rotation_matrices(ring)[:, :, 0]
    frame_t = GM.gauss_map().frames[i][:, 0]  # the drawn frame's T
    np.testing.assert_allclose(ring_t, np.repeat(frame_t[None], len(ring), 0), atol=1e-12, rtol=0)
    # and that T is the curve's: the frames are integrated (an ODE), so to its accuracy, not to rounding
    np.testing.assert_allclose(ring_t, np.repeat(_helix_tangent(s)[None], len(ring), 0), atol=1e-10, rtol=0)
    (drawn_ring,) = named(st, "ring")
    centres = beads(drawn_ring)
    np.testing.assert_allclose(centres, GM.BALL_AT + GM.BALL * ring[:, 1:], atol=1e-12)
    # the ring spins the frame once round: spin angles about T spread over [0, 4π) (q and −q both)
    assert np.min(ring @ ring[0]) < -0.999 and np.max(ring[1:] @ ring[0]) > 0.999
    # the drawn frame: the triad's arms as columns -> its quaternion (up to sign) is on the ring
    arms = [s_ for s_ in st.objects if s_.role == "axis"]  # the triad's T, N, B arms, in order
    assert len(arms) == 3
    origin = GM.curve_points()[i]
    cols = []
    for a in arms[:3]:
        start, tip = np.asarray(a.anchor[0]), np.asarray(a.anchor[1])
        np.testing.assert_allclose(start, origin, atol=1e-12)
        cols.append((tip - start) / np.linalg.norm(tip - start))
    m = np.column_stack(cols)
    np.testing.assert_allclose(m[:, 0], _helix_tangent(s), atol=1e-9)  # the drawn frame's T is T(s)
    qf = Rotation.from_matrix(m).as_quat()
    qf = np.r_[qf[3], qf[:3]]
    assert np.min(np.linalg.norm(ring - qf, axis=1)) < 1e-9 or np.min(np.linalg.norm(ring + qf, axis=1)) < 1e-9
    np.testing.assert_allclose(marker_centre(st, "current"), centres[0], atol=1e-9)


def marker_centre(stage, name):
    (s,) = named(stage, name)
    return np.asarray(s.mesh.vertices).mean(axis=0)


def test_gauss_motion_point_moves_evenly():
    ts = np.linspace(0, 1, GM.FRAMES)
    idx = [GM.sample_of(t) for t in ts]
    assert idx[0] == 0 and idx[-1] == len(GM.S) - 1 and len(set(np.diff(idx))) == 1
    p = GM.curve_points()[idx]
    d = np.linalg.norm(np.diff(p, axis=0), axis=1)
    assert d.max() <= 3 * d.mean()


# --- shared: pipeline.geometry.motion.bead_path, and the belt's bead parking in its plate ------------


def test_bead_path_is_one_sphere_per_centre():
    from pipeline.geometry.motion import bead_path

    rng = np.random.default_rng(3)
    c = rng.normal(size=(7, 3))
    col = rng.uniform(size=(7, 3))
    s = bead_path(c, 0.2, colours=col)
    v = np.asarray(s.mesh.vertices).reshape(7, -1, 3)
    np.testing.assert_allclose(np.linalg.norm(v - c[:, None], axis=2), 0.2, atol=1e-12)
    np.testing.assert_allclose(s.normals.reshape(v.shape), (v - c[:, None]) / 0.2, atol=1e-12)
    np.testing.assert_array_equal(s.colours.reshape(v.shape), np.repeat(col[:, None], v.shape[1], 1))
    import trimesh

    # seven closed, outward-wound icospheres: the signed volume is seven times one's
    assert s.mesh.volume == pytest.approx(7 * trimesh.creation.icosphere(subdivisions=1, radius=0.2).volume, rel=1e-9)
    for bad in (np.zeros((3, 2)), np.full((2, 3), np.nan)):
        with pytest.raises(ValueError, match="centres"):
            bead_path(bad, 0.1)
    with pytest.raises(ValueError, match="colours"):
        bead_path(c, 0.1, colours=col[:3])


@pytest.mark.parametrize("t", [BT.INTRO, 0.5, 1.0])
def test_belt_motion_bead_waits_inside_the_right_plate(t):
    st = REG.figures[BT_ID].load()(t=t)
    for k, bead in zip((1, 2), named(st, "bead"), strict=True):
        v = np.asarray(bead.mesh.vertices)
        plate = BT.ORIGINS[k] + [BT.belts.SPAN, 0, 0]
        half = np.array([BT.still.PLATE["thickness"], BT.still.PLATE["width"], BT.still.PLATE["height"]]) / 2
        assert np.all(np.abs(v - plate) < half)  # every vertex inside the plate's box
