"""Assemble the deck's single HTML file: slides, inline CSS and JS, embedded fonts, MathML.

Nothing in the page is fetched from the network: the stylesheet, the script and the fonts
are inline, equations are MathML (converted here, at build time), images and videos are
files beside index.html referenced by relative paths.
"""

from __future__ import annotations

import base64
import html
import importlib.util
import os
import re
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from pipeline.deck.slides import Equation, FigureRef, ListBlock, Paragraph, Problem, Quote, Slide, Text

ASSETS = Path(__file__).resolve().parent / "assets"
ROMAN = ["", "I", "II", "III", "IV", "V", "VI", "VII", "VIII", "IX", "X"]
DECK_TITLE = "Visualizing Quaternions"

# Where a math font with an OpenType MATH table may be (embedded when found; browsers then draw
# stretchy brackets and accents the same everywhere).  $DECK_MATH_FONT overrides.
MATH_FONTS = (
    "/usr/share/fonts/truetype/dejavu/DejaVuMathTeXGyre.ttf",
    "/usr/share/fonts/opentype/stix/STIXTwoMath-Regular.otf",
    "/usr/share/texmf/fonts/opentype/public/lm-math/latinmodern-math.otf",
    "/usr/share/texlive/texmf-dist/fonts/opentype/public/lm-math/latinmodern-math.otf",
)
_ESCAPABLE = set("\\`*$_{}[]()#+-.!>%|~")


def roman(n: int) -> str:
    return ROMAN[n] if 0 < n < len(ROMAN) else str(n)


def part_accents() -> dict[int, str]:
    """Part -> accent colour, from the figures' palette: I red (T), II green (N), III blue (B),
    IV purple (optimal framing)."""
    from pipeline import palette

    return {1: palette.to_hex(palette.T), 2: palette.to_hex(palette.N), 3: palette.to_hex(palette.B),
            4: palette.to_hex(palette.OPTIMAL)}


PAGE_BG = "#fbfaf7"  # --bg in deck.css
TEXT_CONTRAST = 4.5  # WCAG AA for normal text


def _luminance(hex_colour: str) -> float:
    """WCAG relative luminance of an sRGB colour '#rrggbb'."""
    def lin(c: float) -> float:
        return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4

    r, g, b = (int(hex_colour[i:i + 2], 16) / 255 for i in (1, 3, 5))
    return 0.2126 * lin(r) + 0.7152 * lin(g) + 0.0722 * lin(b)


def contrast(a: str, b: str) -> float:
    """WCAG 2 contrast ratio of two sRGB colours.

    Parameters
    ----------
    a, b : str
        Colours as ``"#rrggbb"``; the order does not matter.

    Returns
    -------
    float
        From 1 (the same luminance) to 21 (black on white).  Normal text needs 4.5.

    Examples
    --------
    >>> round(contrast("#777777", "#ffffff"), 2)
    4.48
    """
    la, lb = sorted((_luminance(a), _luminance(b)), reverse=True)
    return (la + 0.05) / (lb + 0.05)


def text_accent(accent: str, bg: str = PAGE_BG, target: float = TEXT_CONTRAST) -> str:
    """The accent as a text colour: the accent itself when it reads at `target` contrast on
    `bg`, otherwise mixed with black just enough (same hue).  Bars and dots keep the accent
    (3:1 is enough for graphics; Part II's green, 3.1:1, failed only as text).

    Parameters
    ----------
    accent, bg : str
        ``"#rrggbb"`` colours.
    target : float
        The contrast to reach (plus 0.05 for rounding).

    Returns
    -------
    str
        ``"#rrggbb"``.

    Examples
    --------
    >>> ink = text_accent("#2ca25f")
    >>> ink != "#2ca25f" and contrast(ink, PAGE_BG) >= 4.5
    True
    """
    r, g, b = (int(accent[i:i + 2], 16) for i in (1, 3, 5))
    for k in range(101):
        f = 1 - k / 100
        c = "#" + "".join(f"{round(v * f):02x}" for v in (r, g, b))
        if contrast(c, bg) >= target + 0.05:  # a margin over the threshold for rounding
            return c
    return "#000000"


