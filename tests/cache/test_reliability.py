"""Nothing lost, nothing stale, nothing trusted that was not checked (the reliability issue, items 1-8).

Each test here failed on the code before the fix it pins.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from pipeline import cache, files
from pipeline.executor import Builder, clean_outputs, image_paths
from pipeline.figures import DuplicateFigure, FigureSpec, Registry, UnknownFigure
from tests.support import ROOT, TINY, small_stage, spec


def run_cli(*args, env=None, cwd=ROOT):
    full = dict(os.environ, **(env or {}))
    return subprocess.run([sys.executable, "-m", "pipeline", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600, env=full)


# --- 1. commands delete only what the pipeline wrote ------------------------------------------

def test_clean_refuses_a_folder_the_pipeline_did_not_write(tmp_path):
    figures = tmp_path / "figures"
    mine = figures / "ci"
    files.mark_owned(mine, "rendered figures")
    (mine / "x.png").write_bytes(b"png")
    theirs = figures / "notes"
    theirs.mkdir()
    (theirs / "keep.txt").write_text("mine")
    assert clean_outputs(root=figures) == [mine]
    assert not mine.exists() and (theirs / "keep.txt").read_text() == "mine"
    (figures / "draft").mkdir()
    with pytest.raises(files.NotOwned, match="draft"):
        clean_outputs("draft", root=figures)
    assert (figures / "draft").exists()


def test_clean_takes_only_a_preset_name_not_a_path(tmp_path):
    victim = tmp_path / "victim"
    victim.mkdir()
    (victim / "data").write_text("precious")
    r = run_cli("clean", "-q", str(victim))
    assert r.returncode == 2 and "invalid choice" in r.stderr
    assert (victim / "data").read_text() == "precious"


def test_deck_refuses_to_replace_a_folder_it_did_not_write(tmp_path):
    out = tmp_path / "existing"
    out.mkdir()
    (out / "thesis.tex").write_text("years of work")
    r = run_cli("deck", "-q", "ci", "--out", str(out), "--parts", "1")
    assert r.returncode == 1 and str(out) in r.stderr and "not written by the pipeline" in r.stderr
    assert (out / "thesis.tex").read_text() == "years of work"


# --- 2. the source key covers every project module a figure imports ---------------------------

def test_source_key_sees_helpers_title_and_steps(tmp_path, monkeypatch):
    pkg = tmp_path / "scenes_x"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "_helper.py").write_text("SIZE = 1.0\n")
    (pkg / "fig.py").write_text("from ._helper import SIZE\n\ndef f():\n    return SIZE\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    s = FigureSpec("part9/fig", "Title", 1, lambda: None, "scenes_x.fig", str(pkg / "fig.py"))
    b = Builder(TINY, root=tmp_path / "figures")
    base = b.source_key(s)
    (pkg / "_helper.py").write_text("SIZE = 2.0\n")
    cache.clear_memo()
    assert b.source_key(s) != base, "an edit to a helper the scene imports must change the key"
    edited = b.source_key(s)
    assert b.source_key(FigureSpec(s.id, "Other title", 1, s.func, s.module, s.source_file)) != edited
    assert b.source_key(FigureSpec(s.id, "Title", 2, s.func, s.module, s.source_file)) != edited


def test_module_closure_follows_relative_and_pipeline_imports():
    closure = {str(p.relative_to(ROOT)) for p in cache.module_files("scenes.part1.euler_axis")}
    assert "scenes/part1/euler_axis.py" in closure
    assert "pipeline/algebra/quaternion.py" in closure and "pipeline/geometry/glyphs.py" in closure
    assert not any(p.startswith(".venv") for p in closure)


# --- 3. damaged outputs are never trusted -----------------------------------------------------

def test_truncated_output_is_rerendered_and_garbage_is_reported(tmp_path):
    out = tmp_path / "figures"
    s = spec(tmp_path, "damaged", small_stage)
    assert Builder(TINY, root=out).build([s]).count("rendered") == 1
    png = image_paths(TINY.key, s.id, 0, out)["png"]
    good = png.read_bytes()
    png.write_bytes(good[: len(good) // 2])  # truncated: the size check catches it in a no-op build
    assert Builder(TINY, root=out).build([s]).count("rendered") == 1
    assert png.read_bytes() == good
    png.write_bytes(bytes(len(good)))  # same size, garbage: the hash check catches it
    m = cache.Manifest(out / TINY.key / "manifest.json")
    bad = m.damaged(cache.Manifest.image_id(s.id, 0))
    assert bad == [png]
    png.write_bytes(b"")
    assert Builder(TINY, root=out).build([s]).count("rendered") == 1


def test_update_refs_and_diff_refuse_a_damaged_render(tmp_path):
    from pipeline.compare.regress import run_diff, update_references

    out, refs = tmp_path / "figures", tmp_path / "refs"
    ci = TINY
    s = spec(tmp_path, "refd", small_stage)
    report = Builder(ci, root=out).build([s])
    png = image_paths(ci.key, s.id, 0, out)["png"]
    png.write_bytes(bytes(png.stat().st_size))
    accepted, refused = update_references([s], report, references=refs, figures=out, preset=ci.key)
    assert refused == [s.id] and not (refs / s.id).exists()
    diff = run_diff([s], {s.id: s}, figures=out, references=refs, report_dir=tmp_path / "diff", preset=ci.key)
    assert diff.rows[0].status == "damaged render" and (tmp_path / "diff" / "index.html").exists()


# --- 4. concurrent builds keep every manifest entry ------------------------------------------

def test_two_writers_of_one_manifest_lose_nothing(tmp_path):
    p = tmp_path / "manifest.json"
    a, b = cache.Manifest(p), cache.Manifest(p)
    a.record("part9/a#1", {"key": "ka", "files": {}})
    b.record("part9/b#1", {"key": "kb", "files": {}})
    a.record("part9/a#2", {"key": "ka2", "files": {}})
    assert set(json.loads(p.read_text())["images"]) == {"part9/a#1", "part9/b#1", "part9/a#2"}


def test_two_overlapping_processes_find_every_entry(tmp_path):
    p = tmp_path / "manifest.json"
    prog = textwrap.dedent(f"""
        import sys
        from pipeline.cache import Manifest
        m = Manifest({str(p)!r})
        for i in range(40):
            m.record(f"part9/{{sys.argv[1]}}#{{i}}", {{"key": str(i), "files": {{}}}})
    """)
    procs = [subprocess.Popen([sys.executable, "-c", prog, name], cwd=ROOT) for name in ("x", "y")]
    assert [pr.wait(timeout=120) for pr in procs] == [0, 0]
    images = json.loads(p.read_text())["images"]
    assert len(images) == 80


# --- 5. duplicate ids are refused with both locations -----------------------------------------

def test_duplicate_ids_name_both_definitions(tmp_path):
    reg = Registry()
    a = FigureSpec("part9/x", "A", 1, small_stage, "m1", str(tmp_path / "a.py"), 3)
    b = FigureSpec("part9/x", "B", 1, small_stage, "m2", str(tmp_path / "b.py"), 7)
    reg.add(a)
    with pytest.raises(DuplicateFigure, match=r"a\.py:3.*b\.py:7"):
        reg.add(b)
    with pytest.raises(DuplicateFigure, match=r"a\.py:3.*a\.py:9"):
        reg.add(FigureSpec("part9/x", "C", 1, small_stage, "m1", str(tmp_path / "a.py"), 9))


def test_unknown_figure_mentions_a_module_that_failed_to_import():
    reg = Registry(import_errors={"scenes.part9.broken": "Traceback ...\nNameError: name 'np' is not defined\n"})
    with pytest.raises(UnknownFigure, match="failed to import: scenes.part9.broken .*NameError"):
        reg.select(["part9/broken_fig"])


# --- 6. a stale registry index is not trusted -------------------------------------------------

def test_an_edited_index_is_dropped(tmp_path, monkeypatch):
    monkeypatch.setenv("PIPELINE_CACHE_DIR", str(tmp_path))
    code = textwrap.dedent("""
        import json, sys
        from pipeline.config import paths
        from pipeline.figures import discover
        reg = discover(lazy=True)
        print(json.dumps({k: s.title for k, s in reg.figures.items()}))
    """)
    env = dict(os.environ, PIPELINE_CACHE_DIR=str(tmp_path))
    first = json.loads(subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True,
                                      text=True, check=True).stdout)
    index = tmp_path / "registry-index.json"
    data = json.loads(index.read_text())
    data["figures"][0]["title"] = "A WRONG TITLE"
    index.write_text(json.dumps(data))
    again = json.loads(subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True,
                                      text=True, check=True).stdout)
    assert again == first


# --- 7. a built deck does not share files with figures/ ---------------------------------------

def test_deck_copies_figure_files(tmp_path):
    from pipeline.deck import build as deck_build

    src = tmp_path / "figures" / "step1.png"
    src.parent.mkdir()
    src.write_bytes(b"image")
    dst = tmp_path / "deck" / "img" / "step1.png"
    deck_build._copy(src, dst)
    assert not os.path.samefile(src, dst)
    src.write_bytes(b"edited")
    assert dst.read_bytes() == b"image"


# --- 8. smaller ones --------------------------------------------------------------------------

@pytest.mark.parametrize("flag,value,word", [("--spp", "0", "spp"), ("--width", "0", "width"),
                                             ("--width", "20000", "16384"), ("--spp", "262144", "65536")])
def test_render_overrides_are_bounded(flag, value, word):
    r = run_cli("build", "part1/euler_axis", "-q", "ci", flag, value)
    assert r.returncode == 2 and word in r.stderr


def test_a_read_only_output_folder_is_found_before_rendering(tmp_path):
    if os.geteuid() == 0:
        # root ignores permission bits: emulate the read-only folder with a file where the folder goes
        (tmp_path / "figures").write_text("not a folder")
    else:
        (tmp_path / "figures").mkdir(mode=0o500)
    with pytest.raises(OSError, match="cannot write"):
        Builder(TINY, root=tmp_path / "figures")  # before any scene is built or rendered


def test_temp_files_left_by_a_kill_are_removed(tmp_path):
    out = tmp_path / "figures"
    folder = out / TINY.key / "part9" / "x"
    folder.mkdir(parents=True)
    old = folder / ".step1.png.abc123.tmp.png"
    new = folder / ".step2.png.def456.tmp.png"
    for f in (old, new):
        f.write_bytes(b"half")
    past = time.time() - 3600
    os.utime(old, (past, past))
    Builder(TINY, root=out).build([spec(tmp_path, "other", small_stage)])
    assert not old.exists() and new.exists()  # a fresh one may belong to a build running right now


def test_clean_stale_prunes_removed_figures(tmp_path):
    out = tmp_path / "figures"
    keep, gone = spec(tmp_path, "keep", small_stage), spec(tmp_path, "gone", small_stage)
    Builder(TINY, root=out).build([keep, gone])
    from pipeline.executor import prune_stale

    removed = prune_stale({keep.id: keep}, root=out)
    assert [p.name for p in removed] == ["step1.png", "step1.exr"]
    assert not image_paths(TINY.key, gone.id, 0, out)["png"].exists()
    assert image_paths(TINY.key, keep.id, 0, out)["png"].exists()
    entries = json.loads((out / TINY.key / "manifest.json").read_text())["images"]
    assert set(entries) == {"part9/keep#1"}


def test_written_files_follow_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        import importlib

        importlib.reload(files)
        files.atomic_write_text(tmp_path / "m.json", "{}")
        assert (tmp_path / "m.json").stat().st_mode & 0o777 == 0o644
    finally:
        os.umask(old)
        importlib.reload(files)


def test_list_survives_an_ascii_stdout():
    r = run_cli("list", env={"PYTHONIOENCODING": "ascii"})
    assert r.returncode == 0 and "part1/euler_axis" in r.stdout


def test_a_source_edited_during_the_build_is_not_recorded_as_fresh(tmp_path, monkeypatch):
    """Source keys are taken when the build starts: an edit that lands while it renders (from code already
    imported) must leave the image stale for the next build."""
    out = tmp_path / "figures"
    first, second = spec(tmp_path, "first", small_stage), spec(tmp_path, "second", small_stage)
    b = Builder(TINY, root=out)
    real = b._render

    def render_then_edit(s, step, stage):
        timings = real(s, step, stage)
        if s.id == first.id:
            Path(second.source_file).write_text("# scene second, edited while the build ran\n")
        return timings

    monkeypatch.setattr(b, "_render", render_then_edit)
    b.build([first, second])
    cache.clear_memo()
    again = Builder(TINY, root=out)
    assert not again.manifest.fresh(cache.Manifest.image_id(second.id, 0), again.source_key(second), "source_key")
