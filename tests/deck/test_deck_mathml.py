"""LaTeX -> MathML: the tutorial's formulas convert, mistakes are refused, output suits MathML Core."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

from pipeline.deck.mathml import MATHML_NS, MathError, to_mathml

SEED_FORMULAS = [
    r"R_{2}(\theta) = \begin{bmatrix} \widehat{\mathbf{T}} & \widehat{\mathbf{N}} \end{bmatrix}",
    r"R_2(a,b) = \begin{bmatrix} a^2 - b^2 & -2ab \\ 2ab & a^2 - b^2 \end{bmatrix}",
    r"\dot{\hat{\mathbf{T}}} = 2 \begin{bmatrix} a & -b \\ b & a \end{bmatrix}"
    r" \begin{bmatrix} \dot{a} \\ \dot{b} \end{bmatrix}",
    r"\begin{bmatrix} \dot{a} \\ \dot{b} \end{bmatrix} = \frac{1}{2}"
    r" \begin{bmatrix} 0 & -\kappa \\ +\kappa & 0 \end{bmatrix} \cdot \begin{bmatrix} a \\ b \end{bmatrix}",
    r"\left[\begin{array}{cc} \widehat{\mathbf{T}} & \widehat{\mathbf{N}} \end{array}\right]",
    r"R_3(\theta, \hat{\mathbf{n}}) \stackrel{?}{=} R_3(q_0, q_1, q_2, q_3)",
    r"q(\theta, \hat{\mathbf{n}}) = (\cos \frac{\theta}{2}, \ \hat{\mathbf{n}} \sin \frac{\theta}{2})",
    r"q' * q = (q'_0 q_0 - \vec{\mathbf{q}'} \cdot \vec{\mathbf{q}},"
    r" q'_0 \vec{\mathbf{q}} + q_0 \vec{\mathbf{q}'} + \vec{\mathbf{q}'} \times \vec{\mathbf{q}})",
    r"(a',b')*(a,b) \cong (a'+ib')(a+ib)",
    r"\begin{bmatrix} [q*p]_0 \\ [q*p]_1 \end{bmatrix}",
    r"q = e^{(\mathbf{I} \cdot \hat{\mathbf{n}}\theta/2)}",
]


def parse(mathml: str) -> ET.Element:
    return ET.fromstring(mathml)


@pytest.mark.parametrize("latex", SEED_FORMULAS)
def test_seed_formulas_convert_to_wellformed_mathml(latex):
    out = to_mathml(latex, display=True)
    root = parse(out)
    assert root.tag == f"{{{MATHML_NS}}}math" and root.get("display") == "block"
    assert root.get("data-latex") == latex.strip()
    text = "".join(root.itertext())
    assert "\\" not in text


def test_inline_and_block():
    assert parse(to_mathml("x")).get("display") == "inline"
    assert parse(to_mathml("x", display=True)).get("display") == "block"


@pytest.mark.parametrize("latex, message", [
    (r"\foo{x}", r"unknown command \foo"),
    (r"a \label{x}", r"unknown command \label"),
    (r"a^{b", "unbalanced braces"),
    (r"a}", "unbalanced braces"),
    (r"\frac{1}{", "unbalanced braces"),
    (r"x^", "^ or _ without an argument"),
    (r"\mathbf", "unexpected end"),
    (r"\left[ x", r"\left without a matching \right"),
    (r"\begin{foo} a \end{foo}", "unknown environment {foo}"),
    (r"\begin{bmatrix} a \end{pmatrix}", "do not match"),
    (r"a & b", "'&' outside a matrix"),
    ("", "empty formula"),
])
def test_bad_latex_is_refused(latex, message):
    with pytest.raises(MathError, match=None) as info:
        to_mathml(latex)
    assert message in str(info.value)


def test_fixups_for_mathml_core():
    neg = to_mathml(r"a\!b")
    assert "negativethinmathspace" not in neg and 'width="-0.1667em"' in neg
    cos = parse(to_mathml(r"\cos\theta + \cos(\theta) + \cos^2\theta"))
    # a thin space after \cos before a letter, none before a parenthesis
    tags = [el.tag.split("}")[1] for el in cos.iter()]
    assert tags.count("mspace") == 2
    unary = to_mathml(r"= -\kappa")
    assert '<mo form="prefix">' in unary
    slash = [el for el in parse(to_mathml(r"d\theta/dt")).iter(f"{{{MATHML_NS}}}mo") if el.text == "/"]
    assert slash and slash[0].get("lspace") == "0" and slash[0].get("rspace") == "0"


NS = f"{{{MATHML_NS}}}"


def tag(el) -> str:
    return el.tag.removeprefix(NS)


def text(el) -> str:
    return "".join(el.itertext()).strip()


def test_primes_sit_on_the_base_line():
    """x' and x'^2: the prime is an operator on the base line, not a tiny superscript."""
    root = parse(to_mathml(r"\phi'^2 + a'"))
    for el in root.iter():
        if tag(el) in ("msup", "msubsup"):
            assert text(list(el)[-1]) != "\u2032", "a prime left as a superscript"
    primes = [el for el in root.iter(NS + "mo") if el.text == "\u2032"]
    assert len(primes) == 2
    sup = next(root.iter(NS + "msup"))  # phi'^2: (phi ') squared
    assert [tag(k) for k in sup] == ["mrow", "mrow"] and text(sup[0]) == "\u03d5\u2032" and text(sup[1]) == "2"


@pytest.mark.parametrize("latex", [r"q'_0", r"q_0'", r"\hat{\mathbf{N}}_1'"])
def test_a_primed_subscripted_letter_keeps_its_subscript(latex):
    """q'_0 (slides 32-35, 57): the subscript belongs to the letter, under the prime (TeX's
    q'_0), not to the prime -- msub(mrow(q ′), 0) drew q′ then ₀."""
    root = parse(to_mathml(latex))
    (el,) = [e for e in root.iter() if tag(e) in ("msub", "msup", "msubsup")]
    assert tag(el) == "msubsup"
    base, sub, sup = list(el)
    assert "\u2032" not in text(base) and text(sub) in ("0", "1")
    assert text(sup) == "\u2032"
    # the prime at full size in a box of no height: the row is no taller than q_0's
    assert tag(sup) == "mpadded" and sup.get("scriptlevel") == "0"
    assert sup.get("height") == "0" and sup.get("depth") == "0" and sup.get("voffset", "").startswith("-")


