"""Animated figures: the registry's t, the frames as cache entries, the video keyed on the frames."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from pipeline.cache import Manifest
from pipeline.executor import Builder, animation_seed, frame_paths, video_path
from pipeline.figures import FigureSpec, figure
from pipeline.presets import get_preset
from pipeline.stage import Stage
from tests.support import small_stage

TINY_ANIM = get_preset("anim_ci").override(width=64, height=36, spp=4)


def anim_spec(tmp_path, name, func, frames=5, steps=1, fps=10):
    src = tmp_path / f"{name}.py"
    if not src.exists():
        src.write_text(f"# scene {name}\n")
    return FigureSpec(f"part9/{name}", name.title(), steps, func, "tests", str(src), 0, frames, fps)


def test_figure_validates_frames_and_t_signature():
    with pytest.raises(ValueError, match="frames must be 0"):
        figure("part9/a1", "t", frames=1)
    with pytest.raises(ValueError, match="fps must be"):
        figure("part9/a2", "t", frames=4, fps=0)
    with pytest.raises(TypeError, match="keyword-only t"):
        figure("part9/a3", "t", frames=4)(lambda step=None, t=None: None)  # t positional: refused


def test_frame_t_and_reduced_frame_sets(tmp_path):
    s = anim_spec(tmp_path, "ts", lambda step=None, *, t=None: small_stage(), frames=120)
    assert s.frame_t(0) == 0.0 and s.frame_t(119) == 1.0 and s.frame_t(17) == pytest.approx(17 / 119)
    with pytest.raises(ValueError, match="frames 0..119"):
        s.frame_t(120)
    eight = s.frame_indices(8)
    assert len(eight) == 8 and eight[0] == 0 and eight[-1] == 119
    assert np.all(np.diff(eight) >= 16) and np.all(np.diff(eight) <= 18)  # evenly spread
    assert s.frame_indices(None) == list(range(120)) and s.frame_indices(0) == []
    assert anim_spec(tmp_path, "few", s.func, frames=3).frame_indices(8) == [0, 1, 2]
    assert get_preset("ci").max_frames == 0 and get_preset("anim_ci").max_frames == 8
    assert get_preset("draft").max_frames is None


def test_stills_and_frames_come_from_one_function(tmp_path):
    seen = []

    def f(step=None, *, t=None):
        seen.append((step, t))
        return small_stage(x=0.0 if t is None else t)

    s = anim_spec(tmp_path, "both", f, frames=3, steps=2)
    assert isinstance(s.stage(1), Stage) and isinstance(s.frame_stage(2), Stage)
    assert seen == [(1, None), (None, 1.0)]


def _read_video(path: Path) -> list[np.ndarray]:
    import imageio_ffmpeg

    gen = imageio_ffmpeg.read_frames(str(path))
    meta = next(gen)
    w, h = meta["size"]
    return [np.frombuffer(b, np.uint8).reshape(h, w, 3) for b in gen]


def test_frames_are_cache_entries_and_the_video_follows_them(tmp_path):
    out = tmp_path / "figures"
    calls = []

    def moving(step=None, *, t=None):
        calls.append(t)
        return small_stage(x=0.8 * (t or 0.0))

    s = anim_spec(tmp_path, "move", moving, frames=5)
    report = Builder(TINY_ANIM, root=out).build([s])
    assert [(o.kind, o.status) for o in report.outcomes] == [("frame", "rendered")] * 5 + [("video", "encoded")]
    manifest = Manifest(out / TINY_ANIM.key / "manifest.json")
    for k in range(5):
        e = manifest.entries[Manifest.frame_id(s.id, k)]
        assert e["seed"] == animation_seed(s.id) and e["t"] == pytest.approx(k / 4)
        assert frame_paths(TINY_ANIM.key, s.id, k, out)["png"].name == f"frame{k:03d}.png"
    mp4 = video_path(TINY_ANIM.key, s.id, out)
    decoded = _read_video(mp4)
    assert len(decoded) == 5 and decoded[0].shape == (36, 64, 3)
    # the video's frames are the PNGs (up to H.264 at crf 20)
    from PIL import Image

    png = np.asarray(Image.open(frame_paths(TINY_ANIM.key, s.id, 3, out)["png"]).convert("RGB"), float)
    assert np.abs(decoded[3].astype(float) - png).mean() < 6.0
    assert np.abs(decoded[0].astype(float) - png).mean() > np.abs(decoded[3].astype(float) - png).mean()

    # No-op rebuild: nothing rendered, nothing encoded, the scene not called.
    n, mtime = len(calls), mp4.stat().st_mtime_ns
    again = Builder(TINY_ANIM, root=out).build([s])
    assert {o.status for o in again.outcomes} == {"cached"} and len(calls) == n
    assert mp4.stat().st_mtime_ns == mtime

    # An edit that changes only the last frame's scene re-renders that frame alone, then re-encodes.
    def edited(step=None, *, t=None):
        return small_stage(x=0.8 * (t or 0.0), colour="B" if t == 1.0 else "T")

    Path(s.source_file).write_text("# scene move, edited\n")
    s2 = dataclasses.replace(s, func=edited)
    third = Builder(TINY_ANIM, root=out).build([s2])
    assert [(o.kind, o.step, o.status) for o in third.outcomes] == (
        [("frame", k, "cached") for k in range(4)] + [("frame", 4, "rendered"), ("video", 0, "encoded")])
    assert len(_read_video(mp4)) == 5


def test_frame_range_renders_part_and_holds_the_video(tmp_path):
    out = tmp_path / "figures"
    s = anim_spec(tmp_path, "part", lambda step=None, *, t=None: small_stage(x=t or 0.0), frames=4)
    first = Builder(TINY_ANIM, root=out, frame_range=(1, 3)).build([s])
    assert [(o.step, o.status) for o in first.outcomes] == [(1, "rendered"), (2, "rendered")]  # no video yet
    assert not video_path(TINY_ANIM.key, s.id, out).exists()
    rest = Builder(TINY_ANIM, root=out).build([s])
    assert [(o.kind, o.step, o.status) for o in rest.outcomes] == [
        ("frame", 0, "rendered"), ("frame", 1, "cached"), ("frame", 2, "cached"), ("frame", 3, "rendered"),
        ("video", 0, "encoded")]
    assert len(_read_video(video_path(TINY_ANIM.key, s.id, out))) == 4


def test_ci_preset_renders_no_frames_and_anim_ci_no_stills(tmp_path):
    s = anim_spec(tmp_path, "mixed", lambda step=None, *, t=None: small_stage(x=t or 0.0), frames=3, steps=2)
    ci = get_preset("ci").override(width=64, height=36, spp=4)
    assert Builder(ci, root=tmp_path / "a").planned([s]) == 2
    assert Builder(TINY_ANIM, root=tmp_path / "b").planned([s]) == 3


def test_frames_render_at_the_presets_frame_spp_and_quality_and_stills_at_their_own(tmp_path, monkeypatch):
    """Animation frames render at `preset.frame_spp` and go through OIDN at `preset.frame_denoise`
    (8 spp, "high" in the stock presets), stills at `spp` and "high"; both frame settings are in the
    frames' cache keys, so changing one re-renders the frames only."""
    from pipeline.render import image as image_mod
    from pipeline.render import render as render_mod

    seen, spps = [], []
    real, real_stage = render_mod.denoise, image_mod.render_stage

    def spy(color, albedo=None, normal=None, quality="high"):
        seen.append(quality)
        return real(color, albedo, normal, quality=quality)

    def spy_stage(stage, preset, **kw):
        spps.append(preset.spp)
        return real_stage(stage, preset, **kw)

    monkeypatch.setattr(render_mod, "denoise", spy)
    monkeypatch.setattr(image_mod, "render_stage", spy_stage)
    stock = [get_preset(name) for name in ("anim_ci", "draft", "final")]
    assert {(p.spp, p.frame_spp, p.frame_denoise) for p in stock} == {(16, 8, "high")}
    s = anim_spec(tmp_path, "dn", lambda step=None, *, t=None: small_stage(x=t or 0.0), frames=2, steps=1)
    out = tmp_path / "figures"
    tiny = dataclasses.replace(TINY_ANIM, frame_spp=1, frame_denoise="fast")
    Builder(tiny, root=out).build([s])
    assert seen == ["fast", "fast"] and spps == [1, 1]
    seen.clear(), spps.clear()
    still = get_preset("draft").override(width=64, height=36, spp=4)
    Builder(dataclasses.replace(still, max_frames=0, frame_spp=1, frame_denoise="fast"),
            root=tmp_path / "stills").build([s])
    assert seen == ["high"] and spps == [4]
    for changed in (dict(frame_denoise="high"), dict(frame_spp=4)):
        seen.clear(), spps.clear()
        tiny = dataclasses.replace(tiny, **changed)
        again = Builder(tiny, root=out).build([s])
        assert [(o.kind, o.status) for o in again.outcomes] == [("frame", "rendered")] * 2 + [("video", "encoded")]
        assert seen == [tiny.frame_denoise] * 2 and spps == [tiny.frame_spp] * 2



