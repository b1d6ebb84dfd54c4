"""The slide dialect: what parses into what, and what is refused (with file, line, slide, text)."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.deck.slides import (
    DeckError,
    Equation,
    FigureRef,
    ListBlock,
    Paragraph,
    Quote,
    parse_dir,
    parse_file,
    parse_steps,
)


def parse(tmp_path: Path, text: str, name: str = "part1.md"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    problems = []
    pf = parse_file(p, problems)
    return pf, problems


def test_title_divider_and_slides(tmp_path):
    pf, problems = parse(tmp_path, """\
% Visualizing Quaternions
% Andrew J. Hanson
% SIGGRAPH 2001
% ![](part1/euler_axis#3)

# Fundamentals of Quaternions

- Motivation

## Motivation

Quaternions are
everywhere.

## Second {columns}
Text.
""")
    assert problems == []
    kinds = [s.kind for s in pf.slides]
    assert kinds == ["title", "divider", "slide", "slide"]
    title, divider, s1, s2 = pf.slides
    assert title.title.text == "Visualizing Quaternions"
    assert title.lines == ["Andrew J. Hanson", "SIGGRAPH 2001"]
    assert title.figures[0].fig_id == "part1/euler_axis" and title.figures[0].steps == [3]
    assert divider.title.text == "Fundamentals of Quaternions" and isinstance(divider.blocks[0], ListBlock)
    assert isinstance(s1.blocks[0], Paragraph) and s1.blocks[0].text.text == "Quaternions are everywhere."
    assert s1.line == 10 and s1.blocks[0].text.line_at(len("Quaternions are ")) == 13
    assert s2.layout == "columns" and pf.part == 1


def test_lists_nested_ordered_and_items_with_equations(tmp_path):
    pf, problems = parse(tmp_path, """\
# P

## Lists
- one
  continued
  - sub a
  - sub b
- two

  $$x^2$$

  after the equation
1. first
2. second
Paragraph after.
""")
    assert problems == []
    blocks = pf.slides[1].blocks
    bullets, numbers = blocks[0], blocks[1]
    assert isinstance(bullets, ListBlock) and not bullets.ordered
    one, two = bullets.items
    assert one.text.text == "one continued"
    assert [i.text.text for i in one.children[0].items] == ["sub a", "sub b"]
    assert isinstance(two.children[0], Equation) and two.children[0].latex == "x^2"
    assert isinstance(two.children[1], Paragraph) and two.children[1].text.text == "after the equation"
    # an unindented line right after an item is a lazy continuation (as in Markdown)
    assert numbers.ordered and [i.text.text for i in numbers.items] == ["first", "second Paragraph after."]


def test_display_math_quotes_and_comments(tmp_path):
    pf, problems = parse(tmp_path, """\
<!-- a comment
spanning lines -->
# P

## Maths
$$
R_2(\\theta) =
\\begin{bmatrix} a & b \\end{bmatrix}
$$
> key idea
> on two lines

<!-- ![](part1/euler_axis) -->
$$q$$
""")
    assert problems == []
    eq, quote, eq2 = pf.slides[1].blocks
    assert isinstance(eq, Equation) and eq.line == 6 and "bmatrix" in eq.latex and not eq.latex.endswith("$$")
    assert isinstance(quote, Quote) and quote.paragraphs[0].text == "key idea on two lines"
    assert isinstance(eq2, Equation) and eq2.latex == "q" and eq2.line == 14


def test_figure_references(tmp_path):
    pf, problems = parse(tmp_path, """\
# P

## Figures
![A caption with $x$](part1/frames_2d)
![](part1/frames_2d#2)
![](part1/belt_trick#1-3)
![](part1/belt_trick#1,3,6){video}
![](part1/belt_trick){video hold=1.5 fade=0.25}
""")
    assert problems == []
    f = pf.slides[1].figures
    assert [x.steps for x in f] == [None, [2], [1, 2, 3], [1, 3, 6], None]
    assert f[0].caption.text == "A caption with $x$" and not f[0].video
    assert f[3].video and f[4].video and (f[4].hold, f[4].fade) == (1.5, 0.25)
    assert all(isinstance(x, FigureRef) for x in f) and f[2].line == 6


@pytest.mark.parametrize("line, message", [
    ("![](part1/x#0)", "steps count from 1"),
    ("![](part1/x#3-1)", "ranges go up"),
    ("![](part1/x#a)", "bad step list"),
    ("![](part1/x#1,1)", "repeats a step"),
    ("![](part1/x){loop}", "unknown figure option"),
    ("![](part1/x){video hold=x}", "needs seconds"),
    ("![](part1/x){hold=1}", "only apply to {video}"),
    ("![](part1/x) trailing", "alone on its line"),
    ("![](part1/a b)", "bad figure reference"),
])
def test_bad_figure_lines(tmp_path, line, message):
    _, problems = parse(tmp_path, f"# P\n\n## S\n{line}\n")
    assert len(problems) == 1, problems
    p = problems[0]
    assert message in p.message and p.line == 4 and p.slide == "S" and line in p.text


@pytest.mark.parametrize("text, line, message", [
    ("Intro\n# P\n## S\nx\n", 1, "text before the first heading"),
    ("# P\n## S\n### Sub\n", 3, "headings are not used"),
    ("# P\n## S {wide}\nx\n", 2, "unknown layout"),
    ("# P\n## S\n$$ x\n", 3, "never closed"),
    ("# P\n## S\n", 2, "the slide is empty"),
    ("## S\nx\n# P\n", 3, "divider heading must come before"),
    ("# P\n## S\nx\n# Q\n", 4, "a second '# ' heading"),
    ("# P\n# Q\n", 2, "a second '# ' heading"),
    ("## S\nx\n", 1, "before the part's '# ' divider"),
    ("# P\n![](part1/x)\n", 2, "not on the divider"),
])
def test_structure_errors(tmp_path, text, line, message):
    _, problems = parse(tmp_path, text)
    assert any(message in p.message and p.line == line for p in problems), problems


def test_problem_text_names_file_line_slide(tmp_path):
    _, problems = parse(tmp_path, "# P\n\n## Frames\n![](part1/x#0)\n")
    s = str(problems[0])
    assert "part1.md:4" in s and 'in slide "Frames"' in s and "![](part1/x#0)" in s


def test_parse_steps():
    assert parse_steps("4") == [4]
    assert parse_steps("2-4,7") == [2, 3, 4, 7]
    with pytest.raises(ValueError):
        parse_steps("")


def test_parse_dir_orders_parts_and_rejects_two_title_blocks(tmp_path):
    (tmp_path / "part2.md").write_text("% Again\n# Two\n## S\nx\n")
    (tmp_path / "part10.md").write_text("# Ten\n## S\nx\n")
    (tmp_path / "part1.md").write_text("% Deck\n# One\n## S\nx\n")
    (tmp_path / "notes.md").write_text("ignored")
    parts, problems = parse_dir(tmp_path)
    assert [p.part for p in parts] == [1, 2, 10]
    assert len(problems) == 1 and "second '%' title block" in problems[0].message
    only, _ = parse_dir(tmp_path, [2])
    assert [p.part for p in only] == [2]
    with pytest.raises(DeckError, match="no slide file for part 5"):
        parse_dir(tmp_path, [5])
    with pytest.raises(DeckError, match="no slide files"):
        parse_dir(tmp_path / "nowhere")


def test_speaker_notes(tmp_path):
    pf, problems = parse(tmp_path, """\
% Deck
% Author

::: notes
Welcome everyone.
:::

# Part

::: {.notes}
For the divider.
:::

## A slide
Visible text.

::: notes
First paragraph
goes on.

- a point
  continued
- another
1. numbered

Last words with $q'_0$.
:::
More visible text.
""")
    assert problems == []
    title, divider, slide = pf.slides
    assert [type(b).__name__ for b in slide.blocks] == ["Paragraph", "Paragraph"]
    assert [b.text.text for b in slide.blocks] == ["Visible text.", "More visible text."]
    assert title.notes[0].blocks[0].text.text == "Welcome everyone." and title.notes[0].line == 4
    assert divider.notes[0].blocks[0].text.text == "For the divider."
    (notes,) = slide.notes
    kinds = [type(b).__name__ for b in notes.blocks]
    assert kinds == ["Paragraph", "ListBlock", "ListBlock", "Paragraph"]
    para, bullets, numbers, last = notes.blocks
    assert para.text.text == "First paragraph goes on." and para.text.line_at(len("First paragraph ")) == 19
    assert [i.text.text for i in bullets.items] == ["a point continued", "another"] and not bullets.ordered
    assert numbers.ordered and numbers.items[0].text.text == "numbered"
    assert last.text.text == "Last words with $q'_0$."


@pytest.mark.parametrize("text, line, message", [
    ("# P\n## S\nx\n::: notes\nnever closed\n## T\ny\n", 4, "never closed"),
    ("# P\n## S\nx\n::: warning\nhm\n:::\n", 4, "unknown ':::' block"),
    ("::: notes\nbefore anything\n:::\n# P\n## S\nx\n", 1, "speaker notes go under"),
])
def test_bad_speaker_notes(tmp_path, text, line, message):
    _, problems = parse(tmp_path, text)
    assert problems and problems[0].line == line and message in problems[0].message, problems
