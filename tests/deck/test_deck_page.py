"""The HTML page: inline markup, layouts, figure markup, and that nothing would be fetched."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from pipeline.deck.mathml import to_mathml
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


def test_animation_markup_video_poster_controls_and_filmstrip(tmp_path):
    """An animation is one step of its slide: a looping <video> whose poster is its first frame,
    the video controls, and a filmstrip (shown only in print) of the frames with their t."""
    pf, problems = slides(tmp_path, """\
# Part one
## Motion
![](part2/x_motion)
""")
    assert not problems
    strip = [f"img/part2/x_motion/frame{k:03d}.png" for k in (0, 40, 79, 119)]
    times = [0.0, 40 / 119, 79 / 119, 1.0]

    def resolve(f):
        return FigureView(strip, 16 / 9, "T", "video/part2/x_motion.anim.mp4", animation=times)

    page, stats = render_page([pf], resolve, preset="ci")
    assert not stats.problems and stats.videos == 1 and stats.images == 4
    sec = re.findall(r'<section class="slide ([^"]*)"[^>]*data-steps="(\d+)"', page)
    assert sec[-1] == ("layout-stack", "1"), "the filmstrip's frames are not steps of the slide"
    fig = re.search(r'<figure class="fig anim".*?</figure>', page, flags=re.S).group(0)
    video = re.search(r"<video [^>]*>", fig).group(0)
    assert 'src="video/part2/x_motion.anim.mp4"' in video and 'poster="img/part2/x_motion/frame000.png"' in video
    assert " loop " in video and " muted " in video
    assert 'class="vplay"' in fig and 'class="vseek"' in fig
    cells = re.findall(r'<div><img src="([^"]+)"[^>]*><span>t = ([0-9.]+)</span></div>', fig)
    assert [c[0] for c in cells] == strip and [float(c[1]) for c in cells] == [0.0, 0.34, 0.66, 1.0]


def test_filmstrip_spreads_frames_evenly_keeping_first_and_last():
    from pipeline.deck.build import filmstrip

    frames = [0, 17, 34, 51, 68, 85, 102, 119]  # anim_ci: 8 of 120
    assert filmstrip(frames) == [0, 34, 85, 119]
    assert filmstrip(list(range(120))) == [0, 40, 79, 119]
    assert filmstrip([0, 5, 9], 4) == [0, 5, 9]
    six = filmstrip(list(range(120)), 6)
    gaps = [b - a for a, b in zip(six, six[1:], strict=False)]
    assert max(gaps) - min(gaps) <= 1


def test_page_fetches_nothing_from_the_network(tmp_path):
    pf, _ = slides(tmp_path, "% D\n# P\n## S\n$x$ and ![x](part1/a)\n![](part1/a#1)\n")
    page, _ = render_page([pf], lambda f: FigureView(["img/part1/a/step1.png"], 16 / 9, "T"))
    refs = re.findall(r'(?:src|href)\s*=\s*"([^"]*)"', page) + re.findall(r"url\(([^)]*)\)", page)
    assert refs and all(not re.match(r"(?i)\s*['\"]?(https?:|//)", r) for r in refs), refs
    assert "<link" not in page and "import(" not in page and "fetch(" not in page
    assert "@font-face" in page  # fonts travel inside the page


# -- wide equations -----------------------------------------------------------------------

@pytest.mark.parametrize("latex, pieces", [
    (r"a = b, \qquad c = d", ["a = b,", "c = d"]),
    (r"\phi = x, \qquad L = \frac{1}{2}\sqrt{K}, \qquad \Delta_n = \Delta + 2\pi n", 3),
    (r"\begin{cases} a \qquad b \end{cases}", 1),  # inside an environment: one piece
    (r"\left( a \qquad b \right) \qquad c", [r"\left( a \qquad b \right)", "c"]),
    (r"f(x) = {a \qquad b}", 1),  # inside braces
    (r"x \quad (\mathrm{mod}\ 2\pi)", 1),  # \quad is not a break
    (r"\qquad x", ["x"]),
])
def test_display_equations_break_at_top_level_qquad(latex, pieces):
    from pipeline.deck.page import split_display

    got = split_display(latex)
    if isinstance(pieces, int):
        assert len(got) == pieces
    else:
        assert got == pieces
    for piece in got:  # every piece converts on its own
        to_mathml(piece, display=True)


def test_a_split_equation_is_pieces_that_wrap(tmp_path):
    pf, _ = slides(tmp_path, "# P\n## S\n$$a = b, \\qquad c = d$$\n\n$$e = f$$\n")
    page, stats = render_page([pf], lambda f: None)
    assert re.search(r'<div class="eq split"><span class="eqp"><math[^>]*display="block"', page)
    assert page.count('class="eqp"') == 2 and stats.equations == 3
    css = (Path("pipeline/deck/assets/deck.css")).read_text()
    assert re.search(r"\.eq\.split\s*\{[^}]*flex-wrap:\s*wrap", css)


# -- colours ------------------------------------------------------------------------------

def test_contrast_ratio_matches_wcag():
    from pipeline.deck.page import contrast

    assert contrast("#000000", "#ffffff") == pytest.approx(21.0)
    assert contrast("#ffffff", "#ffffff") == pytest.approx(1.0)
    assert contrast("#777777", "#ffffff") == pytest.approx(4.48, abs=0.01)  # the well-known 4.48:1
    assert contrast("#0000ff", "#ffffff") == pytest.approx(8.59, abs=0.01)


def test_part_colours_read_as_text_on_the_page():
    """Part II's green was 3.1:1 on the page: every part's text colour is now >= 4.5:1, of the
    same hue, and a colour that already passed is left alone."""
    from pipeline.deck.page import PAGE_BG, contrast, part_accents, text_accent

    css = Path("pipeline/deck/assets/deck.css").read_text()
    assert re.search(r"--bg:\s*" + PAGE_BG, css)
    accents = part_accents()
    assert contrast(accents[2], PAGE_BG) < 4.5  # the defect
    for part, accent in accents.items():
        ink = text_accent(accent)
        assert contrast(ink, PAGE_BG) >= 4.5, part
        rgb, ink_rgb = [int(accent[i:i + 2], 16) for i in (1, 3, 5)], [int(ink[i:i + 2], 16) for i in (1, 3, 5)]
        k = max(ink_rgb) / max(rgb)
        assert all(abs(a * k - b) <= 2 for a, b in zip(rgb, ink_rgb, strict=True)), "same hue, only darker"
        if contrast(accent, PAGE_BG) >= 4.55:
            assert ink == accent


def test_text_in_part_colours_uses_the_ink_variant(tmp_path):
    pf, _ = slides(tmp_path, "% D\n# P\n## S\nx\n")
    pf.part = 2
    for s in pf.slides:
        s.part = 2
    page, _ = render_page([pf], lambda f: None)
    from pipeline.deck.page import part_accents, text_accent

    assert f"--accent-ink:{text_accent(part_accents()[2])}" in page
    assert f"--c-ink:{text_accent(part_accents()[2])}" in page
    css = Path("pipeline/deck/assets/deck.css").read_text()
    for rule in (r"footer \.part", r"\.divider \.kicker", r"\.title \.plan b", r"li::marker"):
        m = re.search(rule + r"\s*\{([^}]*)\}", css)
        assert m and re.search(r"color:\s*var\(--(accent|c)-ink", m.group(1)), rule


# -- the title slide's picture --------------------------------------------------------------

@pytest.mark.parametrize("preset", ["ci", "draft", "final"])
def test_hero_crop_hides_the_figure_title_and_caption(preset):
    """The overlay's own layout (pipeline.render.layout_overlay) is the oracle: the title box
    (with its "(3/3)") lies above the window, the caption below it."""
    from pipeline.deck.page import hero_crop
    from pipeline.presets import get_preset
    from pipeline.render import layout_overlay

    p = get_preset(preset)
    top, bottom = hero_crop(p.height)
    for title, caption in [
        ("Euler's theorem: one fixed axis n̂, one angle θ  (3/3)",
         "θ = 120° about n̂ = (1, 1, 2)/√6; grey: the identity frame"),
        ("Quaternion frames: gjpqy (12/12)", "a caption with (brackets), descenders gjpqy and √"),
    ]:
        items = layout_overlay((p.width, p.height), title=title, caption=caption)
        tbox = next(i.box for i in items if i.kind == "title")
        cbox = next(i.box for i in items if i.kind == "caption")
        assert tbox[3] <= top * p.height + 0.5, (preset, tbox, top * p.height)
        assert cbox[1] >= (1 - bottom) * p.height - 0.5, (preset, cbox, (1 - bottom) * p.height)
    assert top + bottom < 0.3  # most of the picture stays


def test_title_slide_picture_is_cropped_to_its_window(tmp_path):
    from pipeline.deck.page import hero_crop

    pf, _ = slides(tmp_path, "% Deck\n% Author\n% ![](part1/a#3)\n# P\n## S\nx\n")
    page, _ = render_page([pf], lambda f: FigureView(["img/part1/a/step3.png"], 16 / 9, "T"), preset="ci")
    top, bottom = hero_crop(180)
    m = re.search(r'<div class="hero" style="aspect-ratio:([\d.]+)"><img src="img/part1/a/step3.png" '
                  r'alt="T" style="margin-top:(-[\d.]+)%">', page)
    assert m, page[page.find("hero") - 50:page.find("hero") + 300]
    assert float(m.group(1)) == pytest.approx(16 / 9 / (1 - top - bottom), abs=1e-3)
    assert float(m.group(2)) == pytest.approx(-100 * top * 9 / 16, abs=1e-2)  # % of the width


# -- notes, video controls, handout count ---------------------------------------------------

def test_notes_controls_and_handout_pages(tmp_path):
    pf, problems = slides(tmp_path, """\
