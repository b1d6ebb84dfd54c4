"""The build: registry, cache keys, manifest, failure isolation, atomic outputs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pipeline.build import cache
from pipeline.build.executor import Builder, image_paths
from pipeline.build.registry import FigureSpec, Registry, UnknownFigure, figure
from pipeline.geometry import arrow, marker
from pipeline.render import get_preset
from pipeline.stage import Camera, Label, Stage

ROOT = Path(__file__).resolve().parents[2]
TINY = get_preset("ci").override(width=64, height=36, spp=4)


def small_stage(x=0.0, colour="T", label="p"):
    return Stage(
        objects=[arrow((0, 0, 0), (1, 0, 0), material=colour), marker((x, 0.5, 0), 0.1)],
        labels=[Label(label, at=(x, 0.5, 0.2))],
        camera=Camera.looking_at(target=(0.5, 0.2, 0), azimuth=-60, elevation=30),
    )


def spec(tmp_path, name, func, steps=1):
    src = tmp_path / f"{name}.py"
    if not src.exists():
        src.write_text(f"# scene {name}\n")
    return FigureSpec(f"part9/{name}", name.title(), steps, func, "tests", str(src))


# --- registry -------------------------------------------------------------------------

def test_figure_rejects_bad_ids_and_steps():
    with pytest.raises(ValueError, match="must look like 'part1/name'"):
        figure("Part1/Euler", "t")
    with pytest.raises(ValueError, match="steps must be a positive integer"):
        figure("part1/x", "t", steps=0)
    with pytest.raises(TypeError, match="must take the step"):
        figure("part9/no_step_arg", "t", steps=3)(lambda: None)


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
    from pipeline.build.registry import discover

    reg = discover()
    assert not reg.import_errors, reg.import_errors
    assert {"part1/frames_2d", "part1/euler_axis"} <= set(reg.figures)


# --- cache keys -----------------------------------------------------------------------

def test_stage_digest_sees_every_change_and_only_changes():
    base = cache.stage_digest(small_stage())
    assert cache.stage_digest(small_stage()) == base  # rebuilt from scratch: same key
    assert cache.stage_digest(small_stage(x=1e-9)) != base  # a vertex moved
    assert cache.stage_digest(small_stage(colour="N")) != base  # a material
    assert cache.stage_digest(small_stage(label="q")) != base  # a label
    moved = small_stage()
    moved = Stage(moved.objects, moved.labels, Camera.looking_at(target=(0.5, 0.2, 0), azimuth=-58, elevation=30))
    assert cache.stage_digest(moved) != base  # the camera


def test_manifest_survives_damage(tmp_path):
    p = tmp_path / "manifest.json"
    p.write_text("{ not json")
    m = cache.Manifest(p)
    assert m.entries == {}
    m.record("part9/x#1", {"key": "k", "files": {}})
    assert json.loads(p.read_text())["images"]["part9/x#1"]["key"] == "k"


# --- the builder ----------------------------------------------------------------------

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


# --- the CLI --------------------------------------------------------------------------

def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeline", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)


def test_cli_help_and_list():
    r = run_cli("--help")
    assert r.returncode == 0 and "build" in r.stdout and "clean" in r.stdout
    r = run_cli("list")
    assert r.returncode == 0, r.stderr
    assert "part1/euler_axis" in r.stdout


def test_cli_unknown_figure_lists_close_matches():
    r = run_cli("build", "part1/euler_axes", "-q", "ci")
    assert r.returncode == 2
    assert "unknown figure 'part1/euler_axes'" in r.stderr and "part1/euler_axis" in r.stderr


def test_cli_unknown_preset():
    r = run_cli("build", "part1/euler_axis", "-q", "ultra")
    assert r.returncode == 2 and "ultra" in r.stderr


def test_rendered_images_are_not_blank(tmp_path):
    out = tmp_path / "figures"
    Builder(TINY, root=out).build([spec(tmp_path, "visible", small_stage)])
    from PIL import Image

    img = np.asarray(Image.open(image_paths(TINY.key, "part9/visible", 0, out)["png"]))
    assert img.shape == (36, 64, 3)
    assert img.std() > 5  # something is in the picture