def test_a_figures_sample_budget_renders_its_stills_not_its_frames(tmp_path, monkeypatch):
    """A figure with samples={preset: n} renders its stills at n spp at that preset and its frames at the
    preset's frame_spp; the budget is in the stills' keys."""
    from pipeline.render import image as image_mod

    spps, real_stage = [], image_mod.render_stage

    def spy_stage(stage, preset, **kw):
        spps.append(preset.spp)
        return real_stage(stage, preset, **kw)

    monkeypatch.setattr(image_mod, "render_stage", spy_stage)
    tiny = dataclasses.replace(get_preset("anim_ci").override(width=64, height=36), stills=True, spp=2, frame_spp=1)
    s = dataclasses.replace(anim_spec(tmp_path, "budget", lambda step=None, *, t=None: small_stage(x=t or 0.0),
                                      frames=2, steps=1), samples=((tiny.name, 4),))
    Builder(tiny, root=tmp_path / "out").build([s])
    assert sorted(spps) == [1, 1, 4]  # two frames at frame_spp, the still at the figure's 4, not the preset's 2
    spps.clear()
    Builder(tiny, root=tmp_path / "out").build([dataclasses.replace(s, samples=())])
    assert spps == [2]  # without the budget the still's key changes and it renders at the preset's 2
    spps.clear()
    Builder(tiny.override(spp=8), root=tmp_path / "out").build([s])
    assert spps == [8, 8, 8]  # an --spp override sets everything


