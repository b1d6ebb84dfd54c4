"""The deck in a real browser (headless Chromium), its PDF and its handout.

Builds a deck with the cheap `ci` figures into a temporary folder: the real scenes/part1.md,
and as "Part II" four real slides of Parts II-IV (their figures swapped for a Part I one, so
nothing else renders) that carry the constructs issue 20 found broken: the wide equations
of slides 46 and 64, the |q| = 1 and q'_0 of slide 57, the underbraces of slide 71.  Then it
opens index.html from file:// and checks what a viewer sees at 1920x1080, 1280x720 and on a
390x844 phone: every image and video loaded, equations laid out as MathML, keys, swipes,
video controls, enlarged figures, the overview, go-to, help, blackout, the progress bar, and
the presenter view kept in step with the deck in a second tab.

On CI (CI set) a missing Chromium fails this test; locally it is skipped with the install hint.
"""

from __future__ import annotations

import io
import os
import re
import time
from pathlib import Path

import pytest

from pipeline.deck.chromium import INSTALL_HINT, Browser, find_chromium
from pipeline.deck.page import contrast

ROOT = Path(__file__).resolve().parents[2]
SCENES = ROOT / "scenes"
BORROWED = [  # (file, slide title): the slides of the real deck where the defects were seen
    ("part2.md", "Pairs of frames"),  # slide 46: a wide slerp equation beside a figure
    ("part3.md", "The quaternion Frenet equations"),  # slide 57: q_0', |q| = 1
    ("part3.md", "Closing the frame at least cost"),  # slide 64: three formulas on one line
    ("part4.md", "The Clifford algebra Cl(p, q)"),  # slide 71: two underbraces
    ("part4.md", "Two reflections make a rotation"),  # an animation (kept: anim_ci, 8 frames of 320x180)
]
STAND_IN = "![](part1/frames_2d#1)"
ANIMATION = "part4/two_reflections_motion"  # the one animation the test deck renders; other animations are dropped
# One real figure per part for the 3D views (step 1 only, at ci): kept on its borrowed slide as `#1`.
MODELS = {1: "part1/frames_2d", 2: "part2/frame_pairs", 3: "part3/optimal_closed_framing", 4: "part4/two_reflections"}
SIZES = {"1920x1080": (1920, 1080, False), "1280x720": (1280, 720, False), "phone": (390, 844, True)}


def borrowed_slide(file: str, title: str) -> str:
    """The Markdown of one real slide, its figures replaced by a cheap Part I figure (ANIMATION kept,
    other animations dropped, the figures of MODELS kept at step 1)."""
    text = (SCENES / file).read_text(encoding="utf-8")
    m = re.search(rf"^## {re.escape(title)}\s*$(.*?)(?=^## |\Z)", text, flags=re.M | re.S)
    assert m, f"slide {title!r} is no longer in scenes/{file}"

    def swap(fig: re.Match) -> str:
        ref = fig.group(1)
        if ref == ANIMATION:
            return fig.group(0)
        if ref in MODELS.values():
            return f"![]({ref}#1)"
        return "" if ref.endswith("_motion") else STAND_IN

    body = re.sub(r"^!\[[^\]]*\]\(([^)#]*)[^)]*\)(\{[^}]*\})?[ \t]*$", swap, m.group(1), flags=re.M)
    return f"## {title}\n{body.rstrip()}\n\n"


@pytest.fixture(scope="module")
def chromium():
    exe = find_chromium()
    if exe is None:
        msg = f"the deck's browser test needs Chromium: {INSTALL_HINT}"
        if os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)
    return exe


@pytest.fixture(scope="module")
def deck(chromium, tmp_path_factory):
    from pipeline.deck import build_deck

    slides = tmp_path_factory.mktemp("slides")
    part1 = (SCENES / "part1.md").read_text(encoding="utf-8")  # Part I whole, but for its animations
    part1 = re.sub(r"^!\[[^\]]*\]\((part\d/\w+_motion)\)[ \t]*$",
                   lambda m: m.group(0) if m.group(1) == ANIMATION else "", part1, flags=re.M)
    (slides / "part1.md").write_text(part1, encoding="utf-8")
    borrowed = "".join(borrowed_slide(f, t) for f, t in BORROWED)
    (slides / "part2.md").write_text("# Borrowed from Parts II to IV\n\n" + borrowed, encoding="utf-8")
    out = tmp_path_factory.mktemp("deck") / "deck"
    return build_deck("ci", out=out, slides_dir=slides, pdf=True, handout=True, plain=True, log=lambda m: None,
                      view3d=set(MODELS.values()))


@pytest.fixture(scope="module")
def browser(chromium):
    with Browser(chromium) as b:
        yield b


@pytest.fixture(scope="module")
def main_page(deck, browser):
    p = browser.open(deck.out / "index.html", 1280, 720)
    p.wait_for("window.deck && window.deck.ready", timeout=60)
    return p


@pytest.fixture
def page(main_page):
    return main_page.front()  # tests open other tabs; a tab in the background is not painted


def ready(p) -> None:
    p.wait_for("window.deck && window.deck.ready", timeout=60)
    p.wait_for("Array.prototype.every.call(document.images, i => i.complete)", timeout=60)


def slide_titled(page, title: str) -> int:
    k = page.eval(f"deck.slides.findIndex(s => (s.querySelector('h2') || {{}}).textContent === {title!r})")
    assert k >= 0, title
    return k


def fig_slide(page, fig_id: str) -> int:
    return page.eval(f"deck.slides.findIndex(s => s.querySelector('[data-figure=\"{fig_id}\"]'))")


def go(page, k: int, step=0) -> None:
    page.eval(f"deck.go({k}, {step!r})" if isinstance(step, int) else f"deck.go({k}, 'last')")
    page.frame()


# -- what was already there: PDF, loading, MathML, keys ------------------------------------

def test_pdf_has_one_page_per_slide(deck):
    from pypdf import PdfReader

    reader = PdfReader(str(deck.out / "deck.pdf"))
    assert len(reader.pages) == deck.slides == deck.pdf_pages
    handout = PdfReader(str(deck.out / "deck-handout.pdf"))  # build_deck(handout=True): every step a page
    assert len(handout.pages) == deck.handout_pages > deck.slides
    for pg in reader.pages:
        w, h = float(pg.mediabox.width), float(pg.mediabox.height)
        assert abs(w / h - 16 / 9) < 1e-3