def hero_crop(height: int) -> tuple[float, float]:
    """(top, bottom): the shares of a rendered image's height taken by its title and its
    caption, from the overlay's own sizes (pipeline/render/labels.py): a line of text with
    its descender and halo is up to about 1.4 font sizes tall; labels keep clear of the
    title, so cropping no further keeps them whole.  The title slide shows the picture
    between the two: no figure title, no "(3/3)" step counter, no caption.

    Parameters
    ----------
    height : int
        The image's height in pixels (the preset's), since the text has pixel minimums.

    Returns
    -------
    tuple of float
        (top, bottom) shares of the height to hide.

    Examples
    --------
    >>> [round(x, 3) for x in hero_crop(1080)]
    [0.095, 0.083]
    """
    from pipeline.render import labels

    h = max(int(height), 1)
    title = max(labels.TITLE_MIN_PX, labels.TITLE_HEIGHT * h)
    caption = max(labels.CAPTION_MIN_PX, labels.CAPTION_HEIGHT * h)
    pad = labels.MARGIN * h
    return (pad + 1.45 * title) / h, (pad + 1.45 * caption) / h


def _tint(hex_colour: str, amount: float = 0.9) -> str:
    r, g, b = (int(hex_colour[i:i + 2], 16) for i in (1, 3, 5))
    mix = [round(c + (255 - c) * amount) for c in (r, g, b)]
    return "#" + "".join(f"{c:02x}" for c in mix)


@dataclass
class FigureView:
    """What the page needs to show one figure reference (paths relative to index.html)."""

    steps: list[str]  # still images, in the order shown
    aspect: float
    title: str
    video: str | None = None
    animation: list[float] | None = None  # an animation: `steps` is its filmstrip, these their t in [0, 1]
    models: list[str] | None = None  # the 3D view of each step (models/<id>/stepK.js), when the deck has them


@dataclass
class PageStats:
    slides: int = 0
    equations: int = 0
    images: int = 0
    videos: int = 0
    models: int = 0  # 3D views (one per figure step)
    notes: int = 0  # slides with speaker notes
    handout_pages: int = 0  # pages of the handout PDF (index.html?handout): one per step of every slide
    problems: list[Problem] = field(default_factory=list)


