"""The deck build: bad input fails with file, slide and text and leaves nothing half-written;
good input builds through the figure cache, and a text-only rebuild renders nothing."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from pipeline import files
from pipeline.deck import DeckError, build_deck
from pipeline.deck.build import SLIDES, prepare

ROOT = Path(__file__).resolve().parents[2]
GOOD = """\
% Test deck
% Someone
# The part

## A figure
Lead-in with $a^2 + b^2 = 1$.
![](part1/half_angle)
"""


def write(folder: Path, text: str, name: str = "part1.md") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_text(text, encoding="utf-8")
    return folder


def out_with_old_deck(tmp_path: Path) -> Path:
    out = tmp_path / "deck"
    files.mark_owned(out, "slide deck")  # a deck the pipeline wrote earlier
    (out / "index.html").write_text("the previous deck")
    return out


def assert_untouched(out: Path) -> None:
    assert sorted(p.name for p in out.iterdir() if p.name != files.OWNER_MARKER) == ["index.html"]
    assert (out / "index.html").read_text() == "the previous deck"
    leftovers = [p.name for p in out.parent.iterdir() if p.name.startswith(".deck.")]
    assert leftovers == [], f"temporary folders left behind: {leftovers}"


@pytest.mark.parametrize("bad, line, message", [
    ("![](part1/half_angel)", 10, "unknown figure 'part1/half_angel'; did you mean part1/half_angle?"),
    ("![](part1/frames_2d#4)", 10, "part1/frames_2d has steps 1-3; there is no step 4"),
    ("![](part1/half_angle#2)", 10, "part1/half_angle has 1 step; there is no step 2"),
    ("![](part1/half_angle){video}", 10, "{video} needs two or more steps"),
    ("$$R = \\bmatirx a$$", 10, "LaTeX does not convert: unknown command \\bmatirx"),
    ("Inline $x^{2$ too.", 10, "LaTeX does not convert: unbalanced braces"),
])
def test_bad_input_fails_with_file_slide_and_text(tmp_path, bad, line, message):
    slides = write(tmp_path / "slides", GOOD + "\n## The broken slide\n" + bad + "\n")
    out = out_with_old_deck(tmp_path)
    with pytest.raises(DeckError) as info:
        build_deck("ci", out=out, slides_dir=slides, plain=True)
    text = str(info.value)
    assert f"part1.md:{line}:" in text and 'in slide "The broken slide"' in text
    shown = bad[bad.index("$"):bad.rindex("$") + 1] if bad.startswith("Inline") else bad  # the formula itself
    assert message in text and shown in text
    assert_untouched(out)


def test_all_problems_are_reported_at_once(tmp_path):
    slides = write(tmp_path / "slides", GOOD + "\n## One\n![](part9/nothing)\n\n## Two\n$\\nope$\n")
    with pytest.raises(DeckError) as info:
        build_deck("ci", out=tmp_path / "deck", slides_dir=slides, plain=True)
    assert len(info.value.problems) == 2
    assert not (tmp_path / "deck").exists()


def test_cli_reports_bad_input_and_exit_code(tmp_path):
    slides = write(tmp_path / "slides", GOOD + "\n## Broken\n![](part1/nope#1)\n")
    out = out_with_old_deck(tmp_path)
    res = subprocess.run([sys.executable, "-m", "pipeline", "deck", "-q", "ci", "--no-progress",
                          "--slides", str(slides), "--out", str(out)], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 1
    assert "part1.md:10:" in res.stderr and 'in slide "Broken"' in res.stderr and "![](part1/nope#1)" in res.stderr
    assert "nothing was written" in res.stderr
    assert_untouched(out)


def test_build_then_text_only_rebuild_renders_nothing(tmp_path):
    slides = write(tmp_path / "slides", GOOD)
    out = out_with_old_deck(tmp_path)
    first = build_deck("ci", out=out, slides_dir=slides, plain=True, log=lambda m: None)
    assert (out / "index.html").read_text().startswith("<!doctype html>")
    assert (out / "img" / "part1" / "half_angle" / "step1.png").stat().st_size > 0
    assert first.slides == 3 and first.equations == 1 and first.figures == 1
    write(slides, GOOD.replace("Lead-in", "A new lead-in"))
    again = build_deck("ci", out=out, slides_dir=slides, plain=True, log=lambda m: None)
    assert again.rendered == 0 and again.cached == 1 and again.videos_encoded == 0
    assert "A new lead-in" in (out / "index.html").read_text()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".deck.")] == []


def test_the_real_slides_are_valid():
    """scenes/part*.md: known figure ids and steps, LaTeX that converts (no rendering)."""
    prep = prepare("ci", SLIDES)
    assert [pf.part for pf in prep.part_files] == [1, 2, 3, 4]
    kinds = [s.kind for pf in prep.part_files for s in pf.slides]
    assert kinds[0] == "title" and kinds.count("divider") == 4
    assert prep.stats.equations > 200
    part1 = {f.fig_id for s in prep.part_files[0].slides for f in s.figures}
    assert {"part1/frames_2d", "part1/belt_trick", "part1/euler_axis", "part1/quaternion_sign"} <= part1


def test_damaged_pngs_sees_an_edit_even_after_a_file_was_verified(tmp_path, monkeypatch):
    """The deck re-hashes a PNG only when its size or mtime changed since it last matched; an edit
    (same size, new bytes) changes the mtime and is caught, and so is a missing file."""
    import os

    from pipeline.cache import Manifest
    from pipeline.deck import build

    monkeypatch.setattr(build, "VERIFIED", tmp_path / "verified.json")
    m = Manifest(tmp_path / "ci" / "manifest.json")
    png = tmp_path / "ci" / "part1" / "x" / "step1.png"
    png.parent.mkdir(parents=True)
    png.write_bytes(b"\x89PNG one")
    m.record("part1/x#1", {"files": {"png": "part1/x/step1.png"}, "key": "k"})
    assert build.damaged_pngs(m, ["part1/x#1"]) == []
    assert (tmp_path / "verified.json").is_file()
    assert build.damaged_pngs(m, ["part1/x#1"]) == []  # from the memo
    st = png.stat()
    png.write_bytes(b"\x89PNG two")  # same size, other bytes
    os.utime(png, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000))
    assert build.damaged_pngs(m, ["part1/x#1"]) == [str(png)]
    png.unlink()
    assert build.damaged_pngs(m, ["part1/x#1"]) == [str(png)]
    assert build.damaged_pngs(m, ["part1/unknown#1"]) == ["part1/unknown#1"]