def test_every_image_and_video_loaded(page, deck):
    page.wait_for("Array.prototype.every.call(document.images, i => i.complete)", timeout=60)
    bad = page.eval("Array.prototype.filter.call(document.images, i => !(i.naturalWidth > 0)).map(i => i.src)")
    assert bad == []
    assert page.eval("document.querySelectorAll('#stage img').length") == deck.images > 15
    n_videos = page.eval("document.querySelectorAll('video').length")
    assert n_videos == deck.videos >= 1
    page.wait_for("Array.prototype.every.call(document.querySelectorAll('video'), v => v.readyState >= 1)",
                  timeout=30)
    assert page.eval("Array.prototype.every.call(document.querySelectorAll('video'), v => v.videoWidth > 0)")


def test_equations_render_as_mathml(page, deck):
    info = page.eval("""(() => {
        const maths = Array.from(document.querySelectorAll('math'));
        let zero = 0, notMath = 0;
        for (const s of deck.slides) {
            s.classList.add('measure');
            for (const m of s.querySelectorAll('math')) {
                if (m.closest('aside.notes')) continue;  // speaker notes: presenter view only
                const r = m.getBoundingClientRect();
                if (!(r.width > 0 && r.height > 0)) zero++;
                if (!getComputedStyle(m).display.includes('math')) notMath++;
            }
            s.classList.remove('measure');
        }
        return {count: maths.length, zero, notMath,
                errors: document.querySelectorAll('.math-error, merror').length,
                raw: maths.filter(m => m.textContent.includes('\\\\')).length,
                meta: +document.querySelector('meta[name="deck:equations"]').content};
    })()""")
    assert info["count"] == info["meta"] == deck.equations > 100
    assert info["errors"] == 0 and info["raw"] == 0
    assert info["zero"] == 0, "some equations have no size"
    assert info["notMath"] == 0, "some equations are not laid out as MathML"


def test_keys_move_through_steps_then_slides(page, deck):
    page.eval("deck.go(0, 0)")
    page.key("ArrowRight")
    assert page.eval("[deck.index, deck.step]") == [1, 0]
    page.key(" ")
    page.key("PageDown")
    assert page.eval("deck.index") == 3
    page.key("PageUp")
    page.key("ArrowLeft")
    assert page.eval("deck.index") == 1
    page.key("End")
    assert page.eval("deck.index") == deck.slides - 1
    page.key("Home")
    assert page.eval("[deck.index, deck.step]") == [0, 0]

    k = fig_slide(page, "part1/frames_2d")
    assert k > 0 and page.eval(f"+deck.slides[{k}].dataset.steps") == 3
    page.eval(f"deck.go({k - 1}, 'last')")
    page.key("ArrowRight")
    shown = ("Array.from(deck.slides[deck.index].querySelectorAll('img.step'))"
             ".findIndex(i => i.classList.contains('on'))")
    assert page.eval("[deck.index, deck.step]") == [k, 0] and page.eval(shown) == 0
    page.key("ArrowRight")
    assert page.eval("[deck.index, deck.step]") == [k, 1] and page.eval(shown) == 1
    page.key("ArrowRight")
    page.key("ArrowRight")
    assert page.eval("[deck.index, deck.step]") == [k + 1, 0]
    page.key("ArrowLeft")
    assert page.eval("[deck.index, deck.step]") == [k, 2] and page.eval(shown) == 2
    assert page.eval("location.hash") == f"#{k + 1}.3"


def test_slide_numbers_title_and_dividers(page, deck):
    nums = page.eval("deck.slides.map(s => s.querySelector('footer .num').textContent)")
    assert nums == [f"{i} / {deck.slides}" for i in range(1, deck.slides + 1)]
    kinds = page.eval("deck.slides.map(s => s.classList.contains('title') ? 't' : "
                      "s.classList.contains('divider') ? 'd' : 's').join('')")
    assert kinds.startswith("td") and kinds.count("d") == 2
    assert "Visualizing Quaternions" in page.eval("deck.slides[0].textContent")


def test_slides_are_16_9_at_any_window_size(page):
    for w, h in ((1000, 1000), (1920, 1080), (800, 400)):
        page.set_viewport(w, h)
        page.frame()
        r = page.eval("(() => { const b = deck.slides[deck.index].getBoundingClientRect(); "
                      "return [b.left, b.top, b.width, b.height]; })()")
        assert abs(r[2] / r[3] - 16 / 9) < 0.01
        assert r[0] >= -0.5 and r[1] >= -0.5 and r[0] + r[2] <= w + 0.5 and r[1] + r[3] <= h + 0.5
        assert abs(r[2] - w) < 1 or abs(r[3] - h) < 1  # as large as the window allows
    page.set_viewport(1280, 720)
    page.frame()


def test_nothing_fetched_from_the_network(page, deck):
    urls = page.requests()
    assert any(u.endswith("index.html") for u in urls) and any(u.endswith(".png") for u in urls)
    assert all(u.startswith(("file:", "data:")) for u in urls), [u for u in urls if not u.startswith("file:")]


# -- defect 1: phones ---------------------------------------------------------------------

@pytest.fixture(scope="module")
def phone_page(deck, browser):
    p = browser.open(deck.out / "index.html", 390, 844, mobile=True)
    ready(p)
    return p


@pytest.fixture
def phone(phone_page):
    return phone_page.front()


