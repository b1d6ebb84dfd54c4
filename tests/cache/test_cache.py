"""Cache keys and the manifest."""

from __future__ import annotations

import json
from dataclasses import replace

from pipeline import cache
from pipeline.stage import Camera, Stage
from tests.support import small_stage


def test_stage_digest_sees_every_change_and_only_changes():
    base = cache.stage_digest(small_stage())
    assert cache.stage_digest(small_stage()) == base  # rebuilt from scratch: same key
    assert cache.stage_digest(small_stage(x=1e-9)) != base  # a vertex moved
    assert cache.stage_digest(small_stage(colour="N")) != base  # a material
    assert cache.stage_digest(small_stage(label="q")) != base  # a label
    moved = small_stage()
    moved = Stage(moved.objects, moved.labels, Camera.looking_at(target=(0.5, 0.2, 0), azimuth=-58, elevation=30))
    assert cache.stage_digest(moved) != base  # the camera
    st = small_stage()
    lo, hi = st.bounds()
    boxed = replace(st, studio_bounds=(lo - 1.0, hi + 1.0))
    assert cache.stage_digest(boxed) != base  # the studio box (it moves the key light and the floor)
    assert cache.stage_digest(replace(st, studio_bounds=(lo - 1.0, hi + 1.0))) == cache.stage_digest(boxed)
    assert cache.stage_digest(replace(st, moving_camera=True)) == base  # changes no pixel


def test_manifest_survives_damage(tmp_path):
    p = tmp_path / "manifest.json"
    p.write_text("{ not json")
    m = cache.Manifest(p)
    assert m.entries == {}
    m.record("part9/x#1", {"key": "k", "files": {}})
    assert json.loads(p.read_text())["images"]["part9/x#1"]["key"] == "k"


