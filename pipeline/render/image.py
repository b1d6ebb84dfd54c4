"""A Stage to its finished slide image: render, tonemap to sRGB, draw labels, title and caption."""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

from pipeline.render.labels import layout_overlay, paste_overlay
from pipeline.render.output import to_srgb
from pipeline.render.render import render_stage


def render_image(stage, preset, seed: int, title: str | None = None, *, denoise_quality: str = "high"):
    """Render a Stage and draw its labels, title and caption: (sRGB uint8 image, RenderResult, timings).

    The text is laid out and rasterised in a worker thread while Mitsuba renders (it needs only
    the placed camera), so a cold process pays its matplotlib start-up during the render.
    `timings["overlay"]` is the time spent waiting for the text and pasting it.
    """
    camera = stage.placed_camera(preset.width / preset.height)
    with ThreadPoolExecutor(max_workers=1) as pool:
        text = pool.submit(layout_overlay, (preset.width, preset.height), stage, camera, title, stage.caption)
        result = render_stage(stage, preset, seed=seed, denoise_quality=denoise_quality)
        t0 = time.perf_counter()
        items = text.result()
    timings = dict(result.timings)
    rgb = paste_overlay(to_srgb(result.color), items)
    timings["overlay"] = time.perf_counter() - t0
    return rgb, result, timings
