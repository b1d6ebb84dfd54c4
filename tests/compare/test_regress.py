"""The regression flow: references by name, missing and stale references, the report, accepting refs."""

from __future__ import annotations

import shutil

import numpy as np
from PIL import Image

from pipeline.compare.regress import reference_path, run_diff, stale_references, update_references
from pipeline.executor import Builder, image_paths
from pipeline.figures import FigureSpec
from pipeline.geometry import arrow, marker
from pipeline.presets import get_preset
from pipeline.stage import Camera, Stage


def _stage(step=0):
    return Stage([arrow((0, 0, 0), (1, 0, 0), material="T"), marker((0.5, 0.4, 0), 0.12)],
                 camera=Camera.looking_at(target=(0.5, 0.2, 0), azimuth=-70, elevation=30))


def _broken(step=0):
    raise RuntimeError("broken scene")


def _spec(tmp_path, name, func=_stage, steps=1):
    src = tmp_path / f"{name}.py"
    src.write_text(f"# {name}\n")
    return FigureSpec(f"part9/{name}", name, steps, func, "tests", str(src))


def test_diff_passes_fails_and_reports_by_name(tmp_path):
    figs, refs, report_dir = tmp_path / "figures", tmp_path / "refs", tmp_path / "diff"
    good, changed, new = _spec(tmp_path, "good"), _spec(tmp_path, "changed"), _spec(tmp_path, "newfig")
    build = Builder(get_preset("ci"), root=figs).build([good, changed, new])
    assert build.ok
    accepted, refused = update_references([good, changed], build, references=refs, figures=figs)
    assert accepted == ["part9/good", "part9/changed"] and refused == []
    # Plant a change in one reference, and a reference for a figure that no longer exists.
    ref = reference_path("part9/changed", 0, refs)
    img = np.asarray(Image.open(ref)).copy()
    img[40:80, 100:160] = [255, 0, 255]
    Image.fromarray(img).save(ref)
    gone = reference_path("part9/removed", 0, refs)
    gone.parent.mkdir(parents=True)
    shutil.copyfile(reference_path("part9/good", 0, refs), gone)

    specs = {s.id: s for s in (good, changed, new)}
    report = run_diff([good, changed, new], specs, figures=figs, references=refs, report_dir=report_dir)
    status = {r.fig_id: r.status for r in report.rows}
    assert status == {"part9/good": "pass", "part9/changed": "fail", "part9/newfig": "missing reference"}
    assert report.stale == ["part9/removed step 1"] and not report.ok
    html = report.path.read_text()
    # failures first, with numbers and the four images of a compared row
    assert html.index("part9/changed") < html.index("part9/good")
    assert "mean FLIP" in html and "FLIP p99.9" in html and "part9/removed step 1" in html
    for role in ("reference", "new", "diff ×8", "FLIP"):
        assert f"alt='{role}'" in html
    assert all((report_dir / r.images[k]).exists() for r in report.rows for k in r.images)


def test_update_refs_refuses_failed_renders(tmp_path):
    figs, refs = tmp_path / "figures", tmp_path / "refs"
    ok, bad = _spec(tmp_path, "fine"), _spec(tmp_path, "bad", _broken)
    build = Builder(get_preset("ci"), root=figs).build([ok, bad])
    accepted, refused = update_references([ok, bad], build, references=refs, figures=figs)
    assert accepted == ["part9/fine"] and refused == ["part9/bad"]
    assert reference_path("part9/fine", 0, refs).exists()
    assert not reference_path("part9/bad", 0, refs).parent.exists()
    assert image_paths("ci", "part9/fine", 0, figs)["png"].exists()


def test_stale_steps_are_reported(tmp_path):
    refs = tmp_path / "refs"
    spec = _spec(tmp_path, "two", steps=2)
    for k in (0, 1, 2):
        p = reference_path(spec.id, k, refs)
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(b"")
    assert stale_references({spec.id: spec}, refs) == ["part9/two step 3"]


def test_report_shows_reference_then_new_then_diffs(tmp_path):
    figs, refs = tmp_path / "figures", tmp_path / "refs"
    spec = _spec(tmp_path, "order")
    build = Builder(get_preset("ci"), root=figs).build([spec])
    update_references([spec], build, references=refs, figures=figs)
    report = run_diff([spec], {spec.id: spec}, figures=figs, references=refs, report_dir=tmp_path / "diff")
    assert list(report.rows[0].images) == ["reference", "new", "diff ×8", "FLIP"]


def test_references_record_their_variant_and_pick_the_rule(tmp_path):
    import json

    from pipeline.compare.regress import VARIANTS

    figs, refs = tmp_path / "figures", tmp_path / "refs"
    s = _spec(tmp_path, "tiered")
    build = Builder(get_preset("ci"), root=figs).build([s])
    update_references([s], build, references=refs, figures=figs)
    assert json.loads((refs / VARIANTS).read_text()) == {"part9/tiered": build.variant}
    same = run_diff([s], {s.id: s}, figures=figs, references=refs, report_dir=tmp_path / "d1")
    assert same.rows[0].metrics["rule"] == "tight" and same.warnings == [] and same.ok
    (refs / VARIANTS).write_text(json.dumps({"part9/tiered": "some_other_variant"}))
    other = run_diff([s], {s.id: s}, figures=figs, references=refs, report_dir=tmp_path / "d2")
    assert other.rows[0].metrics["rule"] == "loose" and "some_other_variant" in other.warnings[0]
    assert "warning:" in other.path.read_text()
