"""The builder: what is stale renders, what is fresh does not, failures stay apart, nothing half-written."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pipeline.executor import Builder, image_paths
from tests.support import TINY, small_stage, spec


def test_build_caches_rerenders_edits_and_isolates_failures(tmp_path):
    out = tmp_path / "figures"
    calls = {"n": 0}

    def counted(step=0):
        calls["n"] += 1
        return small_stage(x=0.2 * step)

    def broken(step=0):
        raise RuntimeError("scene exploded")

    good = spec(tmp_path, "good", counted, steps=2)
    other = spec(tmp_path, "other", lambda: small_stage(colour="B"))
    bad = spec(tmp_path, "bad", broken, steps=2)

    report = Builder(TINY, root=out).build([good, bad, other])
    assert report.count("rendered") == 3
    assert report.failed_figures == ["part9/bad"]
    assert not report.ok
    failed = [o for o in report.outcomes if o.fig_id == "part9/bad"]
    assert "scene exploded" in failed[0].error
    for step in (0, 1):
        png = image_paths(TINY.key, "part9/good", step, out)["png"]
        assert png.exists() and png.stat().st_size > 0
    assert not image_paths(TINY.key, "part9/bad", 0, out)["png"].exists()

    # No-op rebuild: nothing rendered, scene functions not even called.
    n = calls["n"]
    again = Builder(TINY, root=out).build([good, other])
    assert again.count("cached") == 3 and again.count("rendered") == 0
    assert calls["n"] == n

    # Editing one scene module re-renders only that figure.
    Path(other.source_file).write_text("# scene other, edited\n")
    edited = Builder(TINY, root=out).build([good, other])
    assert [(o.fig_id, o.status) for o in edited.outcomes] == [
        ("part9/good", "cached"), ("part9/good", "cached"), ("part9/other", "rendered")]

    manifest = json.loads((out / TINY.key / "manifest.json").read_text())["images"]
    entry = manifest["part9/good#2"]
    assert entry["preset"] == TINY.key and entry["variant"] == report.variant
    assert set(entry["files"]) == {"png", "exr"} and entry["timings"]["render"] > 0


def test_interrupt_leaves_no_partial_output(tmp_path, monkeypatch):
    out = tmp_path / "figures"
    import pipeline.render as render

    real = render.write_png

    def interrupted(path, rgb):
        real(path, rgb)  # the PNG lands, then Ctrl-C arrives before the manifest is written
        raise KeyboardInterrupt

    monkeypatch.setattr(render, "write_png", interrupted)
    s = spec(tmp_path, "interrupted", small_stage)
    with pytest.raises(KeyboardInterrupt):
        Builder(TINY, root=out).build([s])
    leftovers = [p.name for p in out.rglob("*") if p.is_file() and ".tmp" in p.name]
    assert leftovers == []
    manifest = out / TINY.key / "manifest.json"
    assert not manifest.exists() or "part9/interrupted#1" not in manifest.read_text()
    # The next build does not trust the unrecorded file: it renders again.
    monkeypatch.setattr(render, "write_png", real)
    assert Builder(TINY, root=out).build([s]).count("rendered") == 1


def test_rendered_images_are_not_blank(tmp_path):
    out = tmp_path / "figures"
    Builder(TINY, root=out).build([spec(tmp_path, "visible", small_stage)])
    from PIL import Image

    img = np.asarray(Image.open(image_paths(TINY.key, "part9/visible", 0, out)["png"]))
    assert img.shape == (36, 64, 3)
    assert img.std() > 5  # something is in the picture