class _Renderer:
    def __init__(self, resolve, stats: PageStats, image_height: int = 1080):
        self.resolve = resolve
        self.stats = stats
        self.image_height = image_height
        self.slide: Slide | None = None

    def problem(self, line: int, text: str, message: str) -> None:
        s = self.slide
        self.stats.problems.append(Problem(s.file, line, s.title.text if s.kind != "title" else "", text, message))

    # -- inline ----------------------------------------------------------------------------
    def inline(self, t: Text) -> str:
        s = t.text
        keep: list[str] = []  # placeholder n -> html

        def hold(h: str) -> str:
            keep.append(h)
            return f"\x00{len(keep) - 1}\x00"

        buf: list[str] = []
        i = 0
        while i < len(s):
            c = s[i]
            if c == "\\" and i + 1 < len(s) and s[i + 1] in _ESCAPABLE:
                buf.append(hold(html.escape(s[i + 1])))
                i += 2
            elif c == "`":
                j = s.find("`", i + 1)
                if j < 0:
                    self.problem(t.line_at(i), s[i:i + 60], "inline code opened with ` is never closed")
                    buf.append(html.escape(c))
                    i += 1
                else:
                    buf.append(hold(f"<code>{html.escape(s[i + 1:j])}</code>"))
                    i = j + 1
            elif c == "$":
                j = i + 1
                while j < len(s) and s[j] != "$":
                    j += 2 if s[j] == "\\" else 1
                if j >= len(s):
                    self.problem(t.line_at(i), s[i:i + 60], "inline math opened with $ is never closed")
                    buf.append("$")
                    i += 1
                    continue
                latex = s[i + 1:j]
                buf.append(hold(self.math(latex, False, t.line_at(i), f"${latex}$")))
                i = j + 1
            else:
                buf.append(c)
                i += 1
        out = html.escape("".join(buf), quote=False)
        # keep a formula and the brackets and punctuation around it on one line: "($2\pi$)."
        out = re.sub(r"([(\[]?)(\x00\d+\x00)([.,;:!?)\]]*)",
                     lambda m: f'<span class="nw">{m.group(0)}</span>' if m.group(1) or m.group(3) else m.group(0), out)
        out = re.sub(r"\*\*(?=\S)(.+?)(?<=\S)\*\*", r"<strong>\1</strong>", out)
        out = re.sub(r"\*(?=\S)(.+?)(?<=\S)\*", r"<em>\1</em>", out)
        return re.sub(r"\x00(\d+)\x00", lambda m: keep[int(m.group(1))], out)

    def math(self, latex: str, display: bool, line: int, shown: str) -> str:
        try:
            mathml = converted(latex, display)
        except ValueError as exc:  # MathError (a ValueError); the converter is imported only on a miss
            from pipeline.deck.mathml import MathError

            if not isinstance(exc, MathError):
                raise
            self.problem(line, shown, f"LaTeX does not convert: {exc}")
            return '<span class="math-error"></span>'
        self.stats.equations += 1
        return mathml

    # -- blocks ----------------------------------------------------------------------------
    def block(self, b) -> str:
        if isinstance(b, Paragraph):
            return f"<p>{self.inline(b.text)}</p>"
        if isinstance(b, ListBlock):
            return self.list(b)
        if isinstance(b, Quote):
            inner = "".join(f"<p>{self.inline(p)}</p>" for p in b.paragraphs if p.text)
            return f"<blockquote>{inner}</blockquote>"
        if isinstance(b, Equation):
            shown = "$$" + b.latex + "$$"
            pieces = split_display(b.latex)
            if len(pieces) == 1:
                return f'<div class="eq">{self.math(b.latex, True, b.line, shown)}</div>'
            inner = "".join(f'<span class="eqp">{self.math(x, True, b.line, shown)}</span>' for x in pieces)
            return f'<div class="eq split">{inner}</div>'
        raise TypeError(type(b).__name__)

    def notes(self, s: Slide) -> str:
        if not s.notes:
            return ""
        inner = "".join(self.block(b) for n in s.notes for b in n.blocks)
        return f'<aside class="notes">{inner}</aside>'

    def list(self, lb: ListBlock) -> str:
        tag = "ol" if lb.ordered else "ul"
        items = []
        for it in lb.items:
            kids = "".join(self.block(c) for c in it.children)
            items.append(f"<li>{self.inline(it.text)}{kids}</li>")
        return f"<{tag}>{''.join(items)}</{tag}>"

    def figure(self, f: FigureRef) -> str:
        view: FigureView | None = self.resolve(f)
        if view is None:  # an unknown figure: already reported by the builder
            return ""
        cap = self.inline(f.caption) if f.caption.text else ""
        alt = html.escape(f.caption.text or view.title)
        n = len(view.steps)
        frames = []
        controls = ('<div class="vctl"><button type="button" class="vplay" aria-label="Pause" '
                    'title="Pause / play (k)"></button><input class="vseek" type="range" min="0" max="1000" '
                    'step="1" value="0" aria-label="Position in the video"><span class="vtime">0:00</span>'
                    '<button type="button" class="vzoom" aria-label="Enlarge" title="Enlarge (z)"></button></div>')
        kind = ""
        if view.animation is not None:
            # the video, its first frame as the poster; printed: a filmstrip of a few frames
            self.stats.videos += 1
            self.stats.images += n
            kind = " anim"
            frames.append(f'<video src="{_url(view.video)}" poster="{_url(view.steps[0])}" muted loop playsinline '
                          f'preload="auto" aria-label="{alt}"></video>')
            cells = "".join(f'<div><img src="{_url(src)}" alt="{alt} (t = {t:.2f})" decoding="async">'
                            f'<span>t = {t:.2f}</span></div>'
                            for src, t in zip(view.steps, view.animation, strict=True))
            frames.append(f'<div class="strip" data-cells="{n}">{cells}</div>')
            steps_attr = 1
            dots = controls
        elif view.video:
            self.stats.videos += 1
            self.stats.images += 1
            last = view.steps[-1]
            frames.append(f'<video src="{_url(view.video)}" poster="{_url(last)}" muted loop playsinline '
                          f'preload="auto" aria-label="{alt}"></video>')
            frames.append(f'<img class="poster" src="{_url(last)}" alt="{alt}">')
            steps_attr = 1
            dots = controls
        else:
            for k, src in enumerate(view.steps):
                cls = "step" + (" on" if k == 0 else "") + (" last" if k == n - 1 else "")
                frames.append(f'<img class="{cls}" src="{_url(src)}" alt="{alt} ({k + 1}/{n})" decoding="async">')
            self.stats.images += n
            steps_attr = n
            dots = f'<div class="dots">{"<i></i>" * n}</div>' if n > 1 else ""
        models = ""
        if view.models and not view.video:
            self.stats.models += len(view.models)
            models = f' data-models="{_url("|".join(view.models))}"'
            frames.append('<button type="button" class="v3d" title="Turn it in 3D (3)" '
                          'aria-label="3D view">3D</button>')
        caption = f"<figcaption>{cap}</figcaption>" if cap else ""
        return (f'<figure class="fig{kind}" data-figure="{html.escape(f.fig_id)}" data-steps="{steps_attr}"{models} '
                f'title="Click to enlarge">'
                f'<div class="box"><div class="frames" data-aspect="{view.aspect:.5f}">{"".join(frames)}</div></div>'
                f"{caption}{dots}</figure>")

    # -- slides ----------------------------------------------------------------------------
    def content_slide(self, s: Slide) -> tuple[str, int, str]:
        figs = [b for b in s.blocks if isinstance(b, FigureRef)]
        text = [b for b in s.blocks if not isinstance(b, FigureRef)]
        layout = s.layout or auto_layout(s)
        if not figs:
            layout = "text"
        fig_html = "".join(self.figure(f) for f in figs)
        steps = 1
        for f in figs:
            view = self.resolve(f)
            if view is not None and not view.video:
                steps = max(steps, len(view.steps))
        if layout == "stack":
            parts, run = [], []  # source order: text runs and the figure row where the figures are
            placed = False
            for b in s.blocks:
                if isinstance(b, FigureRef):
                    if run:
                        parts.append(f'<div class="content">{"".join(run)}</div>')
                        run = []
                    if not placed:
                        parts.append(f'<div class="figs">{fig_html}</div>')
                        placed = True
                else:
                    run.append(self.block(b))
            if run:
                parts.append(f'<div class="content">{"".join(run)}</div>')
            body = "".join(parts)
        else:
            body = f'<div class="content">{"".join(self.block(b) for b in text)}</div>'
            if figs:
                body += f'<div class="figs">{fig_html}</div>'
        head = f"<header><h2>{self.inline(s.title)}</h2></header>"
        return f'{head}<div class="body">{body}</div>', steps, layout


