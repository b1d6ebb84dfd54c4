"""Render layer: mesh transfer, camera agreement, determinism, denoising, files, errors."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import trimesh
from render_helpers import sphere, tube_scene

from pipeline.geometry.shape import Shape
from pipeline.palette import Material
from pipeline.presets import PRESETS, get_preset
from pipeline.stage import Camera, Label, Stage

TINY = dict(width=96, height=54)


# --------------------------------------------------------------------------- mesh transfer


def test_mesh_transfer_keeps_counts_normals_and_colours(pr):
    import mitsuba as mi

    from pipeline.render.scene import shape_to_mesh

    m = trimesh.creation.icosphere(subdivisions=2, radius=0.7)
    rng = np.random.default_rng(3)
    normals = np.asarray(m.vertex_normals) + 0.05 * rng.standard_normal((len(m.vertices), 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    colours = rng.uniform(0, 1, (len(m.vertices), 3))
    shape = Shape(m, "north", normals=normals, colours=colours, name="ball")
    mesh = shape_to_mesh(shape, "ball")
    assert mesh.vertex_count() == len(m.vertices)
    assert mesh.face_count() == len(m.faces)
    assert mesh.has_vertex_normals()
    params = mi.traverse(mesh)
    np.testing.assert_allclose(np.array(params["vertex_positions"]).reshape(-1, 3), m.vertices, atol=1e-6)
    np.testing.assert_array_equal(np.array(params["faces"]).reshape(-1, 3), m.faces)
    np.testing.assert_allclose(np.array(params["vertex_normals"]).reshape(-1, 3), normals, atol=1e-6)
    np.testing.assert_allclose(np.array(params["vertex_color"]).reshape(-1, 3), colours, atol=1e-6)
    bbox = mesh.bbox()
    np.testing.assert_allclose(np.array(bbox.min), m.bounds[0], atol=1e-5)
    np.testing.assert_allclose(np.array(bbox.max), m.bounds[1], atol=1e-5)


def test_mesh_rejects_bad_indices(pr):
    from pipeline.render.scene import mesh_from_arrays

    with pytest.raises(ValueError, match="out of range"):
        mesh_from_arrays("bad", np.zeros((3, 3)), [[0, 1, 3]], np.tile([0, 0, 1.0], (3, 1)), {"type": "diffuse"})


# --------------------------------------------------------------------------- camera agreement


def _marker_centroid(pr, stage, preset):
    res = pr.render_stage(stage, preset)
    img = res.raw_color.mean(axis=-1)
    bg = np.median(img)
    w = np.clip(bg - img, 0.0, None)
    w[w < 0.1 * w.max()] = 0.0  # ignore the faint soft shadow / noise
    ys, xs = np.mgrid[0 : img.shape[0], 0 : img.shape[1]]
    total = w.sum()
    assert total > 0, "marker not visible"
    # pixel centres are at +0.5 in Mitsuba's (and Camera.project's) continuous pixel coordinates
    return np.array([(w * (xs + 0.5)).sum() / total, (w * (ys + 0.5)).sum() / total]), res.camera


@pytest.mark.parametrize(
    "centre, cam, size",
    [
        ((0.0, 0.0, 0.0), Camera.looking_at(azimuth=30, elevation=20, distance=6.0, fov=30), (320, 180)),
        ((0.9, -0.6, 0.4), Camera.looking_at(azimuth=30, elevation=20, distance=6.0, fov=30), (320, 180)),
        ((-1.0, 0.8, -0.3), Camera.looking_at(azimuth=-70, elevation=35, distance=5.0, fov=40), (320, 180)),
        ((0.5, 0.7, 0.0), Camera.looking_at(azimuth=-90, elevation=90, distance=5.0, fov=35), (320, 180)),  # top-down
        ((0.3, 0.2, 0.1), Camera(target=(0.1, 0.0, 0.0), origin=(4.0, -2.0, 1.0), fov=25), (320, 180)),
        ((0.6, -0.3, 0.5), Camera.looking_at(azimuth=10, elevation=15, distance=6.0, fov=30), (120, 160)),  # portrait
    ],
)
def test_marker_centroid_matches_camera_project(pr, centre, cam, size):
    """Pins Camera.project (used for labels) to Mitsuba's perspective sensor: measured < 0.1 px."""
    marker = sphere(centre, 0.035, material="marker", subdivisions=3)
    stage = Stage(objects=[marker], camera=cam, floor=False)
    preset = get_preset("ci").override(width=size[0], height=size[1], spp=16)
    (u, v), placed = _marker_centroid(pr, stage, preset)
    pu, pv, depth = placed.project([centre], preset.width, preset.height)[0]
    assert depth > 0
    assert 0 < pu < preset.width and 0 < pv < preset.height
    assert abs(u - pu) < 0.5 and abs(v - pv) < 0.5, f"rendered ({u:.2f}, {v:.2f}) vs projected ({pu:.2f}, {pv:.2f})"


