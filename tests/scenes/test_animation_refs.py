"""CI for the animations: every animation rendered at anim_ci (320x180, 8 frames) and diffed frame by frame
against tests/reference/<id>/frameNNN.png with the stills' rule; its MP4 decodes to the frames it declares."""

import numpy as np
import pytest

from pipeline.cli import ANIM_PRESET, animation_frame_diff, frame_reference
from pipeline.executor import build_figures, frame_paths, video_path
from pipeline.figures import discover
from pipeline.presets import get_preset

REG = discover()
ANIMATIONS = [REG.figures[k] for k in sorted(REG.figures) if REG.figures[k].frames]
PRESET = get_preset(ANIM_PRESET)


@pytest.fixture(scope="module")
def built():
    report = build_figures(ANIMATIONS, PRESET, progress="plain")
    assert report is not None and report.ok, report and report.failed_figures
    return report


def test_anim_ci_renders_at_most_eight_frames_of_each():
    for spec in ANIMATIONS:
        frames = spec.frame_indices(PRESET.max_frames)
        assert 2 <= len(frames) <= 8 and frames[0] == 0 and frames[-1] == spec.frames - 1


@pytest.mark.parametrize("spec", ANIMATIONS, ids=[s.id for s in ANIMATIONS])
def test_frames_match_their_references(built, spec):
    for k in spec.frame_indices(PRESET.max_frames):
        assert frame_reference(spec.id, k).is_file(), f"no reference for {spec.id} frame {k}: run update-refs"
    assert animation_frame_diff([spec], built.variant) == []


@pytest.mark.parametrize("spec", ANIMATIONS, ids=[s.id for s in ANIMATIONS])
def test_the_video_decodes_with_the_declared_frames(built, spec):
    import imageio_ffmpeg
    from PIL import Image

    frames = spec.frame_indices(PRESET.max_frames)
    gen = imageio_ffmpeg.read_frames(str(video_path(PRESET.key, spec.id)))
    meta = next(gen)
    w, h = meta["size"]
    assert (w, h) == (PRESET.width, PRESET.height) and meta["fps"] == pytest.approx(spec.fps)
    decoded = [np.frombuffer(b, np.uint8).reshape(h, w, 3).astype(float) for b in gen]
    assert len(decoded) == len(frames)
    # each decoded frame is its own PNG (up to H.264), and closer to it than to a neighbour that differs
    # (two_reflections_motion goes out and back: its frames k and N-1-k are the same picture)
    pngs = [np.asarray(Image.open(frame_paths(PRESET.key, spec.id, k)["png"]).convert("RGB"), float)
            for k in frames]
    for i, d in enumerate(decoded):
        own = np.abs(d - pngs[i]).mean()
        # H.264 at crf 20: 1.1-2.4/255 on most frames; anim_ci's 8 frames are far apart in t, so an inter
        # frame can carry a big change (hopf_fibration_motion's fibres appear: 4.1/255 on its last frame)
        assert own < 6.0
        if i + 1 < len(pngs) and np.abs(pngs[i] - pngs[i + 1]).mean() > 2 * own:
            assert own < np.abs(d - pngs[i + 1]).mean()
