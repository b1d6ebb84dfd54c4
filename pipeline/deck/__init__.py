"""The slide deck: `scenes/partN.md` -> figures/deck/index.html (offline HTML) and deck.pdf.

    from pipeline.deck import build_deck, DeckError
    build_deck(quality="ci", pdf=True)

Layers: `slides` parses the small Markdown dialect (pipeline/deck/README.md), `mathml` converts
LaTeX to MathML at build time, `page` assembles one self-contained HTML page (inline CSS/JS and
fonts), `video` writes multi-step figures as MP4, `chromium` drives headless Chromium (PDF,
browser tests), `build` ties them to the figure registry and the build cache.
"""

from pipeline.deck.build import DeckResult, build_deck
from pipeline.deck.slides import DeckError, Problem

__all__ = ["DeckError", "DeckResult", "Problem", "build_deck"]