# --------------------------------------------------------------------------- determinism, denoising


@pytest.fixture(scope="module")
def tube_renders(pr):
    stage = tube_scene()
    preset = get_preset("ci")
    a = pr.render_stage(stage, preset, seed=0)
    b = pr.render_stage(stage, preset, seed=0)
    c = pr.render_stage(stage, preset, seed=1)
    return stage, a, b, c


def test_same_seed_identical_pixels(tube_renders):
    _, a, b, _ = tube_renders
    assert np.array_equal(a.raw_color, b.raw_color)
    assert np.array_equal(a.color, b.color)
    assert np.array_equal(a.albedo, b.albedo) and np.array_equal(a.normal, b.normal)


def test_different_seed_different_noise(tube_renders):
    _, a, _, c = tube_renders
    diff = np.abs(a.raw_color - c.raw_color)
    assert np.mean(diff > 1e-4) > 0.05, "a new seed should change the noise in many pixels"
    # ... but the image is the same figure: the mean brightness barely moves.
    assert abs(a.raw_color.mean() - c.raw_color.mean()) < 0.01


def test_result_layers_and_timings(tube_renders, pr):
    _, a, _, _ = tube_renders
    p = get_preset("ci")
    assert a.color.shape == (p.height, p.width, 3) and a.color.dtype == np.float32
    assert a.raw_color.shape == a.albedo.shape == a.normal.shape == (p.height, p.width, 3)
    assert a.depth.shape == (p.height, p.width, 1)
    assert np.all(np.isfinite(a.color)) and a.color.min() >= 0
    hit = a.depth[..., 0] > 0
    assert hit.mean() > 0.3  # floor and objects
    n = np.linalg.norm(a.normal[hit], axis=-1)
    assert np.median(n) > 0.95
    for k in ("convert", "load", "render", "aov", "denoise"):
        assert a.timings[k] >= 0
    # the studio background is light (slide-friendly), not dark
    assert np.median(a.color) > 0.6


def test_denoised_closer_to_reference_than_raw(pr):
    stage = tube_scene()
    ref = pr.render_stage(stage, get_preset("ci").override(spp=256), seed=7).color
    res = pr.render_stage(stage, get_preset("ci").override(spp=4), seed=3)
    mse_raw = float(np.mean((res.raw_color - ref) ** 2))
    mse_den = float(np.mean((res.color - ref) ** 2))
    assert mse_den < 0.6 * mse_raw, (mse_den, mse_raw)


# --------------------------------------------------------------------------- files


def test_exr_round_trip_all_layers(tube_renders, pr, tmp_path):
    _, a, _, _ = tube_renders
    path = pr.write_exr(tmp_path / "fig.exr", a, include_raw=True, metadata={"preset": a.preset.key})
    back = pr.read_exr(path)
    for layer in ("color", "depth", "raw_color"):
        assert np.array_equal(back[layer], getattr(a, layer)), layer
    for layer in ("albedo", "normal"):  # half-float guides
        assert np.array_equal(back[layer], getattr(a, layer).astype(np.float16).astype(np.float32)), layer
    assert back["header"]["preset"] == "ci"
    assert {"R", "G", "B", "albedo.R", "normal.X", "depth.Z"} <= set(back["channels"])
    assert [p.name for p in tmp_path.iterdir()] == ["fig.exr"]  # no temp files left


