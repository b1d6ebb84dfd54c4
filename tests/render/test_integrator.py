"""The `seethrough` integrator (pipeline/render/integrator.py) against closed forms and `volpath`."""

from __future__ import annotations

import numpy as np
import pytest
from render_helpers import shell_scene

from pipeline.presets import get_preset


def _furnace(mi, nested: dict, opacity: float):
    """A see-through sphere (mask around `nested`) in a constant environment of radiance 1."""
    return mi.load_dict({
        "type": "scene",
        "env": {"type": "constant", "radiance": {"type": "rgb", "value": 1.0}},
        "sensor": {"type": "perspective", "fov": 40,
                   "to_world": mi.ScalarTransform4f().look_at(origin=[0, -4, 0], target=[0, 0, 0], up=[0, 0, 1]),
                   "film": {"type": "hdrfilm", "width": 32, "height": 32, "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": 64}},
        "ball": {"type": "sphere", "radius": 1.0,
                 "bsdf": {"type": "mask", "opacity": opacity, "bsdf": {"type": "twosided", "bsdf": nested}}},
    })


def _render(mi, scene, integrator: dict, spp: int, seed: int = 0) -> np.ndarray:
    from pipeline.render.integrator import register

    register()
    return np.array(mi.render(scene, integrator=mi.load_dict(integrator), spp=spp, seed=seed))[..., :3]


@pytest.mark.parametrize("opacity", [0.0, 0.3, 1.0])
def test_white_furnace_is_one_through_see_through_walls(pr, opacity):
    """A white (albedo 1) see-through sphere in a white environment neither adds nor loses light: every
    pixel's expected value is 1.  A double-counted light sample (the first version weighted it by
    1/opacity twice) gives 1.21 at opacity 0.3."""
    import mitsuba as mi

    scene = _furnace(mi, {"type": "diffuse", "reflectance": {"type": "rgb", "value": 1.0}}, opacity)
    img = _render(mi, scene, {"type": "seethrough", "max_depth": 64}, spp=256)
    centre = img[10:22, 10:22].mean()
    assert centre == pytest.approx(1.0, abs=0.01)


def test_glossy_shell_matches_volpath(pr):
    """The shells' BSDF (mask around a two-sided principled): the same pixels as `volpath`, which
    handles the masks' null transmission in its own way, to Monte Carlo noise."""
    import mitsuba as mi

    nested = {"type": "principled", "base_color": {"type": "rgb", "value": 0.5}, "roughness": 0.3,
              "metallic": 0.0, "specular": 1.0, "spec_tint": 0.0}
    scene = _furnace(mi, nested, 0.3)
    ours = _render(mi, scene, {"type": "seethrough", "max_depth": 64}, spp=512, seed=1)
    ref = _render(mi, scene, {"type": "volpath", "max_depth": 64}, spp=512, seed=2)
    assert ours[10:22, 10:22].mean() == pytest.approx(ref[10:22, 10:22].mean(), abs=0.01)
    assert ours[10:22, 10:22].mean() < 0.9  # the absorbing shell darkens: the test can tell


def test_project_shell_scene_matches_volpath_in_the_studio(pr):
    """A project stage with a shell, in the studio (key light, floor, environment): `seethrough`, which
    scene.py picks for it, gives volpath's image to noise, region by region."""
    import mitsuba as mi

    from pipeline.render.scene import build_scene, path_integrator

    stage = shell_scene()
    preset = get_preset("ci").override(width=64, height=36)
    assert path_integrator(preset, stage)["type"] == "seethrough"
    scene, _ = build_scene(stage, preset, {})
    ours = _render(mi, scene, path_integrator(preset, stage), spp=1024, seed=3)
    ref = _render(mi, scene, {"type": "volpath", "max_depth": preset.max_depth}, spp=1024, seed=4)
    # 4 x 4 blocks of 16 x 9 pixels: each block's mean within 2% (noise at 1024 spp is ~0.5%)
    blocks = lambda x: x.reshape(4, 9, 4, 16, 3).mean(axis=(1, 3))  # noqa: E731
    np.testing.assert_allclose(blocks(ours), blocks(ref), rtol=0.02, atol=0.01)


def test_path_is_used_without_masks_and_seethrough_refuses_hidden_emitters(pr):
    import mitsuba as mi
    from render_helpers import tube_scene

    from pipeline.render.integrator import register
    from pipeline.render.scene import path_integrator

    assert path_integrator(get_preset("ci"), tube_scene())["type"] == "path"
    register()
    with pytest.raises(Exception, match="hide_emitters is not supported"):
        mi.load_dict({"type": "seethrough", "hide_emitters": True})


@pytest.mark.parametrize("opacity", [0.0, 0.3])
def test_sky_probes_keep_the_white_furnace_at_one(pr, opacity):
    """`sky_probes` re-weights the sky seen from the first surface (1/(k+1) each): the furnace stays at 1.
    Counting the path's own sky sample in full as well would give 1 + k/(k+1)·(share of sky) > 1."""
    import mitsuba as mi

    scene = _furnace(mi, {"type": "diffuse", "reflectance": {"type": "rgb", "value": 1.0}}, opacity)
    img = _render(mi, scene, {"type": "seethrough", "max_depth": 64, "sky_probes": 2}, spp=256)
    assert img[10:22, 10:22].mean() == pytest.approx(1.0, abs=0.01)


