"""LaTeX -> MathML at build time (latex2mathml), strict: what does not convert is an error.

latex2mathml raises on some malformed input but passes other mistakes through silently
(an unknown `\\command` becomes `<mi>\\command</mi>`, an unknown environment is dropped,
an unbalanced brace is ignored, `&` outside a matrix yields invalid markup).  `to_mathml`
checks for all of these and raises `MathError` with a message for a person.  It also fixes
the output up for MathML Core (what Chromium, Firefox and Safari render natively): named
space widths such as `negativethinmathspace` become lengths, and wide accents are marked
as accents.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from functools import lru_cache

from latex2mathml import commands as _commands
from latex2mathml import exceptions as _exc
from latex2mathml.converter import convert as _convert

MATHML_NS = "http://www.w3.org/1998/Math/MathML"

ENVIRONMENTS = frozenset(m.lstrip("\\") for m in _commands.MATRICES)

_NAMED_SPACES = {  # MathML 3 named lengths (not in MathML Core) -> em
    "veryverythinmathspace": 1 / 18, "verythinmathspace": 2 / 18, "thinmathspace": 3 / 18,
    "mediummathspace": 4 / 18, "thickmathspace": 5 / 18, "verythickmathspace": 6 / 18,
    "veryverythickmathspace": 7 / 18,
}

_MESSAGES = {
    _exc.NumeratorNotFoundError: r"\frac is missing its numerator",
    _exc.DenominatorNotFoundError: r"\frac is missing its denominator",
    _exc.ExtraLeftOrMissingRightError: r"\left without a matching \right",
    _exc.MissingSuperScriptOrSubscriptError: "^ or _ without an argument",
    _exc.DoubleSubscriptsError: "double subscript (write x_{ab} or {x_a}_b)",
    _exc.DoubleSuperscriptsError: "double superscript (write x^{ab} or {x^a}^b)",
    _exc.NoAvailableTokensError: "unexpected end of the formula (a command is missing its argument)",
    _exc.MissingEndError: r"\begin{...} without a matching \end{...}",
    _exc.InvalidAlignmentError: "invalid column alignment in an array",
    _exc.InvalidWidthError: "invalid width",
    _exc.LimitsMustFollowMathOperatorError: r"\limits must follow a math operator",
}


_FUNCS = ("sin|cos|tan|cot|sec|csc|sinh|cosh|tanh|arcsin|arccos|arctan|exp|log|ln|det|arg|dim|ker|deg|"
          "gcd|hom|Pr")
_NOT_PAREN = r"(?!<mo stretchy=\"false\">&#x00028;|<mo>&#x00028;|<mo>\()"


class MathError(ValueError):
    """LaTeX that does not convert; the message says why."""


def _check_source(latex: str) -> None:
    depth = 0
    i = 0
    while i < len(latex):
        c = latex[i]
        if c == "\\":
            i += 2  # skip the escaped character (\{, \}, \\, \$ ...)
            continue
        if c == "{":
            depth += 1
        elif c == "}":
            depth -= 1
            if depth < 0:
                raise MathError("unbalanced braces: a '}' closes nothing")
        i += 1
    if depth > 0:
        raise MathError(f"unbalanced braces: {depth} '{{' never closed")
    begins = re.findall(r"\\begin\s*\{([^}]*)\}", latex)
    ends = re.findall(r"\\end\s*\{([^}]*)\}", latex)
    for env in begins + ends:
        if env not in ENVIRONMENTS:
            raise MathError(f"unknown environment {{{env}}} (known: {', '.join(sorted(ENVIRONMENTS))})")
    if sorted(begins) != sorted(ends):
        raise MathError(r"\begin{...} and \end{...} do not match")


def _check_output(mathml: str) -> ET.Element:
    try:
        root = ET.fromstring(mathml)
    except ET.ParseError:
        if re.search(r"<m[io]>&</m[io]>", mathml):
            raise MathError("'&' outside a matrix or array (write \\& for an ampersand)") from None
        raise MathError("the converter produced invalid MathML") from None
    for el in root.iter():
        text = el.text or ""
        m = re.search(r"\\[A-Za-z]+|\\", text)
        if m:
            raise MathError(f"unknown command {m.group(0)}")
        if el.tag == f"{{{MATHML_NS}}}merror":
            raise MathError("the converter reported an error")
    return root


def _fix_up(mathml: str) -> str:
    def space(m):
        name = m.group(2)
        sign = -1.0 if name.startswith("negative") else 1.0
        em = _NAMED_SPACES.get(name.removeprefix("negative"))
        return m.group(0) if em is None else f'{m.group(1)}="{sign * em:.4g}em"'

    mathml = re.sub(r'(width|lspace|rspace)="((?:negative)?[a-z]+mathspace)"', space, mathml)
    # \widehat and \widetilde: an accent, so it sits on the letter, not above it.
    mathml = re.sub(r"<mover>(<mrow>(?:(?!</?mover).)*?</mrow><mo>&#x0005E;</mo></mover>)",
                    r'<mover accent="true">\1', mathml)
    mathml = re.sub(r"<mover>(<mrow>(?:(?!</?mover).)*?</mrow><mo>&#x0007E;</mo></mover>)",
                    r'<mover accent="true">\1', mathml)
    # TeX spacing that MathML Core does not infer: a thin space after \cos, \exp, ... (not
    # before a parenthesis); unary + and - after another operator; "/" as an ordinary symbol.
    mathml = re.sub(rf"(?<!<msup>)(?<!<msub>)(?<!<msubsup>)(<mi>(?:{_FUNCS})</mi>){_NOT_PAREN}",
                    r'\1<mspace width="0.1667em" />', mathml)
    mathml = re.sub(rf"(<msup><mi>(?:{_FUNCS})</mi>(?:<mn>[^<]*</mn>|<mi>[^<]*</mi>)</msup>){_NOT_PAREN}",
                    r'\1<mspace width="0.1667em" />', mathml)
    mathml = re.sub(r"<mo>([A-Za-z]{2,})</mo>", r'<mo lspace="0.1667em" rspace="0.1667em">\1</mo>', mathml)
    mathml = re.sub(r"(<mo(?: [^>]*)?>(?!&#x00029;|&#x0005D;|&#x0007C;|&#x02016;|\)|\]|\|)[^<]*</mo>)"
                    r"<mo>(&#x0002B;|&#x02212;|&#x02213;)</mo>", r'\1<mo form="prefix">\2</mo>', mathml)
    mathml = mathml.replace("<mo>&#x0002F;</mo>", '<mo lspace="0" rspace="0">&#x0002F;</mo>')
    return mathml


_PRIMES = {"\u2032", "\u2033", "\u2034"}
_BARS = {"|", "\u2016"}  # | and \| (also \lvert, \rvert, \vert as operators)
_BRACES = {"\u23DF", "\u23DE"}  # \underbrace, \overbrace
_VEC_ARROW = "\u2192"
# x'_0: the prime, at full size in a zero-height box (so the row is no taller than x_0's),
# is lowered from the superscript position by this much to the height of the base-line
# prime of x' -- measured in Chromium with DejaVu Math TeX Gyre, the embedded math font.
PRIME_DROP = "-0.38em"
ET.register_namespace("", MATHML_NS)
_NS = f"{{{MATHML_NS}}}"


def _el(tag: str, attrs: dict | None = None, text: str | None = None, kids=()) -> ET.Element:
    e = ET.Element(_NS + tag, attrs or {})
    e.text = text
    e.extend(kids)
    return e


def _is_prime(el) -> bool:
    return el.tag in (_NS + "mi", _NS + "mo") and (el.text or "").strip() in _PRIMES and len(el) == 0


def _prime_mo(text: str) -> ET.Element:
    return _el("mo", {"lspace": "0", "rspace": "0"}, text.strip())


def _fix_script(el) -> ET.Element | None:
    """Primes.  latex2mathml writes x' as a superscript U+2032, which Unicode math fonts
    already draw raised and small: as a script it comes out tiny and high.

        x'      msup(x, ′)            ->  mrow(x ′)            the prime on the base line
        x'^2    msup(x, mrow(′ 2))    ->  msup(mrow(x ′), 2)
        x'_0    msubsup(x, 0, ′)      ->  msubsup(x, 0, ′ at full size, lowered, no height)

    x'_0 keeps the subscript under the prime, against the letter (TeX's q'_0), rather
    than after it (q′ then ₀: the subscript would belong to the prime)."""
    kids = list(el)
    if el.tag == _NS + "msup" and len(kids) == 2:
        base, sup = kids
        if _is_prime(sup):
            return _el("mrow", kids=[base, _prime_mo(sup.text)])
        if sup.tag == _NS + "mrow" and len(sup) > 1 and _is_prime(sup[0]):
            mark = sup[0]
            sup.remove(mark)
            return _el("msup", kids=[_el("mrow", kids=[base, _prime_mo(mark.text)]), sup])
    elif el.tag == _NS + "msubsup" and len(kids) == 3 and _is_prime(kids[2]):
        base, sub, sup = kids
        raised = _el("mpadded", {"voffset": PRIME_DROP, "height": "0", "depth": "0", "scriptlevel": "0"},
                     kids=[_prime_mo(sup.text)])
        return _el("msubsup", kids=[base, sub, raised])
    return None


def _fix_tree(mathml: str) -> str:
    """Structural fix-ups, on the element tree:

    - primes (see `_fix_script`);
    - ``\\vec``: latex2mathml stretches a full-size arrow over the letter; TeX's \\vec is a
      small accent arrow, so: an accent, not stretchy, at 70%;
    - ``\\underbrace`` / ``\\overbrace``: the brace is marked stretchy, explicitly.  (Chromium
      lays a stretched brace out at the width of one unstretched glyph and clips its ink to
      that box, so it came out "one term off"; the page's script gives each stretchy
      under/over operator the width of its base, see deck.js ``fixBraces``.);
    - ``|`` and ``\\|``: ordinary symbols in TeX (no space either side).  MathML Core gives a
      bar in the middle of a row the infix form, with operator spacing: |q| = 1 got a wide
      gap before the closing bar.  Bars from \\left| ... \\right| (stretchy fences) stay.
    """
    needs = any(c in mathml for c in ("&#x02032;", "&#x02033;", "&#x02034;", "&#x02192;", "&#x023DF;",
                                      "&#x023DE;", "&#x23DF;", "&#x23DE;", "&#x0007C;", "&#x02016;"))
    if not needs:
        return mathml
    root = ET.fromstring(mathml)
    changed = True
    while changed:  # scripts can nest (x'_0 inside x'^2): repeat until nothing changes
        changed = False
        for parent in root.iter():
            for idx, el in enumerate(list(parent)):
                new = _fix_script(el)
                if new is not None:
                    new.tail = el.tail
                    parent[idx] = new
                    changed = True
    for el in root.iter():
        kids = list(el)
        if el.tag == _NS + "mover" and len(kids) == 2 and kids[1].tag == _NS + "mo" \
                and kids[1].text == _VEC_ARROW and kids[1].get("stretchy") == "true":
            el.set("accent", "true")
            kids[1].set("stretchy", "false")
            kids[1].set("mathsize", "70%")
        if el.tag in (_NS + "munder", _NS + "mover") and len(kids) == 2 and kids[1].tag == _NS + "mo" \
                and (kids[1].text or "").strip() in _BRACES:
            kids[1].set("stretchy", "true")
        if el.tag == _NS + "mo" and (el.text or "").strip() in _BARS and el.get("stretchy") != "true":
            el.set("lspace", "0")
            el.set("rspace", "0")
    return ET.tostring(root, encoding="unicode")


@lru_cache(maxsize=4096)
def to_mathml(latex: str, display: bool = False) -> str:
    """MathML markup for `latex` (block when display), or MathError."""
    src = latex.strip()
    if not src:
        raise MathError("empty formula")
    _check_source(src)
    # latex2mathml reads "\begin{bmatrix}[" as an alignment option, which only the starred
    # (mathtools) environments have: protect a bracket that starts the first cell.
    src_in = re.sub(r"(\\begin\s*\{[pbBvV]?matrix\})(\s*\[)", r"\1{}\2", src)
    try:
        mathml = _convert(src_in, display="block" if display else "inline")
    except Exception as exc:  # latex2mathml signals problems with exception classes
        msg = _MESSAGES.get(type(exc))
        if msg is None:
            words = re.sub(r"(?<!^)(?=[A-Z])", " ", type(exc).__name__).lower().removesuffix(" error")
            msg = f"{words}{': ' + str(exc) if str(exc) else ''}"
        raise MathError(msg) from None
    _check_output(mathml)
    mathml = _fix_tree(_fix_up(mathml))
    # Keep the source for copy/paste and screen readers.
    annotation = src.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    return mathml.replace("<math ", f'<math data-latex="{_attr(annotation)}" ', 1)


def _attr(s: str) -> str:
    return s.replace('"', "&quot;").replace("\n", " ")
