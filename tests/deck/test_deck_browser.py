"""The Part I deck in a real browser (headless Chromium) and its PDF.

Builds the deck from the real scenes/part1.md with the cheap `ci` figures into a temporary
folder, prints the PDF, then opens index.html from file:// and checks what a viewer would see:
every image and video loaded, every equation rendered as MathML, keys move through steps and
slides, slide numbers, 16:9, nothing fetched from the network.

On CI (CI set) a missing Chromium fails this test; locally it is skipped with the install hint.
"""

from __future__ import annotations

import os

import pytest

from pipeline.deck.chromium import INSTALL_HINT, Browser, find_chromium

SHOTS = ("title", "equations", "multistep", "video")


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

    out = tmp_path_factory.mktemp("deck") / "deck"
    result = build_deck("ci", out=out, parts=[1], pdf=True, plain=True)
    return result


@pytest.fixture(scope="module")
def page(deck, chromium):
    with Browser(chromium) as b:
        p = b.open(deck.out / "index.html", 1280, 720)
        p.wait_for("window.deck && window.deck.ready", timeout=60)
        yield p


def test_pdf_has_one_page_per_slide(deck):
    from pypdf import PdfReader

    reader = PdfReader(str(deck.out / "deck.pdf"))
    assert len(reader.pages) == deck.slides == deck.pdf_pages
    for pg in reader.pages:
        w, h = float(pg.mediabox.width), float(pg.mediabox.height)
        assert abs(w / h - 16 / 9) < 1e-3


def test_every_image_and_video_loaded(page, deck):
    page.wait_for("Array.prototype.every.call(document.images, i => i.complete)", timeout=60)
    bad = page.eval("Array.prototype.filter.call(document.images, i => !(i.naturalWidth > 0)).map(i => i.src)")
    assert bad == []
    assert page.eval("document.images.length") == deck.images > 15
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


def fig_slide(page, fig_id: str) -> int:
    return page.eval(f"deck.slides.findIndex(s => s.querySelector('[data-figure=\"{fig_id}\"]'))")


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
    assert kinds.startswith("td") and kinds.count("d") == 1
    assert "Visualizing Quaternions" in page.eval("deck.slides[0].textContent")


def test_video_plays_on_its_slide(page):
    k = fig_slide(page, "part1/belt_trick")
    page.eval(f"deck.go({k}, 0)")
    page.wait_for("(() => { const v = deck.slides[deck.index].querySelector('video'); "
                  "return v && !v.paused && v.currentTime > 0.2; })()", timeout=20)
    page.eval("deck.go(0, 0)")
    assert page.eval("Array.prototype.every.call(document.querySelectorAll('video'), v => v.paused)")


def test_slides_are_16_9_at_any_window_size(page):
    for w, h in ((1000, 1000), (1920, 1080), (800, 400)):
        page.send("Emulation.setDeviceMetricsOverride", {"width": w, "height": h, "deviceScaleFactor": 1,
                                                          "mobile": False})
        page.eval("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
        r = page.eval("(() => { const b = deck.slides[deck.index].getBoundingClientRect(); "
                      "return [b.left, b.top, b.width, b.height]; })()")
        assert abs(r[2] / r[3] - 16 / 9) < 0.01
        assert r[0] >= -0.5 and r[1] >= -0.5 and r[0] + r[2] <= w + 0.5 and r[1] + r[3] <= h + 0.5
        assert abs(r[2] - w) < 1 or abs(r[3] - h) < 1  # as large as the window allows
    page.send("Emulation.setDeviceMetricsOverride", {"width": 1280, "height": 720, "deviceScaleFactor": 1,
                                                      "mobile": False})


def test_nothing_fetched_from_the_network(page, deck):
    urls = page.requests()
    assert any(u.endswith("index.html") for u in urls) and any(u.endswith(".png") for u in urls)
    assert all(u.startswith(("file:", "data:")) for u in urls), [u for u in urls if not u.startswith("file:")]


def test_screenshots(page, deck, tmp_path_factory):
    """Screenshots of a few slides (kept in the test's temporary folder for a person to look at)."""
    folder = tmp_path_factory.mktemp("screenshots")
    eq = page.eval("deck.slides.findIndex(s => s.querySelectorAll('.eq math').length >= 2)")
    targets = {"title": (0, 0), "equations": (eq, 0),
               "multistep": (fig_slide(page, "part1/euler_axis"), 1),
               "video": (fig_slide(page, "part1/belt_trick"), 0)}
    for name, (k, step) in targets.items():
        page.eval(f"deck.go({k}, {step})")
        page.eval("new Promise(r => setTimeout(r, 400))")
        p = page.screenshot(folder / f"{name}.png")
        assert p.stat().st_size > 10_000
    print(f"screenshots: {folder}")