def test_phone_shows_the_slide_stacked_and_readable(phone):
    """390x844 with a phone's viewport: the slide fills the screen (it used to widen the page
    to 1280 px and land below it), figure above the text, body text >= 16 px, nothing wider
    than the screen."""
    assert phone.eval("[innerWidth, document.documentElement.clientWidth]") == [390, 390]
    columns = phone.eval("deck.slides.findIndex(s => s.classList.contains('layout-columns'))")
    text_only = phone.eval("deck.slides.findIndex(s => s.classList.contains('layout-text'))")
    for k in (0, 1, columns, text_only, fig_slide(phone, "part1/frames_2d")):
        go(phone, k)
        info = phone.eval("""(() => {
            const s = deck.slides[deck.index], r = s.getBoundingClientRect();
            const text = Array.from(s.querySelectorAll('.content p, .content li, .title .line, .plan div'));
            const sizes = text.map(t => parseFloat(getComputedStyle(t).fontSize) * t.getBoundingClientRect().width
                                        / t.offsetWidth);
            const fig = s.querySelector('.fig .frames'), content = s.querySelector('.body > .content');
            const h = s.querySelector('h1, h2').getBoundingClientRect();
            return {rect: [r.left, r.top, r.width, r.height], scrollW: s.scrollWidth, clientW: s.clientWidth,
                    minText: Math.min(...sizes), heading: [h.top, h.bottom],
                    fig: fig && [fig.getBoundingClientRect().width, fig.getBoundingClientRect().bottom],
                    contentTop: content && content.getBoundingClientRect().top};
        })()""")
        assert info["rect"] == [0, 0, 390, 844], k
        assert info["scrollW"] <= info["clientW"], f"slide {k + 1} is wider than the phone"
        assert info["minText"] >= 16, f"slide {k + 1}: text at {info['minText']:.1f} px"
        assert 0 <= info["heading"][0] and info["heading"][1] <= 844
        if info["fig"] and k != 0:
            assert info["fig"][0] >= 0.9 * 358, "the figure should take the screen's width"
            assert info["fig"][1] <= info["contentTop"] + 1, "figure above the text"


def test_phone_swipes_move_and_scrolling_does_not(phone):
    go(phone, 3)
    phone.swipe(330, 500, 60, 520)
    assert phone.wait_for("deck.index === 4 || deck.step === 1", timeout=5)
    state = phone.eval("[deck.index, deck.step]")
    phone.swipe(60, 500, 330, 510)
    phone.wait_for(f"deck.index !== {state[0]} || deck.step !== {state[1]}", timeout=5)
    assert phone.eval("[deck.index, deck.step]") == [3, 0]
    phone.swipe(200, 700, 205, 200)  # an upward drag scrolls, it does not turn the page
    phone.frame()
    assert phone.eval("[deck.index, deck.step]") == [3, 0]


# -- defect 2: one wide equation ------------------------------------------------------------

FONT_REPORT = """(() => {
    const s = deck.slides[deck.index], c = s.querySelector('.body > .content');
    const text = Array.from(c.querySelectorAll(':scope > p, :scope > ul > li, :scope > ol > li'));
    return {sizes: text.map(t => parseFloat(getComputedStyle(t).fontSize)),
            eqs: Array.from(c.querySelectorAll('.eq')).map(e => [e.scrollWidth, e.clientWidth,
                 e.classList.contains('scroll')]),
            overflow: c.scrollHeight - c.clientHeight};
})()"""


def test_a_wide_equation_does_not_shrink_its_column(page):
    """Slides 46 and 64 of the real deck: the text stays at the column's 25 px (it fell to
    15-16 px), the equation wraps at its \\qquad gaps or scales, and fits."""
    for title in ("Pairs of frames", "Closing the frame at least cost"):
        go(page, slide_titled(page, title))
        info = page.eval(FONT_REPORT)
        assert info["sizes"] and min(info["sizes"]) >= 24.9, (title, info["sizes"])
        assert info["eqs"] and all(sw <= cw + 1 and not scroll for sw, cw, scroll in info["eqs"]), info["eqs"]
        assert info["overflow"] <= 1


def test_text_shrinks_only_where_it_does_not_fit(page, deck):
    """On every slide: a column set below its full size would overflow at full size."""
    shrunk = page.eval("""(() => {
        const out = [];
        deck.slides.forEach((s, i) => {
            for (const c of s.querySelectorAll('.body > .content')) {
                if (!c.style.fontSize) continue;
                s.classList.add('measure');
                const keep = c.style.fontSize, eqs = Array.from(c.querySelectorAll('.eq'));
                const eqKeep = eqs.map(e => e.style.fontSize);
                c.style.fontSize = '';
                eqs.forEach(e => { e.style.fontSize = '50%'; });  // equations as small as allowed
                const over = c.scrollHeight > c.clientHeight + 1;
                c.style.fontSize = keep;
                eqs.forEach((e, j) => { e.style.fontSize = eqKeep[j]; });
                s.classList.remove('measure');
                out.push([i + 1, over]);
            }
        });
        return out;
    })()""")
    assert all(over for _, over in shrunk), [n for n, over in shrunk if not over]


# -- defect 3: MathML, as laid out ----------------------------------------------------------

def rects(page, js: str):
    return page.eval(f"(() => {{ {js} }})()")


def test_underbraces_span_their_terms(page, tmp_path):
    """Slide 71: each brace spans exactly its `+1, ..., +1` (it was drawn one term off)."""
    go(page, slide_titled(page, "The Clifford algebra Cl(p, q)"))
    braces = rects(page, """
        const out = [];
        for (const mo of deck.slides[deck.index].querySelectorAll('munder > mo:nth-child(2)')) {
            if (mo.textContent !== '\\u23DF') continue;
            const b = mo.previousElementSibling.getBoundingClientRect(), r = mo.getBoundingClientRect();
            out.push({base: [b.left, b.right, b.bottom], brace: [r.left, r.right, r.top, r.bottom]});
        }
        return out;""")
    assert len(braces) == 2
    from PIL import Image

    for b in braces:
        (bl, br, _), (ml, mr, mt, mb) = b["base"], b["brace"]
        assert abs(ml - bl) <= 1.5 and abs(mr - br) <= 1.5, b
        # and the ink: dark pixels under the first and the last term of the base
        png = page.screenshot(clip=(bl - 4, mt, br - bl + 8, mb - mt + 2))
        im = Image.open(io.BytesIO(png)).convert("L")
        cols = [x for x in range(im.width) if any(im.getpixel((x, y)) < 110 for y in range(im.height))]
        assert cols, "no brace drawn"
        left, right = cols[0] - 4, cols[-1] - 4  # back to the base's coordinates
        assert left <= 6 and right >= (br - bl) - 6, (left, right, br - bl)


