"""The studio around a stage (pipeline.render.scene.studio_layout) and Stage.studio_bounds."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pipeline.geometry import sphere
from pipeline.render.scene import FLOOR_GAP, studio_layout
from pipeline.stage import Camera, Stage, steady_studio_bounds

CAM = Camera.looking_at(target=(0, 0, 0), azimuth=-60, elevation=20, distance=6.0, fov=35)


def ball(x):
    return Stage([sphere((x, 0.0, 0.0), 0.5, material="T")], camera=CAM)


def test_layout_follows_the_objects_without_a_studio_box():
    a, b = studio_layout(ball(0.0), CAM, 320, 180), studio_layout(ball(1.0), CAM, 320, 180)
    np.testing.assert_allclose(b["centre"] - a["centre"], [1.0, 0.0, 0.0], atol=1e-9)
    assert not np.allclose(a["key"]["position"], b["key"]["position"])
    v, f, albedo = a["floor"]
    # the floor lies FLOOR_GAP scene radii under the lowest point, its albedo in (0, 1]
    np.testing.assert_allclose(v[:, 2], -0.5 - FLOOR_GAP * a["radius"], atol=1e-6)
    assert f.max() < len(v) and np.all((albedo > 0) & (albedo <= 1))


def test_one_studio_box_keeps_the_light_and_floor_still_while_the_subject_moves():
    box = steady_studio_bounds(ball, samples=5, margin=0.1)
    layouts = [studio_layout(replace(ball(t), studio_bounds=box), CAM, 320, 180) for t in (0.0, 0.4, 1.0)]
    for lay in layouts[1:]:
        np.testing.assert_array_equal(lay["key"]["position"], layouts[0]["key"]["position"])
        np.testing.assert_array_equal(lay["floor"][0], layouts[0]["floor"][0])
        np.testing.assert_array_equal(lay["floor"][2], layouts[0]["floor"][2])


def test_steady_box_holds_every_sampled_frame_with_its_margin():
    lo, hi = steady_studio_bounds(ball, samples=3, margin=0.0)
    np.testing.assert_allclose(lo, [-0.5, -0.5, -0.5], atol=1e-6)
    np.testing.assert_allclose(hi, [1.5, 0.5, 0.5], atol=1e-6)
    lo2, hi2 = steady_studio_bounds(ball, samples=3, margin=0.1)
    pad = 0.1 * np.linalg.norm(hi - lo)
    np.testing.assert_allclose(lo2, lo - pad)
    np.testing.assert_allclose(hi2, hi + pad)


@pytest.mark.parametrize("bad, msg", [
    (((0, 0, 0),), "shape"),
    (((1, 0, 0), (0, 0, 0)), "lo <= hi"),
    (((0, 0, np.nan), (1, 1, 1)), "finite"),
])
def test_bad_studio_box_is_refused_naming_it(bad, msg):
    with pytest.raises(ValueError, match="studio_bounds") as err:
        replace(ball(0.0), studio_bounds=bad)
    assert msg in str(err.value)


def test_steady_box_arguments_are_checked():
    with pytest.raises(ValueError, match="samples"):
        steady_studio_bounds(ball, samples=1)
    with pytest.raises(ValueError, match="margin"):
        steady_studio_bounds(ball, margin=-0.1)


@pytest.mark.parametrize("seed", range(4))
def test_camera_fit_from_the_hull_is_the_fit_from_every_point(seed):
    """A big fit set is kept as its hull's vertices (Camera.looking_at): the placed camera is the same,
    to the last bit, as when fitted to every point."""
    from pipeline.stage import HULL_ABOVE, _hull_points

    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(3 * HULL_ABOVE, 3)) * rng.uniform(0.2, 3.0, 3) + rng.normal(size=3)
    kept = _hull_points(pts)
    assert len(kept) < len(pts) // 10
    for az, el in ((-60, 20), (10, 70), (135, -15)):
        cam = Camera.looking_at(target=(0, 0, 0), azimuth=az, elevation=el)
        assert cam.fitted(kept, 16 / 9) == cam.fitted(pts, 16 / 9)
    framed = Camera.looking_at(target=(0, 0, 0), frame=pts)
    assert len(framed.frame) == len(kept)


def test_small_or_flat_fit_sets_are_kept_whole():
    from pipeline.stage import HULL_ABOVE, _hull_points

    small = np.random.default_rng(1).normal(size=(HULL_ABOVE, 3))
    assert _hull_points(small) is small
    flat = np.column_stack([np.random.default_rng(2).normal(size=(HULL_ABOVE + 10, 2)), np.zeros(HULL_ABOVE + 10)])
    assert len(_hull_points(flat)) == len(flat)


def test_sky_reached_by_bsdf_sampling_only_is_unbiased_and_less_noisy(pr):
    """ENV_SAMPLING_WEIGHT = 0: the constant sky gets no light samples, only BSDF samples.  Same mean
    image as with the sky light-sampled (weight 1) to Monte Carlo noise, block by block, and lower
    per-pixel variance (0.87x here, where the helix fills the picture; 0.54x on
    part3/frame_evolution_motion at 480x270, which is mostly floor)."""
    import mitsuba as mi
    from render_helpers import tube_scene

    from pipeline.presets import get_preset
    from pipeline.render import scene as scene_mod

    stage = tube_scene()
    preset = get_preset("ci").override(width=64, height=36)
    assert scene_mod.ENV_SAMPLING_WEIGHT == 0.0
    assert scene_mod.studio_dict(stage, stage.placed_camera(16 / 9), preset)["environment"]["sampling_weight"] == 0.0
    integrator = mi.load_dict(scene_mod.path_integrator(preset, stage))
    images = {}
    for weight in (0.0, 1.0):
        scene_mod.ENV_SAMPLING_WEIGHT = weight
        try:
            scene, _ = scene_mod.build_scene(stage, preset, {})
        finally:
            scene_mod.ENV_SAMPLING_WEIGHT = 0.0
        images[weight] = np.stack([np.array(mi.render(scene, integrator=integrator, seed=s, spp=16))[..., :3]
                                   for s in range(16)])
    blocks = lambda x: x.reshape(4, 9, 4, 16, 3).mean(axis=(1, 3))  # noqa: E731
    np.testing.assert_allclose(blocks(images[0.0].mean(0)), blocks(images[1.0].mean(0)), rtol=0.01, atol=0.005)
    var0, var1 = (images[w].mean(-1).var(0, ddof=1).mean() for w in (0.0, 1.0))
    assert var0 < 0.95 * var1


def test_floor_arrays_are_shared_read_only_between_equal_studios():
    """floor_arrays remembers its result by its arguments (an animation's frames share one studio box):
    the same arrays for equal arguments, read-only so no caller can change another's floor, and a new
    floor for a new box."""
    from pipeline.render.scene import _floor_arrays, floor_arrays, key_light

    c, r = np.array([0.1, 0.2, 0.0]), 1.5
    key = key_light(CAM, c, r)
    first, again = floor_arrays(c, r, -1.0, key), floor_arrays(c.copy(), r, -1.0, dict(key))
    assert all(a is b for a, b in zip(first, again, strict=True))
    for a, fresh in zip(first, _floor_arrays(c, r, -1.0, key), strict=True):
        np.testing.assert_array_equal(a, fresh)
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 0
    other = floor_arrays(c, 2.0 * r, -1.0, key_light(CAM, c, 2.0 * r))
    assert other[0] is not first[0] and other[0].max() > first[0].max()


def test_the_key_light_lights_the_set_but_does_not_hide_the_sky(pr):
    """The soft box is an area light with a null BSDF: a ray that meets it, from the front or from behind,
    passes (null transmission 1) instead of stopping on a grey board.  As a board its back hid up to 4%
    of the sky from the floor near it, the open floor's main noise (README, Where the samples go).  Its
    emission is still collected when a path passes it (tests/render/test_integrator.py)."""
    import drjit as dr
    import mitsuba as mi
    from render_helpers import tube_scene

    from pipeline.presets import get_preset
    from pipeline.render.scene import build_scene, studio_layout

    stage = tube_scene()
    preset = get_preset("ci").override(width=64, height=36)
    scene, camera = build_scene(stage, preset, {})
    key = studio_layout(stage, camera, preset.width, preset.height)["key"]
    lights = [s for s in scene.shapes() if s.is_emitter()]
    assert len(lights) == 1
    p, t = np.asarray(key["position"], float), np.asarray(key["target"], float)
    for origin in (t, p + (p - t)):  # from the subject (front) and from behind the box
        d = (p - origin) / np.linalg.norm(p - origin)
        si = scene.ray_intersect(mi.Ray3f(mi.Point3f(*map(float, origin)), mi.Vector3f(*map(float, d))))
        assert bool(dr.all(si.is_valid() & si.shape.is_emitter())), origin  # the ray meets the box
        assert float(dr.mean(si.bsdf().eval_null_transmission(si))[0]) == 1.0  # and passes it