_MATH_MEMO: dict = {}


def _math_memo_path() -> Path:
    """figures/.deck-cache/mathml-<key>.json, the key a hash of the converter (mathml.py and latex2mathml's files)."""
    import hashlib

    from pipeline.config import paths

    h = hashlib.sha256((Path(__file__).parent / "mathml.py").read_bytes())
    spec = importlib.util.find_spec("latex2mathml")
    if spec and spec.origin:
        for f in sorted(Path(spec.origin).parent.glob("*.py")):
            h.update(f.read_bytes())
    return paths().figures / ".deck-cache" / f"mathml-{h.hexdigest()[:16]}.json"


def converted(latex: str, display: bool) -> str:
    """`mathml.to_mathml`, remembered across builds (a text-only rebuild converts only the formulas that
    changed, and does not import the converter when none did); formulas that fail are not remembered."""
    import json

    if not _MATH_MEMO:
        path = _math_memo_path()
        _MATH_MEMO["#path"] = path
        try:
            _MATH_MEMO.update(json.loads(path.read_text(encoding="utf-8")))
        except (OSError, ValueError):
            pass
    key = f"{int(bool(display))}|{latex}"
    hit = _MATH_MEMO.get(key)
    if isinstance(hit, str):
        return hit
    from pipeline.deck.mathml import to_mathml

    out = _MATH_MEMO[key] = to_mathml(latex, display)
    _MATH_MEMO["#dirty"] = True
    return out


def save_math_memo() -> None:
    import json

    from pipeline.files import atomic_write_text

    if not _MATH_MEMO.pop("#dirty", False):
        return
    path = _MATH_MEMO["#path"]
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path, json.dumps({k: v for k, v in _MATH_MEMO.items() if not k.startswith("#")}))
    except OSError:
        pass


