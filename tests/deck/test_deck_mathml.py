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


def test_primes_sit_on_the_base_line():
    root = parse(to_mathml(r"q'_0 + \phi'^2 + a'"))
    ns = f"{{{MATHML_NS}}}"
    for tag in ("msup", "msubsup"):
        for el in root.iter(ns + tag):
            script = list(el)[-1]
            assert (script.text or "") != "\u2032", "a prime left as a superscript"
    primes = [el for el in root.iter(ns + "mo") if el.text == "\u2032"]
    assert len(primes) == 3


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