def test_png_is_srgb_uint8_of_preset_size(tube_renders, pr, tmp_path):
    from PIL import Image

    _, a, _, _ = tube_renders
    rgb8 = pr.to_srgb(a.color)
    assert rgb8.dtype == np.uint8 and rgb8.shape == (180, 320, 3)
    pr.write_png(tmp_path / "fig.png", rgb8)
    with Image.open(tmp_path / "fig.png") as im:
        assert im.mode == "RGB" and im.size == (320, 180)
        assert np.array_equal(np.asarray(im), rgb8)


def test_to_srgb_curve_and_exposure(pr):
    grey = np.full((2, 2, 3), 0.5, np.float32)
    assert pr.to_srgb(grey)[0, 0, 0] == 188  # sRGB encoding of linear 0.5
    assert pr.to_srgb(grey, exposure=-1.0)[0, 0, 0] == 137  # linear 0.25
    assert pr.to_srgb(np.zeros((1, 1, 3)))[0, 0, 0] == 0
    assert pr.to_srgb(np.full((1, 1, 3), 50.0))[0, 0, 0] == 255
    # hue-preserving shoulder: an over-exposed red stays red (G, B scaled with R)
    red = pr.to_srgb(np.array([[[1.4, 0.05, 0.02]]]))[0, 0]
    assert red[0] > 240 and red[1] < 80 and red[2] < 60


def test_atomic_write_cleans_up_on_failure(pr, tmp_path):
    from pipeline.render.output import atomic_path

    target = tmp_path / "keep.png"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            with open(tmp, "wb") as f:
                f.write(b"partial")
            raise RuntimeError("boom")
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.png"]
    with pytest.raises(ValueError):
        pr.write_png(tmp_path / "bad.png", np.zeros((4, 4, 3), np.float32))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.png"]


# --------------------------------------------------------------------------- errors, presets


def test_broken_material_name_is_a_clear_error(pr):
    from pipeline.render.materials import bsdf_dict

    with pytest.raises(ValueError, match="unknown material 'nope'.*known names"):
        Shape(trimesh.creation.icosphere(1), "nope")
    with pytest.raises(ValueError, match="unknown material 'nope'"):
        bsdf_dict("nope")


def test_empty_stage_is_a_clear_error(pr):
    with pytest.raises(ValueError, match="at least one object"):
        Stage(objects=[])
    with pytest.raises(TypeError, match="needs a Stage"):
        pr.build_scene(None, "ci")


def test_every_material_kind_loads(pr):
    import mitsuba as mi

    from pipeline.palette import MATERIALS
    from pipeline.render.materials import bsdf_dict

    for name, m in MATERIALS.items():
        assert mi.load_dict(bsdf_dict(m)) is not None, name
        # per-vertex colours (mesh_attribute has no mean(), which e.g. roughplastic requires)
        assert mi.load_dict(bsdf_dict(m, vertex_colours=True)) is not None, name
    assert mi.load_dict(bsdf_dict(Material("metal", (0.9, 0.8, 0.5), 0.2))) is not None
    assert mi.load_dict(bsdf_dict(Material("metal", (0.9, 0.8, 0.5), 0.2), vertex_colours=True)) is not None
    assert mi.load_dict(bsdf_dict(Material("plastic", (0.9, 0.8, 0.5), 0.3, 0.5))) is not None