def split_display(latex: str) -> list[str]:
    r"""A display equation cut at its top-level ``\qquad`` gaps (outside braces, environments
    and \left ... \right): the pieces sit side by side while they fit and wrap onto the next
    line when the column is too narrow, so one wide line does not shrink the whole slide.

    Parameters
    ----------
    latex : str
        The equation's LaTeX.

    Returns
    -------
    list of str
        The pieces, stripped; the whole equation when it has no top-level \qquad.

    Examples
    --------
    >>> split_display(r"a = b, \qquad c = d")
    ['a = b,', 'c = d']
    """
    pieces, depth, start, i = [], 0, 0, 0
    n = len(latex)
    while i < n:
        c = latex[i]
        if c == "\\":
            m = re.match(r"\\([A-Za-z]+)", latex[i:])
            if not m:
                i += 2
                continue
            word = m.group(1)
            if word in ("begin", "left"):
                depth += 1
            elif word in ("end", "right"):
                depth -= 1
            elif word == "qquad" and depth == 0:
                pieces.append(latex[start:i])
                start = i + 6
            i += len(m.group(0))
            continue
        if c == "{":
            depth += 1
        elif c == "}":
            depth -= 1
        i += 1
    pieces.append(latex[start:])
    pieces = [x.strip() for x in pieces]
    return [x for x in pieces if x] or [latex]


def auto_layout(s: Slide) -> str:
    """stack (text above a large figure) for a slide with a figure and a short lead-in;
    columns (text left, figure right) when the text has lists, equations or is long."""
    figs = [b for b in s.blocks if isinstance(b, FigureRef)]
    if not figs:
        return "text"
    text = [b for b in s.blocks if not isinstance(b, FigureRef)]
    if any(isinstance(b, (ListBlock, Equation)) for b in text):
        return "columns"
    chars = sum(len(b.text.text) for b in text if isinstance(b, Paragraph))
    chars += sum(len(p.text) for b in text if isinstance(b, Quote) for p in b.paragraphs)
    return "stack" if chars <= 240 else "columns"


def _url(rel: str) -> str:
    return html.escape("/".join(rel.split(os.sep)), quote=True)


@lru_cache(maxsize=1)
def font_css() -> str:
    """@font-face rules with the fonts inlined (base64): DejaVu Sans from matplotlib (the figures'
    label font) and a math font when one is installed."""
    rules = []
    spec = importlib.util.find_spec("matplotlib")
    if spec and spec.submodule_search_locations:
        ttf = Path(list(spec.submodule_search_locations)[0]) / "mpl-data" / "fonts" / "ttf"
        for name, weight in (("DejaVuSans.ttf", 400), ("DejaVuSans-Bold.ttf", 700)):
            p = ttf / name
            if p.exists():
                rules.append(_face("Deck Sans", p, weight))
    candidates = [os.environ["DECK_MATH_FONT"]] if os.environ.get("DECK_MATH_FONT") else list(MATH_FONTS)
    for c in candidates:
        if Path(c).exists():
            rules.append(_face("Deck Math", Path(c), 400))
            break
    return "\n".join(rules)


def _face(family: str, path: Path, weight: int) -> str:
    fmt = "opentype" if path.suffix.lower() == ".otf" else "truetype"
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return (f'@font-face{{font-family:"{family}";font-weight:{weight};font-style:normal;font-display:block;'
            f'src:url(data:font/{path.suffix.lstrip(".").lower()};base64,{data}) format("{fmt}");}}')


@lru_cache(maxsize=8)
def _asset(name: str) -> str:
    return (ASSETS / name).read_text(encoding="utf-8")


