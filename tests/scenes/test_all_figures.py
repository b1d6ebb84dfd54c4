"""Every registered figure: builds, is finite, keeps its text inside the frame and apart."""

import itertools
import warnings

import numpy as np
import pytest

from pipeline.figures import discover
from pipeline.render.labels import draw_overlay, layout_overlay
from pipeline.stage import Stage

REG = discover()
STEPS = [(fid, k) for fid, spec in sorted(REG.figures.items()) if fid.startswith("part") for k in range(spec.steps)]


def test_every_part_has_figures_and_no_module_failed():
    assert not REG.import_errors, REG.import_errors
    parts = {fid.split("/")[0] for fid, _ in STEPS}
    assert parts == {"part1", "part2", "part3", "part4"}


@pytest.mark.parametrize("fig_id,step", STEPS)
def test_stage_is_finite_and_its_text_is_in_frame_and_apart(fig_id, step):
    stage = REG.figures[fig_id].stage(step)
    assert isinstance(stage, Stage) and stage.objects and stage.labels and stage.caption
    for s in stage.objects:
        assert np.all(np.isfinite(s.mesh.vertices)), s.name
    for w, h in ((320, 180), (960, 540), (1920, 1080)):
        cam = stage.placed_camera(w / h)
        if stage.labels:
            uvz = cam.project(np.array([lab.at for lab in stage.labels]), w, h)
            assert np.all(uvz[:, 2] > 0), "a label is behind the camera"
            assert np.all((uvz[:, 0] >= 0) & (uvz[:, 0] <= w) & (uvz[:, 1] >= 0) & (uvz[:, 1] <= h))
        title = REG.figures[fig_id].image_title(step)
        # The overlay draws every label, title and caption without warnings (nothing skipped or cut) ...
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            items = layout_overlay((w, h), stage, cam, title=title, caption=stage.caption)
            draw_overlay(np.zeros((h, w, 3), np.uint8), stage, cam, title=title, caption=stage.caption)
        # ... and no text box (halo included) touches another: labels make way, scenes leave them room.
        for a, b in itertools.combinations(items, 2):
            (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) = a.box, b.box
            shared = max(min(ax1, bx1) - max(ax0, bx0), 0) * max(min(ay1, by1) - max(ay0, by0), 0)
            assert shared == 0, f"{w}x{h}: {a.kind} {a.text!r} overlaps {b.kind} {b.text!r} by {shared} px"