def test_presets(pr):
    ci = get_preset("ci")
    assert (ci.width, ci.height) == (320, 180)
    assert (PRESETS["final"].width, PRESETS["final"].height) == (1920, 1080)
    o = ci.override(spp=64)
    assert o.key == "ci+spp=64" and o.spp == 64 and o.name == "ci" and o != ci
    assert ci.override(width=ci.width) is ci and ci.override() is ci  # no change, no new key
    # An spp override is kept even at the preset's own count: it replaces figures' budgets and sets frame_spp.
    same = ci.override(spp=ci.spp)
    assert same.key == "ci+spp=16" and same.spp == 16 and same.frame_spp == 16
    assert o.override(width=100).key == "ci+width=100+spp=64"
    assert o.frame_spp == 64 and ci.frame_spp == 8  # an spp override sets the frames' samples too
    assert ci.override(spp=9).spp == 9 and ci.override(spp=36).for_frames().spp == 36
    assert ci.for_frames().spp == 8 and ci.for_frames().key == ci.key and ci.spp == 16
    for bad in (32, 5, 0, True):  # multijitter would render 35 and 6 samples
        with pytest.raises(ValueError, match="spp must be a count the multijitter sampler keeps"):
            ci.override(spp=bad)
    with pytest.raises(ValueError, match="frame_spp must be a count .* got 10"):
        dataclasses.replace(ci, frame_spp=10)
    # Every stock image is bit-identical run to run: only power-of-two sample counts.
    from pipeline.presets import is_bit_identical

    for p in PRESETS.values():
        assert all(is_bit_identical(n) for n in (p.spp, p.frame_spp, p.aov_spp)), p.name
    with pytest.raises(ValueError, match="known presets: ci"):
        get_preset("fast")


# --------------------------------------------------------------------------- labels


def test_overlay_draws_labels_title_caption_and_skips_invisible(pr, tube_renders):
    stage, a, _, _ = tube_renders
    base = pr.to_srgb(a.color)
    right, _, fwd = a.camera.basis()
    origin = np.asarray(a.camera.origin)
    labs = stage.labels + [Label("behind", at=origin - 2.0 * fwd), Label("far", at=origin + fwd + 5.0 * right)]
    st = Stage(objects=stage.objects, labels=labs, camera=stage.camera, caption="caption text")
    with pytest.warns(RuntimeWarning) as record:
        out = pr.draw_overlay(base, st, a.camera, title="Title")
    messages = " ".join(str(w.message) for w in record)
    assert "behind the camera" in messages and "outside the frame" in messages
    assert out.shape == base.shape and out.dtype == np.uint8
    H, W = base.shape[:2]
    for lab in stage.labels:
        u, v, _ = a.camera.project([lab.at], W, H)[0]
        y0, y1, x0, x1 = int(v) - 6, int(v) + 7, int(u) - 6, int(u) + 7
        changed = np.any(out[y0:y1, x0:x1] != base[y0:y1, x0:x1], axis=-1)
        assert changed.mean() > 0.1, lab.text
        # dark glyph strokes are present (legible, not just the light halo)
        assert out[y0:y1, x0:x1].min() < 90, lab.text
    assert np.any(out[: H // 6, : W // 3] != base[: H // 6, : W // 3])  # title top-left
    assert np.any(out[-H // 8 :, W // 3 : 2 * W // 3] != base[-H // 8 :, W // 3 : 2 * W // 3])  # caption


def test_label_size_scales_with_height_with_a_minimum(pr):
    from pipeline.render.labels import LABEL_MIN_PX, label_px, text_patch

    assert label_px(180) >= LABEL_MIN_PX >= 12
    assert label_px(1080) > 3 * label_px(180) / 1.5
    small, big = text_patch(r"$\hat{\mathbf{T}}$", label_px(180)), text_patch(r"$\hat{\mathbf{T}}$", label_px(1080))
    assert small.shape[0] >= 12 and big.shape[0] > 2.5 * small.shape[0]
    with pytest.raises(ValueError, match="cannot typeset"):
        text_patch(r"$\frac{$", 20)


def test_identical_pixels_across_processes_and_thread_counts(tube_renders, tmp_path):
    """Box filter + multijitter + fixed seed: the same pixels in a fresh process with 1 thread."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    _, a, _, _ = tube_renders
    out = tmp_path / "raw.npy"
    code = (
        "import numpy as np, pipeline.render as pr\n"
        "from render_helpers import tube_scene\n"
        "res = pr.render_stage(tube_scene(), 'ci', seed=0)\n"
        f"np.save({str(out)!r}, res.raw_color)\n"
        "print('THREADS', pr.variant_info()['threads'])\n"
    )
    root = Path(__file__).resolve().parents[2]
    env = dict(os.environ, PIPELINE_THREADS="1",
               PYTHONPATH=os.pathsep.join([str(root), str(Path(__file__).parent)]))
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "THREADS 1" in proc.stdout
    assert np.array_equal(np.load(out), a.raw_color)