def render_page(parts, resolve, preset: str = "", generator: str = "") -> tuple[str, PageStats]:
    """The whole deck as one HTML string; problems (bad LaTeX, bad inline syntax) in stats."""
    stats = PageStats()
    r = _Renderer(resolve, stats, _image_height(preset))
    accents = part_accents()
    slides: list[Slide] = [s for pf in parts for s in pf.slides]
    total = len(slides)
    dividers = {pf.part: next((s for s in pf.slides if s.kind == "divider"), None) for pf in parts}
    sections = []
    for n, s in enumerate(slides, start=1):
        r.slide = s
        accent = accents.get(s.part, "#2b6cd4")
        style = f"--accent:{accent};--accent-ink:{text_accent(accent)};--tint:{_tint(accent)}"
        part_name = dividers.get(s.part).title.text if dividers.get(s.part) else ""
        steps = 1
        if s.kind == "title":
            inner = _title_slide(r, s, parts, dividers, accents)
            footer_left = "SIGGRAPH 2001 tutorial · regenerated"
            cls = "title" + (" has-hero" if s.figures else "")
        elif s.kind == "divider":
            kicker = f"Part {roman(s.part)}"
            content = "".join(r.block(b) for b in s.blocks)
            inner = (f'<div class="inner"><div class="kicker">{kicker}</div><h1>{r.inline(s.title)}</h1>'
                     f'<div class="content">{content}</div></div>')
            footer_left = f"{DECK_TITLE} · Part {roman(s.part)}"
            cls = "divider"
        else:
            inner, steps, layout = r.content_slide(s)
            footer_left = (f'{DECK_TITLE} · <span class="part">Part {roman(s.part)}</span> '
                           f"{html.escape(_plain(part_name))}")
            cls = f"layout-{layout}"
        footer = f'<footer><span>{footer_left}</span><span class="num">{n} / {total}</span></footer>'
        src = html.escape(f"{s.file.name}:{s.line}")
        notes = r.notes(s)
        stats.notes += bool(notes)
        stats.handout_pages += steps
        sections.append(f'<section class="slide {cls}" id="slide-{n}" data-n="{n}" data-steps="{steps}" '
                        f'data-part="{s.part}" data-src="{src}" style="{style}">{inner}{footer}{notes}</section>')
    stats.slides = total
    save_math_memo()
    title = html.escape(DECK_TITLE)
    meta = (f'<meta name="deck:slides" content="{total}"><meta name="deck:equations" content="{stats.equations}">'
            f'<meta name="deck:images" content="{stats.images}"><meta name="deck:videos" content="{stats.videos}">'
            f'<meta name="deck:preset" content="{html.escape(preset)}">'
            f'<meta name="deck:notes" content="{stats.notes}"><meta name="deck:models" content="{stats.models}">'
            f'<meta name="deck:handout-pages" content="{stats.handout_pages}">')
    page = (
        '<!doctype html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f'<meta name="generator" content="{html.escape(generator)}">{meta}'
        f"<title>{title}</title>\n<style>\n{font_css()}\n{_asset('deck.css')}</style></head>\n"
        f'<body><main id="stage">\n' + "\n".join(sections) + "\n</main>\n"
        f"<script>\n{_asset('deck.js')}</script>\n<script>\n{_asset('view3d.js')}</script>\n</body></html>\n"
    )
    return page, stats


def _image_height(preset: str) -> int:
    """Pixel height of the preset's images (the hero crop depends on it); 1080 if unknown."""
    if not preset:
        return 1080
    try:
        from pipeline.presets import get_preset

        return int(get_preset(preset).height)
    except (ValueError, KeyError, ImportError):
        return 1080


def _plain(s: str) -> str:
    return re.sub(r"\$[^$]*\$|[*`\\]", "", s).strip()


def _title_slide(r: _Renderer, s: Slide, parts, dividers, accents) -> str:
    lines = [r.inline(Text(x, [(0, s.line + i + 1)])) for i, x in enumerate(s.lines)]
    who = f'<p class="who">{lines[0]}</p>' if lines else ""
    rest = "".join(f'<p class="line">{x}</p>' for x in lines[1:])
    plan = "".join(
        f'<div style="--c:{accents.get(p, "#555")};--c-ink:{text_accent(accents.get(p, "#555"))}">'
        f'<b>Part {roman(p)}</b>{r.inline(d.title)}</div>'
        for p, d in sorted(dividers.items()) if d is not None
    )
    bands = "".join(f'<i style="background:{accents.get(p, "#555")}"></i>' for p in sorted(dividers))
    hero = ""
    for f in s.figures:
        view = r.resolve(f)
        if view:
            r.stats.images += 1
            top, bottom = hero_crop(r.image_height)
            # the window shows the picture between the figure's title band and its caption band
            window = view.aspect / (1 - top - bottom)
            hero = (f'<div class="hero" style="aspect-ratio:{window:.4f}"><img src="{_url(view.steps[-1])}" '
                    f'alt="{html.escape(view.title)}" style="margin-top:{-100 * top / view.aspect:.3f}%"></div>')
    return (f'<div class="inner"><div class="bands">{bands}</div><h1>{r.inline(s.title)}</h1>{who}{rest}'
            f'<div class="plan">{plan}</div>{hero}</div>')
