"""The figure registry: ids, steps, selection, discovery."""

from __future__ import annotations

import pytest

from pipeline.figures import Registry, UnknownFigure, figure
from tests.support import small_stage, spec

def test_figure_rejects_bad_ids_and_steps():
    with pytest.raises(ValueError, match="must look like 'part1/name'"):
        figure("Part1/Euler", "t")
    with pytest.raises(ValueError, match="steps must be a positive integer"):
        figure("part1/x", "t", steps=0)
    with pytest.raises(TypeError, match="must take the step"):
        figure("part9/no_step_arg", "t", steps=3)(lambda: None)



def test_figure_samples_budget_is_checked_and_applies_to_its_preset_only():
    """@figure(samples=...) names presets and counts the sampler keeps; still_preset applies it to the named
    preset only, keeps the preset's key (the budget is in the figure's source, so in its cache key), and an
    --spp override wins."""
    import dataclasses

    from pipeline.figures import REGISTRY
    from pipeline.presets import get_preset

    with pytest.raises(ValueError, match="samples names an unknown preset 'fast'; known: ci, anim_ci, draft, final"):
        figure("part9/s1", "t", samples={"fast": 64})
    with pytest.raises(ValueError, match=r"samples\['draft'\]: .*spp must be a count .* got 32"):
        figure("part9/s2", "t", samples={"draft": 32})
    with pytest.raises(TypeError, match="samples must be a dict"):
        figure("part9/s3", "t", samples=64)
    figure("part9/s4", "t", samples={"draft": 64, "final": 4})(small_stage)
    s = REGISTRY.figures.pop("part9/s4")
    assert s.samples == (("draft", 64), ("final", 4))
    draft, final, ci = get_preset("draft"), get_preset("final"), get_preset("ci")
    assert s.still_preset(draft).spp == 64 and s.still_preset(draft).key == draft.key
    assert s.still_preset(draft) == dataclasses.replace(draft, spp=64)  # nothing else changes (frame_spp: 8)
    assert s.still_preset(final).spp == 4 and s.still_preset(ci) is ci
    assert s.still_preset(draft.override(spp=4)).spp == 4  # the user's --spp wins
    # ... also when it is the preset's own count (it once was dropped as "no change" and the budget won)
    assert s.still_preset(draft.override(spp=16)).spp == 16 and draft.override(spp=16).key == "draft+spp=16"
    assert dataclasses.replace(s, samples=()).still_preset(draft) is draft

def test_select_globs_and_close_matches(tmp_path):
    reg = Registry()
    for n in ("euler_axis", "frames_2d", "half_angle"):
        reg.add(spec(tmp_path, n, small_stage))
    assert [s.id for s in reg.select(["part9/*a*"])] == ["part9/euler_axis", "part9/frames_2d", "part9/half_angle"]
    with pytest.raises(UnknownFigure, match="did you mean: part9/euler_axis"):
        reg.select(["part9/euler_axes"])


def test_stage_must_be_returned(tmp_path):
    s = spec(tmp_path, "bad_return", lambda: 42)
    with pytest.raises(TypeError, match="must return a Stage, got int"):
        s.stage(0)
    with pytest.raises(ValueError, match="has steps 0..0"):
        spec(tmp_path, "one", small_stage).stage(1)


def test_discover_finds_the_scene_modules():
    from pipeline.figures import discover

    reg = discover()
    assert not reg.import_errors, reg.import_errors
    assert {"part1/frames_2d", "part1/euler_axis"} <= set(reg.figures)