def test_primes_vectors_and_bars_are_spaced_like_tex(page):
    go(page, slide_titled(page, "The quaternion Frenet equations"))
    info = rects(page, """
        const s = deck.slides[deck.index], out = {subsup: [], bars: []};
        for (const m of s.querySelectorAll('msubsup')) {
            const [base, sub, sup] = m.children;
            if (!sup.textContent.includes('\\u2032')) continue;
            out.subsup.push([base.getBoundingClientRect().right, sub.getBoundingClientRect().left,
                             sup.getBoundingClientRect().left]);
        }
        for (const m of s.querySelectorAll('math')) {
            const mos = Array.from(m.querySelectorAll('mo')).filter(o => o.textContent === '|');
            for (let i = 0; i + 1 < mos.length; i += 2) {
                const a = mos[i], b = mos[i + 1], inner = a.nextElementSibling;
                out.bars.push([a.getBoundingClientRect().right, inner.getBoundingClientRect().left,
                               inner.getBoundingClientRect().right, b.getBoundingClientRect().left,
                               b.getBoundingClientRect().right, b.nextElementSibling ?
                               b.nextElementSibling.getBoundingClientRect().left : null]);
            }
        }
        return out;""")
    assert len(info["subsup"]) >= 4  # q_0' ... q_3' in the matrix equation
    for base_right, sub_left, sup_left in info["subsup"]:
        assert abs(sub_left - base_right) < 1.5, "the subscript sits against the letter, under the prime"
        assert abs(sup_left - base_right) < 1.5
    assert info["bars"], "no |q| on the slide"
    for a_right, in_left, in_right, b_left, b_right, nxt in info["bars"]:
        assert abs((in_left - a_right) - (b_left - in_right)) < 1.0, "both bars hug their argument alike"
        assert b_left - in_right < 2.0, "no operator space before the closing bar"
        if nxt is not None:
            assert nxt - b_right > 3.0, "the = after |q| keeps its space"

    k = page.eval("deck.slides.findIndex(s => Array.from(s.querySelectorAll('mover')).some("
                  "m => m.lastElementChild.textContent === '\\u2192'))")
    assert k >= 0
    go(page, k)
    arrows = rects(page, """
        return Array.from(deck.slides[deck.index].querySelectorAll('mover')).filter(
            m => m.lastElementChild.textContent === '\\u2192').map(m => [
            m.firstElementChild.getBoundingClientRect().width, m.lastElementChild.getBoundingClientRect().width,
            parseFloat(getComputedStyle(m.lastElementChild).fontSize) / parseFloat(getComputedStyle(m).fontSize)]);""")
    assert arrows
    for base_w, arrow_w, size in arrows:
        assert arrow_w <= 1.25 * base_w, "\\vec is a small arrow, not stretched past its letter"
        assert size < 0.8


# -- defect 4: figures in two columns ------------------------------------------------------

