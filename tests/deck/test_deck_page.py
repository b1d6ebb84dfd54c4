"""The HTML page: inline markup, layouts, figure markup, and that nothing would be fetched."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from pipeline.deck.page import FigureView, _Renderer, auto_layout, render_page
from pipeline.deck.slides import Text, parse_file


class Stats:
    def __init__(self):
        self.problems, self.equations, self.images, self.videos = [], 0, 0, 0


def inline(text: str):
    from pipeline.deck.slides import Slide

    r = _Renderer(lambda f: None, Stats())
    r.slide = Slide("slide", Text("S", [(0, 1)]), Path("part1.md"), 1, 1)
    return r.inline(Text(text, [(0, 7)])), r.stats


def test_inline_markup_and_escaping():
    out, stats = inline(r"**bold** and *it* and `c*d` and \$5 \* <script>&")
    assert "<strong>bold</strong>" in out and "<em>it</em>" in out and "<code>c*d</code>" in out
    assert "$5 * &lt;script&gt;&amp;" in out and not stats.problems


def test_inline_math_and_punctuation_stays_with_it():
    out, stats = inline(r"so $a^2 + b^2 = 1$. Then $q$")
    assert stats.equations == 2 and out.count("<math") == 2
    assert re.search(r'<span class="nw"><math[^>]*>.*?</math>\.</span>', out)


@pytest.mark.parametrize("text, message", [
    (r"unclosed $x", "inline math opened with $ is never closed"),
    (r"bad $\frac{1}{$ here", "LaTeX does not convert"),
    ("unclosed `code", "inline code opened with ` is never closed"),
])
def test_inline_problems(text, message):
    _, stats = inline(text)
    assert len(stats.problems) == 1 and message in stats.problems[0].message
    assert stats.problems[0].line == 7


def slides(tmp_path, text):
    p = tmp_path / "part1.md"
    p.write_text(text)
    problems = []
    return parse_file(p, problems), problems


def test_auto_layout(tmp_path):
    pf, _ = slides(tmp_path, """\
# P
## Short lead-in
A line.
![](part1/frames_2d)
## Bullets
- a
![](part1/frames_2d)
## Equation
$$x$$
![](part1/frames_2d)
## Text only
Hello.
## Forced {columns}
A line.
![](part1/frames_2d)
""")
    s = pf.slides[1:]
    assert [auto_layout(x) for x in s[:4]] == ["stack", "columns", "columns", "text"]
    assert s[4].layout == "columns"


def test_figure_markup_steps_video_and_counts(tmp_path):
    pf, problems = slides(tmp_path, """\
% Deck
% Author
# Part one
## Steps
![Cap](part1/a)
## Video
![](part1/b){video}
""")
    assert not problems

    def resolve(f):
        n = 3 if f.fig_id == "part1/a" else 2
        return FigureView([f"img/{f.fig_id}/step{k}.png" for k in range(1, n + 1)], 16 / 9, "T",
                          "video/part1/b.mp4" if f.video else None)

    page, stats = render_page([pf], resolve, preset="ci")
    assert stats.slides == 4 and stats.images == 3 + 1 and stats.videos == 1 and not stats.problems
    sec = re.findall(r'<section class="slide ([^"]*)"[^>]*data-steps="(\d+)"', page)
    assert sec == [("title", "1"), ("divider", "1"), ("layout-stack", "3"), ("layout-stack", "1")]
    assert page.count('class="step') == 3 and 'class="step last"' in page and page.count("<i></i>") == 3
    assert '<video src="video/part1/b.mp4" poster="img/part1/b/step2.png"' in page
    assert "<figcaption>Cap</figcaption>" in page
    assert re.findall(r'<span class="num">(\d+ / \d+)</span>', page) == ["1 / 4", "2 / 4", "3 / 4", "4 / 4"]
    assert '<meta name="deck:slides" content="4">' in page


def test_page_fetches_nothing_from_the_network(tmp_path):
    pf, _ = slides(tmp_path, "% D\n# P\n## S\n$x$ and ![x](part1/a)\n![](part1/a#1)\n")
    page, _ = render_page([pf], lambda f: FigureView(["img/part1/a/step1.png"], 16 / 9, "T"))
    refs = re.findall(r'(?:src|href)\s*=\s*"([^"]*)"', page) + re.findall(r"url\(([^)]*)\)", page)
    assert refs and all(not re.match(r"(?i)\s*['\"]?(https?:|//)", r) for r in refs), refs
    assert "<link" not in page and "import(" not in page and "fetch(" not in page
    assert "@font-face" in page  # fonts travel inside the page