def test_vec_is_a_small_accent_arrow():
    """\\vec (slides 35-38, 44, 48, 65): latex2mathml stretches a full-size arrow over the
    letter; TeX's is a small accent."""
    root = parse(to_mathml(r"\vec{\mathbf{q}} \cdot \vec{p}"))
    overs = list(root.iter(NS + "mover"))
    assert len(overs) == 2
    for m in overs:
        base, arrow = list(m)
        assert m.get("accent") == "true" and arrow.text == "\u2192"
        assert arrow.get("stretchy") == "false"
        assert float(arrow.get("mathsize").rstrip("%")) < 100
    # \overrightarrow is meant to stretch: left alone
    (m,) = parse(to_mathml(r"\overrightarrow{AB}")).iter(NS + "mover")
    assert m.get("accent") is None and list(m)[1].get("mathsize") is None


def test_underbraces_cover_their_terms_and_stretch():
    """Slide 71: each brace sits under exactly its own terms, with its label under it, and is
    marked stretchy (the page's script then sizes it to its base, see the browser test)."""
    root = parse(to_mathml(r"\eta = \operatorname{diag}(\underbrace{+1, \dots, +1}_{p}, "
                           r"\underbrace{-1, \dots, -1}_{q})"))
    braces = [m for m in root.iter(NS + "munder") if tag(list(m)[1]) == "mo" and list(m)[1].text == "\u23df"]
    assert len(braces) == 2
    outer = [m for m in root.iter(NS + "munder") if list(m)[0] in braces]
    assert [text(list(m)[1]) for m in outer] == ["p", "q"]
    assert [text(list(m)[0]) for m in braces] == ["+1,\u2026,+1", "\u22121,\u2026,\u22121"]
    assert all(list(m)[1].get("stretchy") == "true" for m in braces)
    (over,) = [m for m in parse(to_mathml(r"\overbrace{a+b}^{n}")).iter(NS + "mover") if tag(list(m)[1]) == "mo"]
    assert list(over)[1].text == "\u23de" and list(over)[1].get("stretchy") == "true"


def test_bars_are_ordinary_symbols():
    """|q| = 1 (slides 44, 57, 59): in TeX a bar is an ordinary symbol; MathML Core gave the
    closing bar, in the middle of the row, the spacing of an infix operator."""
    root = parse(to_mathml(r"|q| = 1, \quad \|x\| \le |\vec{\mathbf{q}}|"))
    bars = [el for el in root.iter(NS + "mo") if el.text in ("|", "\u2016")]
    assert len(bars) == 6
    assert all(b.get("lspace") == "0" and b.get("rspace") == "0" for b in bars)
    eq = [el for el in root.iter(NS + "mo") if el.text == "="]
    assert eq and eq[0].get("lspace") is None  # the relation keeps its spacing
    fence = [el for el in parse(to_mathml(r"\left| x \right|")).iter(NS + "mo")]
    assert all(f.get("stretchy") == "true" and f.get("lspace") is None for f in fence)
    (mid,) = parse(to_mathml(r"a \mid b")).iter(NS + "mo")
    assert mid.get("lspace") is None  # \mid is a relation: spaced


def test_every_formula_in_the_slides_converts():
    """All LaTeX in scenes/part*.md converts (the deck build would fail otherwise)."""
    from pipeline.deck.build import SLIDES
    from pipeline.deck.page import render_page
    from pipeline.deck.slides import parse_dir

    parts, problems = parse_dir(SLIDES)
    assert problems == []
    _, stats = render_page(parts, lambda f: None)
    assert [str(p) for p in stats.problems] == []
    assert stats.equations > 100