def _studio(mi, stage, preset):
    from pipeline.render.scene import build_scene

    scene, _ = build_scene(stage, preset, {})
    return scene


def test_sky_probes_and_no_walls_keep_the_studio_image_and_cut_the_floors_noise(pr):
    """An opaque stage in the studio: `walls=False` with or without sky probes gives `path`'s image to noise,
    block by block, and two probes cut the per-pixel noise of the floor around the objects."""
    import mitsuba as mi
    from render_helpers import tube_scene

    preset = get_preset("ci").override(width=64, height=36)
    scene = _studio(mi, tube_scene(), preset)
    blocks = lambda x: x.reshape(4, 9, 4, 16, 3).mean(axis=(1, 3))  # noqa: E731
    ref = _render(mi, scene, {"type": "path", "max_depth": preset.max_depth, "hide_emitters": False}, 1024, seed=5)
    for extra in ({"walls": False}, {"walls": False, "sky_probes": 2}):
        img = _render(mi, scene, {"type": "seethrough", "max_depth": preset.max_depth, **extra}, 1024, seed=6)
        np.testing.assert_allclose(blocks(img), blocks(ref), rtol=0.02, atol=0.01, err_msg=str(extra))

    def noise(extra):
        d = {"type": "seethrough", "max_depth": preset.max_depth, "walls": False, **extra}
        a, b = (_render(mi, scene, d, 16, seed=s) for s in (7, 8))
        return float(np.mean((a - b) ** 2))

    plain, probed = noise({}), noise({"sky_probes": 2})
    assert probed < 0.8 * plain, (plain, probed)


def test_sky_probes_through_shells_match_volpath(pr):
    """Probe rays pass the shells' walls with their null transmission: the shell stage's image is volpath's."""
    import mitsuba as mi

    preset = get_preset("ci").override(width=64, height=36)
    scene = _studio(mi, shell_scene(), preset)
    ours = _render(mi, scene, {"type": "seethrough", "max_depth": preset.max_depth, "sky_probes": 2}, 1024, seed=3)
    ref = _render(mi, scene, {"type": "volpath", "max_depth": preset.max_depth}, 1024, seed=4)
    blocks = lambda x: x.reshape(4, 9, 4, 16, 3).mean(axis=(1, 3))  # noqa: E731
    np.testing.assert_allclose(blocks(ours), blocks(ref), rtol=0.02, atol=0.01)


def test_seethrough_refuses_negative_sky_probes(pr):
    import mitsuba as mi

    from pipeline.render.integrator import register

    register()
    with pytest.raises(Exception, match="sky_probes"):
        mi.load_dict({"type": "seethrough", "sky_probes": -1})


@pytest.mark.parametrize("sky_probes", [0, 2])
def test_the_wall_loop_draws_the_samples_one_iteration_a_wall_would(pr, sky_probes):
    """`seethrough` passes walls in a loop of their own (`pass_loop`, the default) that draws the sample
    dimensions a full iteration per wall draws: the shell stage's pixels are bit for bit those of one
    iteration a wall.  A pass that drew one dimension fewer (or skipped the probes') shifts every later
    sample of the path and changes the image."""
    import mitsuba as mi

    preset = get_preset("ci").override(width=64, height=36)
    scene = _studio(mi, shell_scene(), preset)
    base = {"type": "seethrough", "max_depth": preset.max_depth, "sky_probes": sky_probes}
    looped = _render(mi, scene, base, 16, seed=9)
    per_wall = _render(mi, scene, {**base, "pass_loop": False}, 16, seed=9)
    assert np.array_equal(looped, per_wall)
    assert looped.std() > 0.01  # a real image, not a blank


def test_a_light_rays_pass_through_is_still_seen_by_bsdf_samples(pr):
    """The studio's key is an area light with a null BSDF, so it does not hide the sky (scene.py).  Paths
    pass it like a wall, and the pass must still collect its emission: a mirror (delta BSDF, no light
    sample possible) shows such a light only through that.  `seethrough` gives volpath's image; without
    the emission at a pass the mirror is black."""
    import mitsuba as mi

    T = mi.ScalarTransform4f
    scene = mi.load_dict({
        "type": "scene",
        "sensor": {"type": "perspective", "fov": 30,
                   "to_world": T().look_at(origin=[0, -4, 2], target=[0, 0, 0], up=[0, 0, 1]),
                   "film": {"type": "hdrfilm", "width": 32, "height": 32, "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": 16}},
        "mirror": {"type": "rectangle", "to_world": T().scale(3.0), "bsdf": {"type": "conductor"}},
        "light": {"type": "rectangle", "to_world": T().look_at(origin=[0, 4, 2], target=[0, 0, 0], up=[0, 0, 1]),
                  "emitter": {"type": "area", "radiance": {"type": "rgb", "value": 5.0}}, "bsdf": {"type": "null"}},
        "shell": {"type": "sphere", "center": [2.5, 0, 0.5], "radius": 0.3,
                  "bsdf": {"type": "mask", "opacity": 0.5, "bsdf": {"type": "diffuse"}}},
    })
    ours = _render(mi, scene, {"type": "seethrough", "max_depth": 8}, spp=64, seed=1)
    ref = _render(mi, scene, {"type": "volpath", "max_depth": 8}, spp=64, seed=2)
    assert ref.mean() > 0.2  # the light is seen in the mirror
    assert ours.mean() == pytest.approx(ref.mean(), rel=0.03)