def test_two_column_figures_are_large_top_aligned_and_enlarge(page):
    info = page.eval("""deck.slides.map((s, i) => {
        if (!s.classList.contains('layout-columns')) return null;
        s.classList.add('measure');
        const all = Array.from(s.querySelectorAll('.frames')).map(e => e.getBoundingClientRect());
        const f = all[0], c = s.querySelector('.body > .content');
        const t = c.getBoundingClientRect(), sl = s.getBoundingClientRect();
        s.classList.remove('measure');
        return [i, all.reduce((a, r) => a + r.width * r.height, 0) / (sl.width * sl.height), f.top - t.top, f.width];
    }).filter(x => x)""")
    assert len(info) >= 8
    areas = sorted(a for _, a, _, _ in info)
    # was 609x342, 22.6% of the slide, on every one; now the figure takes what the text leaves
    # (a slide whose equation needs a wide column keeps that size).  Median measured 0.30 on the
    # deck of the first version, 0.26 after Part I gained three text-heavier figure slides.  A
    # slide with two figures (a still and its animation) is judged by the area they take together.
    assert areas[0] >= 0.225 and areas[len(areas) // 2] >= 0.25, areas
    assert all(abs(dy) <= 2 for _, _, dy, _ in info), "figures sit at the top, level with the text"

    k = fig_slide(page, "part1/frames_2d")
    go(page, k, 1)
    r = page.eval("(() => { const b = deck.slides[deck.index].querySelector('.frames').getBoundingClientRect();"
                  " return [b.left + b.width / 2, b.top + b.height / 2]; })()")
    page.click(*r)
    page.frame()
    z = page.eval("""(() => { const z = document.getElementById('zoom'), im = z.querySelector('img');
        const r = im.getBoundingClientRect();
        return [z.classList.contains('open'), im.getAttribute('src'), r.width, r.height, deck.index, deck.step];
    })()""")
    assert z[0] and z[1].endswith("frames_2d/step2.png") and [z[4], z[5]] == [k, 1], z
    assert z[2] >= 0.9 * 1280 * 0.96 or z[3] >= 0.9 * 720 * 0.88, "enlarged to the screen"
    page.key("ArrowRight")
    page.frame()
    assert page.eval("document.querySelector('#zoom img').getAttribute('src')").endswith("step3.png")
    page.key("Escape")
    assert not page.eval("document.getElementById('zoom').classList.contains('open')")
    assert page.eval("[deck.index, deck.step]") == [k, 2]


# -- defect 5: video controls ---------------------------------------------------------------

def test_video_plays_pauses_and_scrubs(page):
    k = fig_slide(page, "part1/belt_trick")
    go(page, k)
    page.wait_for("(() => { const v = deck.slides[deck.index].querySelector('video'); "
                  "return v && !v.paused && v.currentTime > 0.2; })()", timeout=20)
    button = page.eval("(() => { const b = deck.slides[deck.index].querySelector('.vplay').getBoundingClientRect();"
                       " return [b.left + b.width / 2, b.top + b.height / 2]; })()")
    page.click(*button)
    page.wait_for("deck.slides[deck.index].querySelector('video').paused", timeout=5)
    assert page.eval("[deck.index, deck.step]") == [k, 0], "a click on the controls does not turn the page"
    t = page.eval("deck.slides[deck.index].querySelector('video').currentTime")
    page.eval("new Promise(r => setTimeout(r, 400))")
    assert page.eval("deck.slides[deck.index].querySelector('video').currentTime") == t, "paused means paused"
    # scrub: drag the range to 3/4 of the way
    seek = page.eval("(() => { const b = deck.slides[deck.index].querySelector('.vseek').getBoundingClientRect();"
                     " return [b.left, b.width, b.top + b.height / 2]; })()")
    page.click(seek[0] + 0.75 * seek[1], seek[2])
    page.wait_for("(() => { const v = deck.slides[deck.index].querySelector('video'); "
                  "return v.paused && Math.abs(v.currentTime / v.duration - 0.75) < 0.06; })()", timeout=5)
    page.key("k")
    page.wait_for("!deck.slides[deck.index].querySelector('video').paused", timeout=5)
    page.eval("deck.slides[deck.index].querySelector('video').click()")  # a click on the picture pauses
    assert page.eval("deck.slides[deck.index].querySelector('video').paused")
    page.eval("deck.go(0, 0)")
    assert page.eval("Array.prototype.every.call(document.querySelectorAll('video'), v => v.paused)")


# -- animations (issue 17) ---------------------------------------------------------------------

ANIM_VIDEO = "deck.slides[deck.index].querySelector('.fig.anim video')"


def test_animation_plays_with_controls_and_stops_when_the_slide_is_left(page, deck):
    k = fig_slide(page, ANIMATION)
    assert k > 0
    go(page, k)
    page.wait_for(f"(() => {{ const v = {ANIM_VIDEO}; return v && v.readyState >= 2 && !v.paused; }})()", timeout=20)
    info = page.eval(f"""(() => {{ const v = {ANIM_VIDEO}, f = v.closest('.fig');
        return {{loop: v.loop, muted: v.muted, poster: v.getAttribute('poster'), w: v.videoWidth,
                 steps: +deck.slides[deck.index].dataset.steps, controls: !!f.querySelector('.vctl .vplay')
                 && !!f.querySelector('.vctl .vseek'), strip: f.querySelectorAll('.strip img').length}}; }})()""")
    assert info["loop"] and info["muted"] and info["controls"] and info["w"] > 0
    assert info["poster"].endswith("frame000.png") and info["steps"] == 1 and info["strip"] == 4
    # it plays: the picture moves on (sampled twice; it loops, so "differs", not "grows")
    seen = {page.eval(f"(() => new Promise(r => setTimeout(() => r({ANIM_VIDEO}.currentTime), 70)))()")
            for _ in range(6)}
    assert len(seen) >= 3, seen
    # the ⏸ button pauses it and keeps the slide
    b = page.eval(f"(() => {{ const r = {ANIM_VIDEO}.closest('.fig').querySelector('.vplay').getBoundingClientRect();"
                  " return [r.left + r.width / 2, r.top + r.height / 2]; })()")
    page.click(*b)
    page.wait_for(f"{ANIM_VIDEO}.paused", timeout=5)
    assert page.eval("deck.index") == k
    t = page.eval(f"{ANIM_VIDEO}.currentTime")
    page.eval("new Promise(r => setTimeout(r, 300))")
    assert page.eval(f"{ANIM_VIDEO}.currentTime") == t
    # scrub to the middle
    page.eval(f"""(() => {{ const s = {ANIM_VIDEO}.closest('.fig').querySelector('.vseek');
        s.value = 500; s.dispatchEvent(new Event('input')); s.dispatchEvent(new Event('change')); }})()""")
    page.wait_for(f"(() => {{ const v = {ANIM_VIDEO}; return Math.abs(v.currentTime / v.duration - 0.5) < 0.1; }})()",
                  timeout=5)
    page.key("k")
    page.wait_for(f"!{ANIM_VIDEO}.paused", timeout=5)
    # leaving the slide stops it; coming back plays it from the start
    page.key("ArrowRight")
    assert page.eval("deck.index") == k + 1 if k + 1 < deck.slides else True
    page.eval(f"deck.go({k - 1}, 0)")
    assert page.eval(f"deck.slides[{k}].querySelector('.fig.anim video').paused")
    go(page, k)
    page.wait_for(f"!{ANIM_VIDEO}.paused", timeout=5)
    go(page, 0)
    assert page.eval("Array.prototype.every.call(document.querySelectorAll('video'), v => v.paused)")


def test_pdf_and_handout_show_the_animation_as_a_filmstrip(deck):
    """Printed, the animation is 4 of its frames (anim_ci images, the size of the ci stills: a page shows
    at most two stills, so the one page with four or more such images is the filmstrip's, beside the
    slide's still if it has one)."""
    from pypdf import PdfReader

    from pipeline.presets import get_preset

    small = (get_preset("anim_ci").width, get_preset("anim_ci").height)
    for pdf in ("deck.pdf", "deck-handout.pdf"):
        pages = PdfReader(str(deck.out / pdf)).pages
        counts = [sum(im.image.size == small for im in pg.images) for pg in pages]
        strips = [n for n in counts if n >= 4]
        assert len(strips) == 1 and strips[0] in (4, 5) and max(n for n in counts if n < 4) <= 2, (pdf, counts)


# -- each figure in 3D (issue 20) -----------------------------------------------------------------

def view3d_rect(page):
    return page.eval("(() => { const b = document.querySelector('.view3d').getBoundingClientRect();"
                     " return [b.left, b.top, b.width, b.height]; })()")


def canvas_pixels(page, rect):
    import numpy as np
    from PIL import Image

    x, y, w, h = rect
    png = page.screenshot(clip=(x + 4, y + 44, w - 8, h - 70))  # inside the buttons and the hint line
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(np.int16)


@pytest.mark.parametrize("part", sorted(MODELS))
def test_3d_view_shows_the_scene_orbits_zooms_and_resets_to_the_slides_camera(page, deck, part):
    """`3` swaps the step's image for its three.js scene, seen from the slide's camera (the Stage's
    placed camera, computed here independently); a mouse drag orbits (same distance to the target),
    the wheel zooms, `0` puts the camera and the picture back; `3` closes."""
    import numpy as np

    from pipeline.figures import discover
    from pipeline.presets import get_preset

    if page.eval("+document.querySelector('meta[name=\"deck:models\"]').content") == 0:
        pytest.fail("the deck has no 3D views: three.js was not installed (see the deck build's warning)")
    fig = MODELS[part]
    k = fig_slide(page, fig)
    assert k >= 0 and page.eval(f"deck.slides[{k}].dataset.part") == str(min(part, 2)), "test deck: parts 1 and 2"
    go(page, k)
    page.key("3")
    page.wait_for("deck.view3d.ready || deck.view3d.error", timeout=90)
    assert page.eval("deck.view3d.error") is None and page.eval("deck.view3d.key") == f"{fig}#1"
    assert page.eval("[deck.index, deck.step]") == [k, 0]

    cam = discover().figures[fig].stage(0).placed_camera(get_preset("ci").aspect)
    home = page.eval("deck.view3d.camera()")
    np.testing.assert_allclose(home["position"], cam.origin, rtol=0, atol=1e-5)
    np.testing.assert_allclose(home["target"], cam.target, rtol=0, atol=1e-5)
    np.testing.assert_allclose(home["up"], cam.up, rtol=0, atol=1e-6)
    fov_y = np.degrees(2 * np.arctan(np.tan(np.radians(cam.fov) / 2) / (16 / 9)))
    assert abs(home["fov"] - fov_y) < 1e-3

    rect = view3d_rect(page)
    before = canvas_pixels(page, rect)
    bg = np.array([int(c, 16) for c in ("ee", "ee", "ee")])
    lit = np.abs(before - bg).sum(axis=-1) > 30
    assert lit.mean() > 0.01, f"the canvas shows (almost) nothing but background: {lit.mean():.4f}"

    cx, cy = rect[0] + rect[2] / 2, rect[1] + rect[3] / 2
    page.drag(cx, cy, cx + 0.2 * rect[2], cy + 0.05 * rect[3])
    page.frame()
    turned = page.eval("deck.view3d.camera()")
    p0, p1, t = (np.array(v) for v in (home["position"], turned["position"], home["target"]))
    angle = np.degrees(np.arccos(np.clip(np.dot(p0 - t, p1 - t) / np.linalg.norm(p0 - t) / np.linalg.norm(p1 - t),
                                         -1, 1)))
    assert angle > 10, f"the drag turned the view by {angle:.1f} degrees only"
    assert abs(np.linalg.norm(p1 - t) / np.linalg.norm(p0 - t) - 1) < 1e-6, "an orbit keeps the distance"
    assert np.abs(canvas_pixels(page, rect) - before).mean() > 1.0, "the picture changed"
    assert page.eval("[deck.index, deck.step]") == [k, 0], "dragging does not turn the page"

    page.wheel(cx, cy, -400)
    page.frame()
    zoomed = np.array(page.eval("deck.view3d.camera()")["position"])
    assert np.linalg.norm(zoomed - t) < 0.95 * np.linalg.norm(p1 - t), "the wheel zooms in"

    page.key("0")
    page.frame()
    back = page.eval("deck.view3d.camera()")
    np.testing.assert_allclose(back["position"], home["position"], atol=1e-6)
    np.testing.assert_allclose(back["target"], home["target"], atol=1e-6)
    assert np.abs(canvas_pixels(page, rect) - before).mean() < 0.5, "reset shows the slide's view again"

    page.key("3")
    assert page.eval("document.querySelectorAll('.view3d').length") == 0


def test_3d_view_follows_steps_and_closes_when_the_slide_is_left(page, deck):
    k = fig_slide(page, "part1/frames_2d")
    go(page, k)
    r = page.eval(f"(() => {{ const b = deck.slides[{k}].querySelector('.v3d').getBoundingClientRect();"
                  " return [b.left + b.width / 2, b.top + b.height / 2]; })()")
    page.click(*r)  # the figure's 3D button
    page.wait_for("deck.view3d.ready", timeout=60)
    assert page.eval("deck.view3d.key") == "part1/frames_2d#1" and not page.eval("deck.zoomed")
    page.key("ArrowRight")
    page.wait_for("deck.view3d.ready && deck.view3d.key === 'part1/frames_2d#2'", timeout=60)
    assert page.eval("[deck.index, deck.step]") == [k, 1]
    page.key("Escape")
    assert page.eval("document.querySelectorAll('.view3d').length") == 0
    page.key("3")
    page.wait_for("deck.view3d.ready", timeout=60)
    go(page, k + 1)
    assert page.eval("document.querySelectorAll('.view3d').length") == 0 and not page.eval("deck.view3d.ready")
    assert page.eval("deck.slides.every(s => !s.querySelector('.fig.anim[data-models]'))"), "animations: video only"


# -- defect 6: the title slide ----------------------------------------------------------------

def test_title_slide_hides_the_figure_title_and_reads_in_every_colour(page, deck):
    from pipeline.presets import get_preset
    from pipeline.render import layout_overlay

    go(page, 0)
    window = page.eval("""(() => { const h = deck.slides[0].querySelector('.hero'), im = h.querySelector('img');
        const a = h.getBoundingClientRect(), b = im.getBoundingClientRect();
        return [(a.top - b.top) / b.height, (a.bottom - b.top) / b.height, im.naturalWidth, im.naturalHeight]; })()""")
    top, bottom, w, h = window
    preset = get_preset("ci")
    assert (w, h) == (preset.width, preset.height)
    title = page.eval("deck.slides[0].querySelector('.hero img').alt") + "  (3/3)"
    items = layout_overlay((w, h), title=title, caption="θ = 120° about n̂ = (1, 1, 2)/√6; grey: the identity frame")
    tbox = next(i.box for i in items if i.kind == "title")
    cbox = next(i.box for i in items if i.kind == "caption")
    assert top * h >= tbox[3] - 0.5, "the figure's title (and its (3/3)) is cut off"
    assert bottom * h <= cbox[1] + 0.5, "so is its caption"
    assert bottom - top > 0.7, "most of the picture stays"

    bg = "#fbfaf7"
    labels = page.eval("Array.from(deck.slides[0].querySelectorAll('.plan b')).map(b => getComputedStyle(b).color)")
    part2 = page.eval("(() => { const s = deck.slides.find(s => s.dataset.part === '2' && "
                      "s.querySelector('footer .part')); "
                      "return [getComputedStyle(s.querySelector('footer .part')).color, "
                      "getComputedStyle(s).backgroundColor]; })()")

    def hexed(css: str) -> str:
        r, g, b = (int(v) for v in re.findall(r"\d+", css)[:3])
        return f"#{r:02x}{g:02x}{b:02x}"

    assert hexed(part2[1]) == bg
    for colour in [*labels, part2[0]]:
        assert contrast(hexed(colour), bg) >= 4.5, colour


# -- presenters -------------------------------------------------------------------------------

def test_speaker_notes_and_the_presenter_view_in_sync(deck, browser, page):
    motivation = slide_titled(page, "Motivation")
    go(page, motivation)
    pres = browser.open(deck.out / "index.html", 1280, 800, query="presenter", fragment=str(motivation + 1))
    ready(pres)
    notes = pres.eval("document.querySelector('#presenter .p-notes').textContent")
    assert "who has used quaternions" in notes and pres.eval("document.querySelectorAll('.p-notes math').length") == 1
    assert "who has used" not in page.eval("deck.slides[deck.index].innerText"), "notes never show on the slide"
    assert pres.eval("deck.index") == motivation
    assert pres.eval("document.querySelector('.p-next-stage').dataset.next") == f"{motivation + 2}.1"
    assert pres.eval("!!document.querySelector('.p-next-stage > .slide.current h2')")
    cur = pres.eval("(() => { const r = deck.slides[deck.index].getBoundingClientRect(); "
                    "return [r.width, r.height]; })()")
    nxt = pres.eval("(() => { const r = document.querySelector('.p-next-stage > .slide').getBoundingClientRect();"
                    " return [r.width, r.height]; })()")
    assert cur[0] > 1.3 * nxt[0] > 200 and abs(cur[0] / cur[1] - 16 / 9) < 0.01
    assert re.fullmatch(r"\d\d:\d\d", pres.eval("document.querySelector('.p-timer').textContent"))
    pres.key("r")  # restart
    assert pres.eval("document.querySelector('.p-timer').textContent") == "00:00"
    pres.eval("new Promise(r => setTimeout(r, 1300))")
    assert pres.eval("document.querySelector('.p-timer').textContent") >= "00:01", "the timer runs"

    pres.key("ArrowRight")  # the presenter moves: the audience's window follows
    page.wait_for(f"deck.index === {motivation + 1}", timeout=5)
    page.key("ArrowLeft")  # and the other way round
    pres.wait_for(f"deck.index === {motivation}", timeout=5)
    frames = fig_slide(page, "part1/frames_2d")
    page.eval(f"deck.go({frames}, 0)")
    pres.wait_for(f"deck.index === {frames}", timeout=5)
    assert pres.eval("document.querySelector('.p-next-stage').dataset.next") == f"{frames + 1}.2"
    assert "rotation matrix" in pres.eval("document.querySelector('.p-notes').textContent")
    other = browser.open(deck.out / "index.html", 1280, 720, fragment="2")  # a reader's second tab
    ready(other)
    other.eval("deck.go(4, 0)")
    pres.wait_for("deck.index === 4", timeout=5)  # the presenter follows any audience window ...
    page.wait_for("deck.index === 4", timeout=5)  # ... and passes the move on
    page.eval(f"deck.go({frames}, 0)")
    pres.wait_for(f"deck.index === {frames}", timeout=5)
    pres.eval("new Promise(r => setTimeout(r, 300))")
    browser.send("Target.closeTarget", {"targetId": pres.target_id})
    deadline = time.monotonic() + 5  # closeTarget returns before the page is gone: wait until it is
    while pres.target_id in {t["targetId"] for t in browser.targets()} and time.monotonic() < deadline:
        time.sleep(0.05)
    assert pres.target_id not in {t["targetId"] for t in browser.targets()}, "the presenter window closes"
    page.eval("deck.go(3, 0)")
    other.eval("new Promise(r => setTimeout(r, 300))")
    assert other.eval("deck.index") == frames, "without a presenter view, two tabs leave each other be"
    browser.send("Target.closeTarget", {"targetId": other.target_id})

    before = {t["targetId"] for t in browser.targets()}
    page.key("p")
    deadline = time.monotonic() + 10
    opened = []
    while not opened and time.monotonic() < deadline:
        opened = [t for t in browser.targets() if t["targetId"] not in before and "presenter" in t["url"]]
        time.sleep(0.1)
    assert opened and "?presenter" in opened[0]["url"] and opened[0]["url"].endswith("#4")
    # let the presenter view announce itself before it goes: a late "go to 4" would move the page under the
    # next test (seen once in the full suite: the overview opened on slide 4 instead of 6)
    page.eval("new Promise(r => setTimeout(r, 1000))")
    browser.send("Target.closeTarget", {"targetId": opened[0]["targetId"]})
    page.eval("new Promise(r => setTimeout(r, 500))")


def test_overview_goto_help_blackout_and_progress(page, deck):
    n = deck.slides
    go(page, 5)
    page.key("o")
    page.frame()
    ov = page.eval("""(() => ({on: document.body.classList.contains('overview'),
        shown: deck.slides.filter(s => getComputedStyle(s).display !== 'none').length,
        widths: deck.slides.map(s => s.getBoundingClientRect().width),
        sel: deck.slides.findIndex(s => s.classList.contains('sel'))}))()""")
    assert ov["on"] and ov["shown"] == n and ov["sel"] == 5
    assert max(ov["widths"]) <= 320 and min(ov["widths"]) > 150
    page.key("ArrowRight")
    page.key("ArrowRight")
    page.key("Enter")
    assert page.eval("[deck.index, document.body.classList.contains('overview')]") == [7, False]
    page.key("o")
    page.key("Escape")
    assert page.eval("[deck.index, document.body.classList.contains('overview')]") == [7, False]
    r = page.eval("(() => { const b = deck.slides[7].getBoundingClientRect(); return [b.width, b.height]; })()")
    assert abs(r[0] - 1280) < 1 and abs(r[1] - 720) < 1, "back to full size"
    page.key("o")
    tile = page.eval("(() => { const b = deck.slides[2].getBoundingClientRect(); "
                     "return [b.left + b.width / 2, b.top + b.height / 2]; })()")
    page.click(*tile)
    assert page.eval("[deck.index, document.body.classList.contains('overview')]") == [2, False]

    page.key("g")
    assert page.eval("document.getElementById('goto').classList.contains('open') && "
                     "document.activeElement === document.querySelector('#goto input')")
    for c in "12":
        page.key(c)
    page.key("Enter")
    assert page.eval("[deck.index, document.getElementById('goto').classList.contains('open')]") == [11, False]
    page.key("g")
    page.key("9")
    page.key("Escape")
    assert page.eval("deck.index") == 11 and not page.eval("document.getElementById('goto').classList.contains('open')")

    page.key("?")
    help_text = page.eval("document.getElementById('help').classList.contains('open') && "
                          "document.getElementById('help').innerText")
    assert help_text and all(k in help_text for k in ("go to", "overview", "presenter", "black", "help"))
    page.key("ArrowRight")
    assert page.eval("deck.index") == 12, "keys still work with help open"
    page.key("?")
    assert not page.eval("document.getElementById('help').classList.contains('open')")

    from PIL import Image

    page.key("b")
    page.frame()
    im = Image.open(io.BytesIO(page.screenshot())).convert("L")
    assert im.getextrema()[1] <= 8, "black means black"
    page.key("ArrowRight")
    assert page.eval("deck.index") == 12, "no slide changes behind a black screen"
    page.key("b")
    page.frame()
    assert Image.open(io.BytesIO(page.screenshot())).convert("L").getextrema()[1] > 200

    widths = []
    for k in (0, n // 2, n - 1):
        page.eval(f"deck.go({k}, 0)")
        widths.append(page.eval("document.getElementById('progress').getBoundingClientRect().width"))
    assert widths[0] == 0 and abs(widths[1] - 1280 * (n // 2) / (n - 1)) < 1.5 and abs(widths[2] - 1280) < 0.5
    assert page.eval("document.getElementById('progress').getBoundingClientRect().height") <= 4


# -- the handout ------------------------------------------------------------------------------

def test_handout_prints_every_step(deck, browser, tmp_path):
    from pypdf import PdfReader

    p = browser.open(deck.out / "index.html", 1280, 720, query="handout")
    ready(p)
    expected = p.eval("+document.querySelector('meta[name=\"deck:handout-pages\"]').content")
    steps = p.eval("deck.slides.reduce((n, s) => n + +s.dataset.steps, 0)")
    assert expected == steps > deck.slides
    p.send("Emulation.setEmulatedMedia", {"media": "print"})
    shown = p.eval("""Array.from(document.querySelectorAll('#stage > .slide')).filter(
        s => getComputedStyle(s).display !== 'none').map(s => {
            const f = s.querySelector('.fig[data-figure="part1/frames_2d"]');
            if (!f) return null;
            return Array.from(f.querySelectorAll('img.step')).filter(i => getComputedStyle(i).opacity === '1')
                   .map(i => i.getAttribute('src').split('/').pop());
        }).filter(x => x)""")
    p.send("Emulation.setEmulatedMedia", {"media": ""})
    assert [["step1.png"], ["step2.png"], ["step3.png"]] == shown[:3], shown
    pdf = p.print_pdf(tmp_path / "handout.pdf")
    assert len(PdfReader(str(pdf)).pages) == expected


# -- every screen -----------------------------------------------------------------------------

@pytest.mark.parametrize("size", SIZES)
def test_every_slide_fits_every_screen(deck, browser, size):
    w, h, mobile = SIZES[size]
    p = browser.open(deck.out / "index.html", w, h, mobile=mobile)
    ready(p)
    bad = p.eval("""(() => {
        const bad = [], W = document.documentElement.clientWidth, H = document.documentElement.clientHeight;
        deck.slides.forEach((s, i) => {
            deck.go(i, 'last');
            const r = s.getBoundingClientRect(), k = r.width / s.offsetWidth;
            if (r.left < -0.5 || r.top < -0.5 || r.right > W + 0.5 || r.bottom > H + 0.5)
                bad.push([i + 1, 'off screen']);
            if (s.scrollWidth > s.clientWidth + 1) bad.push([i + 1, 'wider than the screen']);
            for (const c of s.querySelectorAll('.body > .content')) {
                if (deck.mode === 'fixed' && c.scrollHeight > c.clientHeight + 1) bad.push([i + 1, 'text cut off']);
                for (const t of c.querySelectorAll('p, li')) {
                    const px = parseFloat(getComputedStyle(t).fontSize) * k;
                    if (px < (deck.mode === 'flow' ? 16 : 12)) bad.push([i + 1, 'text at ' + px.toFixed(1) + ' px']);
                }
            }
            for (const f of s.querySelectorAll('.frames')) {
                const b = f.getBoundingClientRect();
                if (b.width < 100 || b.right > r.right + 0.5 || b.left < r.left - 0.5) bad.push([i + 1, 'figure']);
            }
        });
        return bad;
    })()""")
    assert bad == [], bad
    assert p.eval("deck.mode") == ("flow" if mobile else "fixed")
    browser.send("Target.closeTarget", {"targetId": p.target_id})


def test_screenshots(deck, browser, tmp_path_factory):
    """Screenshots for a person to look at (in the test's temporary folder): the title, a
    wide equation, a two-column figure, the video, the phone, the overview, the presenter view."""
    folder = tmp_path_factory.mktemp("screenshots")
    shots = []
    for size, (w, h, mobile) in SIZES.items():
        p = browser.open(deck.out / "index.html", w, h, mobile=mobile)
        ready(p)
        for name, k in (("title", 0), ("wide-equation", slide_titled(p, "Closing the frame at least cost")),
                        ("columns", fig_slide(p, "part1/half_angle")), ("video", fig_slide(p, "part1/belt_trick"))):
            go(p, k)
            p.eval("new Promise(r => setTimeout(r, 400))")
            shots.append(p.screenshot(folder / f"{size}-{name}.png"))
        if size == "1280x720":
            p.key("o")
            p.frame()
            shots.append(p.screenshot(folder / "overview.png"))
        browser.send("Target.closeTarget", {"targetId": p.target_id})
    p = browser.open(deck.out / "index.html", 1280, 800, query="presenter", fragment="3")
    ready(p)
    p.eval("new Promise(r => setTimeout(r, 300))")
    shots.append(p.screenshot(folder / "presenter.png"))
    browser.send("Target.closeTarget", {"targetId": p.target_id})
    assert all(s.stat().st_size > 10_000 for s in shots)
    print(f"screenshots: {folder}")