def test_preset_refuses_an_unknown_frame_denoise_quality():
    with pytest.raises(ValueError, match="frame_denoise must be one of high, balanced, fast, got 'best'"):
        dataclasses.replace(get_preset("draft"), frame_denoise="best")
    from pipeline.render import render_stage

    with pytest.raises(ValueError, match="denoise_quality must be one of"):
        render_stage(small_stage(), get_preset("ci"), denoise_quality="low")


def test_motion_frame_gives_every_frame_and_still_one_studio_box():
    from pipeline.figures import motion_frame
    from pipeline.stage import steady_studio_bounds

    def stage_at(t):
        return small_stage(x=2.0 * t)

    box = steady_studio_bounds(stage_at)
    frames = [motion_frame(stage_at, (0.25,), t=t) for t in (0.0, 0.5, 1.0)] + [motion_frame(stage_at, (0.25,), 0)]
    for st in frames:
        np.testing.assert_allclose(st.studio_bounds[0], box[0])
        np.testing.assert_allclose(st.studio_bounds[1], box[1])
    # the still is the frame at its t
    assert np.allclose(frames[-1].bounds()[0], stage_at(0.25).bounds()[0])
    with pytest.raises(ValueError, match="exactly one of step and t"):
        motion_frame(stage_at, (0.25,))
    with pytest.raises(ValueError, match=r"step must be in 0..0"):
        motion_frame(stage_at, (0.25,), 1)
