"""bench/bench_clean.py's FLIP estimate without a reference: two renders at different seeds, compared."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
from render_helpers import tube_scene

from pipeline.presets import get_preset

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def bench_clean():
    spec = importlib.util.spec_from_file_location("bench_clean", ROOT / "bench" / "bench_clean.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_estimate_tracks_the_flip_to_a_converged_image(pr, bench_clean, tmp_path):
    """The estimate is cached by its inputs, the same given the build's render, falls with samples, and
    stays near the FLIP against a 256 spp reference (the README's calibration, at a tiny size)."""
    from pipeline.compare import flip_linear

    for d in "ab":
        (tmp_path / d).mkdir()
    stage = tube_scene(labels=False)
    at = get_preset("ci").override(width=160, height=90)
    e16, secs = bench_clean.estimate(stage, at.override(spp=16), 1, tmp_path / "a")
    assert secs is not None and 0 < e16 < 0.2
    assert bench_clean.estimate(stage, at.override(spp=16), 1, tmp_path / "a") == (e16, None)  # cached
    first = pr.render_stage(stage, at.override(spp=16), seed=1).color
    assert bench_clean.estimate(stage, at.override(spp=16), 1, tmp_path / "b", first=first)[0] == e16
    e64, _ = bench_clean.estimate(stage, at.override(spp=64), 1, tmp_path / "a")
    assert e64 < 0.8 * e16
    ref = pr.render_stage(stage, at.override(spp=256), seed=1 + bench_clean.REF_SEED_OFFSET).color
    ratio = flip_linear(ref, first) / e16
    print(f"FLIP / estimate at 160x90, 16 spp: {ratio:.3f} (EST_SCALE {bench_clean.EST_SCALE})")
    assert 0.8 < ratio < 1.25
