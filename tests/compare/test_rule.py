"""The image-diff rule, proven with planted changes (each must fail) and a re-seeded render (must pass)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pipeline.compare.rule import RULE, TIGHT, Rule, compare_images, rule_for
from pipeline.executor import seed_of
from pipeline.figures import discover
from pipeline.geometry.shape import Shape
from pipeline.palette import Material, material
from pipeline.presets import get_preset
from pipeline.render import render_image
from pipeline.stage import Stage

CI = get_preset("ci")
REG = discover()
SEED_OFFSET = 104729


def render(fig_id, stage, step=0, seed_offset=0):
    spec = REG.figures[fig_id]
    rgb, _, _ = render_image(stage, CI, seed_of(fig_id, step) + seed_offset, spec.image_title(step))
    return rgb


@pytest.fixture(scope="module")
def euler():
    stage = REG.figures["part1/euler_axis"].stage(1)
    return stage, render("part1/euler_axis", stage, step=1)


@pytest.fixture(scope="module")
def frames2d():
    stage = REG.figures["part1/frames_2d"].stage(1)
    return stage, render("part1/frames_2d", stage, step=1)


def test_another_seed_passes(euler, frames2d):
    for fig_id, step, (stage, ref) in (("part1/euler_axis", 1, euler), ("part1/frames_2d", 1, frames2d)):
        new = render(fig_id, stage, step=step, seed_offset=SEED_OFFSET)
        assert not np.array_equal(new, ref)  # the noise really differs
        cmp = compare_images(ref, new)
        assert cmp.passed, (fig_id, cmp.metrics, cmp.reasons)


def test_same_seed_is_identical(euler):
    stage, ref = euler
    assert np.array_equal(render("part1/euler_axis", stage, step=1), ref)


def test_palette_colour_change_fails(euler):
    stage, ref = euler
    t = material("T")
    recoloured = [Shape(s.mesh, Material(t.kind, (0.7, 0.25, 0.02), t.roughness, t.opacity), s.normals, s.colours)
                  if s.material == "T" else s for s in stage.objects]
    cmp = compare_images(ref, render("part1/euler_axis", replace(stage, objects=recoloured), step=1))
    assert not cmp.passed, cmp.metrics


def test_camera_turned_two_degrees_fails(euler):
    stage, ref = euler
    cam = stage.camera
    az = np.radians(2.0)
    rot = np.array([[np.cos(az), -np.sin(az), 0], [np.sin(az), np.cos(az), 0], [0, 0, 1]])
    turned = replace(cam, direction=tuple(rot @ np.asarray(cam.direction)))
    cmp = compare_images(ref, render("part1/euler_axis", replace(stage, camera=turned), step=1))
    assert not cmp.passed, cmp.metrics


def test_one_object_removed_fails(euler):
    stage, ref = euler
    # the smallest object in the figure: the angle arc
    smallest = min(range(len(stage.objects)), key=lambda i: stage.objects[i].mesh.area)
    fewer = [s for i, s in enumerate(stage.objects) if i != smallest]
    cmp = compare_images(ref, render("part1/euler_axis", Stage(fewer, stage.labels, stage.camera, stage.caption),
                                     step=1))
    assert not cmp.passed, cmp.metrics


def knot_stage(radius):
    """A torus-knot tube with its parallel-transport stripe, as the curve-framing figures draw it."""
    from pipeline.algebra import curves, frames
    from pipeline.geometry import frame_tube
    from pipeline.stage import Camera

    pts = curves.torus_knot(p=2, q=3, R=1.0, r=0.4).sample(400)[1]
    framing = frames.parallel_transport_framing(pts, closed=True)
    tube = frame_tube(pts, framing.frames, radius=radius, closed=True, material="parallel", stripe="T")
    return Stage(tube, camera=Camera.looking_at(azimuth=-60, elevation=35), caption="a (2,3) torus knot")


def test_tube_ten_percent_thicker_fails():
    ref = render("part1/frames_2d", knot_stage(0.12))
    assert compare_images(ref, render("part1/frames_2d", knot_stage(0.12), seed_offset=SEED_OFFSET)).passed
    cmp = compare_images(ref, render("part1/frames_2d", knot_stage(0.132)))
    assert not cmp.passed, cmp.metrics


def test_rule_reasons_name_the_metric():
    rule = Rule(flip_mean=0.01, flip_p999=0.1, pixel_tol=10, share=0.001)
    reasons = rule.check({"flip_mean": 0.02, "flip_p999": 0.05, "share": 0.01, "max_abs": 40})
    assert len(reasons) == 2 and "mean FLIP" in reasons[0] and "pixels differ" in reasons[1]
    assert RULE.check({"flip_mean": 0.0, "flip_p999": 0.0, "share": 0.0, "max_abs": 0}) == []


def test_size_mismatch_is_a_clear_error():
    with pytest.raises(ValueError, match="image sizes differ: reference 4x2, new 2x4"):
        compare_images(np.zeros((2, 4, 3), np.uint8), np.zeros((4, 2, 3), np.uint8))


# --- the tight rule (same variant as the references) ---------------------------------------------

def test_same_seed_rerender_passes_the_tight_rule(euler):
    stage, ref = euler
    cmp = compare_images(ref, render("part1/euler_axis", stage, step=1), TIGHT)
    assert cmp.passed and cmp.metrics["max_abs"] == 0


def test_key_light_ten_degrees_lower_fails_the_tight_rule(euler, monkeypatch):
    import pipeline.render.scene as scene

    stage, ref = euler
    monkeypatch.setattr(scene, "KEY_ELEVATION", scene.KEY_ELEVATION - 10.0)
    lower = render("part1/euler_axis", stage, step=1)
    assert compare_images(ref, lower).passed  # why the tight tier exists: the loose rule lets this through
    cmp = compare_images(ref, lower, TIGHT)
    assert not cmp.passed and cmp.metrics["flip_mean"] > 10 * TIGHT.flip_mean, cmp.metrics


def test_tangent_red_eight_percent_darker_fails_the_tight_rule(euler):
    stage, ref = euler
    t = material("T")
    darker = [Shape(s.mesh, Material(t.kind, tuple(0.92 * c for c in t.colour), t.roughness, t.opacity), s.normals,
                    s.colours) if s.material == "T" else s for s in stage.objects]
    new = render("part1/euler_axis", replace(stage, objects=darker), step=1)
    assert compare_images(ref, new).passed  # the loose rule misses it
    cmp = compare_images(ref, new, TIGHT)
    assert not cmp.passed, cmp.metrics


def test_rule_for_picks_the_tier_and_warns():
    assert rule_for("llvm_ad_rgb", "llvm_ad_rgb") == (TIGHT, None)
    rule, warning = rule_for("scalar_rgb", "llvm_ad_rgb")
    assert rule == RULE and "scalar_rgb" in warning and "llvm_ad_rgb" in warning
    assert rule_for("llvm_ad_rgb", None)[0] == RULE


def test_flip_linear_is_the_rule_metric_on_srgb_and_refuses_other_sizes():
    """flip_linear scores linear renders as the slide shows them: the sRGB curve, then FLIP (LDR)."""
    from pipeline.compare import flip_linear
    from pipeline.compare.rule import metrics
    from pipeline.palette import linear_to_srgb

    rng = np.random.default_rng(3)
    ref = rng.uniform(0.2, 0.8, (60, 90, 3)).astype(np.float32)
    noisy = np.clip(ref + rng.normal(0, 0.05, ref.shape), 0, None).astype(np.float32)
    assert flip_linear(ref, ref) == 0.0
    f = flip_linear(ref, noisy)
    assert 0.01 < f < 0.5
    assert flip_linear(ref, np.clip(ref + rng.normal(0, 0.01, ref.shape), 0, None)) < f  # less noise, less error
    to8 = lambda x: np.round(np.asarray(linear_to_srgb(np.clip(x, 0, 1))) * 255).astype(np.uint8)  # noqa: E731
    m, _ = metrics(to8(ref), to8(noisy), pixel_tol=24)
    assert abs(m["flip_mean"] - f) < 0.003  # the same metric, up to 8-bit rounding
    over = ref * 3  # values above 1 clip to white, as on a slide
    assert flip_linear(np.ones_like(ref), over) == pytest.approx(flip_linear(np.ones_like(ref), np.clip(over, 0, 1)))
    with pytest.raises(ValueError, match="image sizes differ: reference 90x60, test 45x60"):
        flip_linear(ref, ref[:, :45])
