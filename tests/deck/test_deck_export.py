"""A figure step's scene for another renderer (`pipeline.deck.export`, `python -m pipeline export`) and
the deck's content-keyed cache of 3D models (`pipeline.deck.models`)."""

from __future__ import annotations

import base64
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from pipeline.deck.export import export_stage, scene_description
from pipeline.geometry import curve_tube, sphere
from pipeline.stage import Camera, Label, Stage

ROOT = Path(__file__).resolve().parents[2]


def small_stage() -> Stage:
    t = np.linspace(0, 2 * np.pi, 40)
    curve = np.stack([np.cos(t), np.sin(t), 0.3 * t], axis=-1)
    return Stage([sphere(radius=0.5, material="glass"), curve_tube(curve, radius=0.05, material="T")],
                 labels=[Label(r"$\hat{\mathbf{T}}$", (1, 0, 0), "T")],
                 camera=Camera.looking_at(azimuth=30, elevation=20))


def test_glb_and_json_describe_the_same_scene(tmp_path):
    stage = small_stage()
    glb, js = export_stage(stage, tmp_path / "out", "s")
    desc = json.loads(js.read_text())
    scene = trimesh.load(glb, force="scene")
    nodes = sorted(scene.graph.nodes_geometry)
    assert [m["node"] for m in desc["materials"]] == nodes == ["000_" + (stage.objects[0].name or "shape"),
                                                                "001_" + (stage.objects[1].name or "shape")]
    for i, s in enumerate(stage.objects):
        got = scene.geometry[nodes[i]]
        np.testing.assert_allclose(np.asarray(got.vertices), np.asarray(s.mesh.vertices), atol=1e-6)
        assert desc["materials"][i]["kind"] == s.look.kind and desc["materials"][i]["opacity"] == s.look.opacity
    assert desc["labels"][0]["text"] == r"$\hat{\mathbf{T}}$" and desc["labels"][0]["at"] == [1.0, 0.0, 0.0]
    lowest = np.min([s.mesh.bounds[0][2] for s in stage.objects])
    assert desc["floor"]["enabled"] and desc["floor"]["centre"][2] < lowest


def test_camera_is_the_placed_camera_and_its_vertical_fov_frames_the_image(tmp_path):
    """The exported camera is the one the render uses; fov_y is checked against the renderer's own
    projection (Camera.project): a point at fov_y / 2 above the view axis lands on the image's top edge."""
    stage = small_stage()
    desc = scene_description(stage, 16 / 9)
    cam = stage.placed_camera(16 / 9)
    np.testing.assert_allclose(desc["camera"]["position"], cam.origin, atol=1e-6)
    np.testing.assert_allclose(desc["camera"]["target"], cam.target, atol=1e-6)
    right, up, fwd = cam.basis()
    half = np.radians(desc["camera"]["fov_y"]) / 2
    p = np.asarray(cam.origin) + 5.0 * (np.cos(half) * fwd + np.sin(half) * up)
    u, v, _ = cam.project(p[None], 1920, 1080)[0]
    assert abs(v - 0.0) < 1e-3 and abs(u - 960) < 1e-6


@pytest.mark.parametrize("boxed", [False, True])
def test_key_light_is_the_renderers(boxed):
    """The exported key soft box is the one in the Mitsuba scene the render loads (also with a studio box)."""
    from dataclasses import replace

    from pipeline.presets import get_preset
    from pipeline.render.scene import studio_dict
    from pipeline.render.variant import select_variant

    select_variant()
    stage = small_stage()
    if boxed:
        lo, hi = stage.bounds()
        stage = replace(stage, studio_bounds=(lo - 2.0, hi + 0.5))
    desc = scene_description(stage, 16 / 9)
    studio = studio_dict(stage, stage.placed_camera(16 / 9), get_preset("ci").override(width=1920, height=1080))
    m = np.array(studio["key"]["to_world"].matrix)
    np.testing.assert_allclose(desc["lights"]["key"]["position"], m[:3, 3], atol=1e-4)
    assert desc["lights"]["key"]["side"] == pytest.approx(2 * np.linalg.norm(m[:3, 0]), abs=1e-4)


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeline", *args], cwd=ROOT, capture_output=True, text=True)


def test_cli_export_writes_glb_and_json_and_rejects_bad_steps(tmp_path):
    out = tmp_path / "blender"
    res = run_cli("export", "part1/frames_2d", "--step", "2", str(out))
    assert res.returncode == 0, res.stderr
    assert sorted(p.name for p in out.iterdir()) == ["frames_2d_step2.glb", "frames_2d_step2.json"]
    desc = json.loads((out / "frames_2d_step2.json").read_text())
    assert len(trimesh.load(out / "frames_2d_step2.glb", force="scene").geometry) == len(desc["materials"]) > 0
    bad = run_cli("export", "part1/frames_2d", "--step", "9", str(out))
    assert bad.returncode == 2 and "has steps 1..3, not --step 9" in bad.stderr
    bad = run_cli("export", "part1/frames_2d", "--frame", "1", str(out))
    assert bad.returncode == 2 and "is not an animation" in bad.stderr
    (tmp_path / "file").write_text("mine")
    bad = run_cli("export", "part1/frames_2d", str(tmp_path / "file"))
    assert bad.returncode == 2 and (tmp_path / "file").read_text() == "mine"
    assert sorted(p.name for p in out.iterdir()) == ["frames_2d_step2.glb", "frames_2d_step2.json"]


def test_model_cache_is_keyed_by_the_image_content_key(tmp_path, monkeypatch):
    from pipeline.cache import Manifest
    from pipeline.deck import models
    from pipeline.figures import discover
    from pipeline.presets import get_preset

    monkeypatch.setattr(models, "cache_dir", lambda: tmp_path / "models")
    spec = discover().figures["part1/frames_2d"]
    manifest = Manifest(tmp_path / "manifest.json")
    with pytest.raises(LookupError, match="build it first"):
        models.cached_model(spec, 0, get_preset("ci"), manifest)
    manifest.entries[Manifest.image_id(spec.id, 0)] = {"key": "a" * 64}
    calls = []
    real = spec.stage
    monkeypatch.setattr(type(spec), "stage", lambda self, step: calls.append(step) or real(step))
    first, new = models.cached_model(spec, 0, get_preset("ci"), manifest)
    again, new2 = models.cached_model(spec, 0, get_preset("ci"), manifest)
    assert (new, new2) == (True, False) and first == again and calls == [0], "no stage built for a cached model"
    manifest.entries[Manifest.image_id(spec.id, 0)] = {"key": "b" * 64}  # the image changed
    other, new3 = models.cached_model(spec, 0, get_preset("ci"), manifest)
    assert new3 and other != first and calls == [0, 0]
    text = first.read_text()
    m = re.fullmatch(r'\(window\.DeckModels=window\.DeckModels\|\|\{\}\)\["part1/frames_2d#1"\]=\{scene:(.*),'
                     r'glb:"([A-Za-z0-9+/=]+)"\};\n', text, flags=re.S)
    assert m
    glb = base64.b64decode(m.group(2))
    assert glb[:4] == b"glTF" and glb == (first.parent / "scene.glb").read_bytes()
    assert all("html" in lab for lab in json.loads(m.group(1))["labels"])


def test_label_html_turns_mathtext_into_mathml():
    from pipeline.deck.models import label_html

    out = label_html(r"axis $\hat{\mathbf{n}}$ & <b>")
    assert out.startswith("axis <math") and "&amp; &lt;b&gt;" in out
    assert "<math" not in label_html("plain") and label_html(r"$\notacommand{x}$") == "x"