% Deck
% Author
# Part one
## Steps
![](part1/a)

::: notes
Say *this*, then $q'_0$.
- and this
:::
## Video
![](part1/b){video}
""")
    assert not problems

    def resolve(f):
        n = 3 if f.fig_id == "part1/a" else 2
        return FigureView([f"img/{f.fig_id}/step{k}.png" for k in range(1, n + 1)], 16 / 9, "T",
                          "video/part1/b.mp4" if f.video else None)

    page, stats = render_page([pf], resolve, preset="ci")
    notes = re.findall(r'<aside class="notes">(.*?)</aside>', page)
    assert len(notes) == 1 and "<em>this</em>" in notes[0] and "<math" in notes[0] and "<li>and this</li>" in notes[0]
    assert stats.notes == 1 and '<meta name="deck:notes" content="1">' in page
    # the notes sit in the slide's section, after its footer: hidden on the slide, read by the presenter view
    steps_section = re.search(r'<section[^>]*data-steps="3"[^>]*>(.*?)</section>', page).group(1)
    assert steps_section.index("</footer>") < steps_section.index('<aside class="notes">')
    assert re.search(r"\.slide aside\.notes\s*\{\s*display:\s*none", Path("pipeline/deck/assets/deck.css").read_text())
    # the video has controls: play/pause, a scrubber, the time, enlarge
    for cls in ("vplay", "vseek", "vtime", "vzoom"):
        assert f'class="{cls}"' in page
    # the handout prints a page per step: title, divider, 3 steps, the video once
    assert stats.handout_pages == 1 + 1 + 3 + 1
    assert '<meta name="deck:handout-pages" content="6">' in page
