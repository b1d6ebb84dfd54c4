"""Parse the slide text: a small Markdown dialect, one file per part (`scenes/partN.md`).

The syntax is documented in pipeline/deck/README.md.  In short:

    % Visualizing Quaternions          title block (one file only, before any heading):
    % Andrew J. Hanson                 title, author, then further lines
    # Fundamentals of Quaternions      the part's divider slide (one per file, first heading)
    ## Frames in 2D {stack}            a slide; optional layout: stack | columns | text
    Text joined across lines.  Blank lines separate blocks.
    - bullet  (two more spaces of indent: a sub-bullet; `1.` numbers)
    > a key idea, boxed
    $$ display LaTeX, may span lines $$
    inline $LaTeX$, **bold**, *italic*, `code`, \\$ \\* \\\\ for literal characters
    ![caption](part1/frames_2d)        a figure; all its steps become steps of the slide
    ![caption](part1/frames_2d#2)      one step (1-based); #1-3 a range; #1,3 a list
    ![caption](part1/belt_trick){video}  the steps as a looping video
    ::: notes                          speaker notes (paragraphs, bullets, inline markup and $math$),
    What to say here.                  shown in the presenter view only, up to a line `:::`
    :::
    <!-- a comment, may span lines -->

This module only reads text; figure ids, steps and LaTeX are checked by the builder, which
knows the registry.  Every problem is a `Problem` with file, line, slide and the text.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

LAYOUTS = ("stack", "columns", "text")
FIGURE_OPTIONS = ("video", "hold", "fade")

_HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*$")
_ATTRS = re.compile(r"\s*\{([^{}]*)\}\s*$")
_FIGURE = re.compile(r"^!\[(?P<cap>(?:[^\]\\]|\\.)*)\]\((?P<ref>[^)]*)\)\s*(?:\{(?P<opts>[^{}]*)\})?\s*$")
_ITEM = re.compile(r"^(?P<indent> *)(?P<marker>[-*+]|\d{1,3}[.)])\s+(?P<text>.*)$")
_REF = re.compile(r"^(?P<id>[^#\s]+)(?:#(?P<steps>[^\s]*))?$")
_NOTES_OPEN = re.compile(r"^:::\s*\{?\s*\.?notes\s*\}?\s*$")  # ::: notes (also pandoc's ::: {.notes})
_FENCE_CLOSE = re.compile(r"^:::\s*$")


@dataclass
class Problem:
    file: Path
    line: int
    slide: str
    text: str
    message: str

    def __str__(self) -> str:
        where = f"{_display_path(self.file)}:{self.line}"
        slide = f' in slide "{self.slide}"' if self.slide else ""
        text = f"\n    {self.text.strip()}" if self.text.strip() else ""
        return f"{where}:{slide} {self.message}{text}"


class DeckError(Exception):
    """The deck cannot be built; `problems` says where and why (file, line, slide, text)."""

    def __init__(self, problems: list[Problem] | str):
        self.problems = [problems] if isinstance(problems, Problem) else problems
        if isinstance(problems, str):
            self.problems = []
            self.summary = problems
        else:
            n = len(self.problems)
            self.summary = f"{n} problem{'s' if n != 1 else ''} in the slides"
        super().__init__(str(self))

    def __str__(self) -> str:
        return "\n".join([self.summary + (":" if self.problems else ""), *(f"  {p}" for p in self.problems)])


def _display_path(p: Path) -> str:
    try:
        return str(Path(p).resolve().relative_to(Path.cwd()))
    except ValueError:
        return str(p)


@dataclass
class Text:
    """Inline text joined from source lines; `starts` maps offsets in `text` to line numbers."""

    text: str
    starts: list[tuple[int, int]] = field(default_factory=list)  # (offset, line)

    def line_at(self, offset: int) -> int:
        line = self.starts[0][1] if self.starts else 0
        for off, ln in self.starts:
            if off <= offset:
                line = ln
        return line

    @property
    def line(self) -> int:
        return self.starts[0][1] if self.starts else 0

    def append(self, more: str, line: int) -> None:
        if self.text:
            self.text += " "
        self.starts.append((len(self.text), line))
        self.text += more


@dataclass
class Paragraph:
    text: Text


@dataclass
class Item:
    text: Text
    children: list = field(default_factory=list)  # ListBlock, Equation, Paragraph (indented under it)


@dataclass
class ListBlock:
    ordered: bool
    items: list[Item] = field(default_factory=list)
    indent: int = 0


@dataclass
class Quote:
    paragraphs: list[Text] = field(default_factory=list)


@dataclass
class Equation:
    latex: str
    line: int


@dataclass
class FigureRef:
    fig_id: str
    steps: list[int] | None  # 1-based; None = all of the figure's steps
    caption: Text
    video: bool
    line: int
    source: str  # the line as written, for messages
    hold: float = 1.0  # video: seconds each step is held
    fade: float = 0.5  # video: seconds of cross-fade between steps
    step_spec: str = ""


@dataclass
class Notes:
    """Speaker notes: shown in the presenter view, never on the slide or in print."""

    blocks: list  # Paragraph and ListBlock (one level of bullets or numbers)
    line: int


@dataclass
class Slide:
    kind: str  # "title", "divider" or "slide"
    title: Text
    file: Path
    line: int
    part: int
    layout: str | None = None
    blocks: list = field(default_factory=list)
    lines: list[str] = field(default_factory=list)  # title block: author, venue, ...
    notes: list[Notes] = field(default_factory=list)

    @property
    def figures(self) -> list[FigureRef]:
        return [b for b in self.blocks if isinstance(b, FigureRef)]


@dataclass
class PartFile:
    path: Path
    part: int
    slides: list[Slide]  # the divider first (and the title slide before it, if this file has one)


def part_number(path: Path) -> int:
    m = re.fullmatch(r"part(\d+)\.md", path.name)
    if not m:
        raise ValueError(f"slide files are named partN.md, not {path.name}")
    return int(m.group(1))


def strip_comments(src: str) -> str:
    """Remove <!-- ... --> comments, keeping line breaks so line numbers stay right."""
    return re.sub(r"<!--.*?-->", lambda m: "\n" * m.group(0).count("\n"), src, flags=re.S)


def parse_steps(spec: str) -> list[int]:
    """'2' -> [2]; '1-3' -> [1, 2, 3]; '1,3,5' -> [1, 3, 5]; 1-based; ValueError if malformed."""
    out: list[int] = []
    for part in spec.split(","):
        part = part.strip()
        m = re.fullmatch(r"(\d+)(?:-(\d+))?", part)
        if not m:
            raise ValueError(f"bad step list {spec!r}: write #2, #1-3 or #1,3,5 (1-based)")
        a, b = int(m.group(1)), int(m.group(2) or m.group(1))
        if a < 1 or b < a:
            raise ValueError(f"bad step range {part!r} in #{spec}: steps count from 1, ranges go up")
        out.extend(range(a, b + 1))
    if len(set(out)) != len(out):
        raise ValueError(f"step list #{spec} repeats a step")
    return out


def parse_file(path: Path, problems: list[Problem]) -> PartFile:
    """Parse one slide file; problems are appended to `problems` (parsing goes on after them)."""
    path = Path(path)
    part = part_number(path)
    lines = strip_comments(path.read_text(encoding="utf-8")).split("\n")
    slides: list[Slide] = []
    title_lines: list[tuple[int, str]] = []
    title_notes: list[Notes] = []
    cur: Slide | None = None

    def problem(line: int, text: str, message: str) -> None:
        problems.append(Problem(path, line, cur.title.text if cur else "", text, message))

    # Per-slide block state.
    para: Text | None = None
    lists: list[ListBlock] = []  # open nested lists, outermost first
    quote: Quote | None = None
    blank = False  # a blank line since the last content line (lists stay open across it)

    def close_blocks() -> None:
        nonlocal para, lists, quote
        para, lists, quote = None, [], None

    def item_for(indent: int) -> Item:
        """The open list item that a line indented by `indent` belongs to."""
        while len(lists) > 1 and lists[-1].indent >= indent:
            lists.pop()
        return lists[-1].items[-1]

    i = 0
    while i < len(lines):
        raw = lines[i].rstrip()
        ln = i + 1
        i += 1
        stripped = raw.strip()
        if not stripped:
            para, quote, blank = None, None, True
            continue
        was_blank, blank = blank, False
        indent = len(raw) - len(raw.lstrip(" "))
        if raw.startswith("%") and cur is None and not slides:
            title_lines.append((ln, raw[1:].strip()))
            continue
        if _NOTES_OPEN.match(stripped):
            close_blocks()
            body, start = [], ln
            while i < len(lines) and not _FENCE_CLOSE.match(lines[i].strip()) and not _HEADING.match(lines[i]):
                body.append((i + 1, lines[i].rstrip()))
                i += 1
            if i >= len(lines) or not _FENCE_CLOSE.match(lines[i].strip()):
                problem(start, raw, "speaker notes opened with '::: notes' are never closed (end them with ':::')")
                continue
            i += 1  # the closing :::
            notes = Notes(_note_blocks(body), start)
            if cur is not None:
                cur.notes.append(notes)
            elif title_lines:  # under the '%' title block: the title slide's notes
                title_notes.append(notes)
            else:
                problem(start, raw, "speaker notes go under the '%' title block or a '# ' / '## ' heading")
            blank = True
            continue
        if stripped.startswith(":::"):
            problem(ln, raw, "unknown ':::' block; speaker notes are '::: notes' ... ':::'")
            continue
        h = _HEADING.match(raw)
        if h:
            close_blocks()
            level, text = len(h.group(1)), h.group(2)
            layout = None
            a = _ATTRS.search(text)
            if a:
                text = text[: a.start()].rstrip()
                layout = a.group(1).strip() or None
            if level == 1:
                if any(s.kind == "divider" for s in slides):
                    problem(ln, raw, "a second '# ' heading: each part file has one divider slide")
                elif any(s.kind == "slide" for s in slides):
                    problem(ln, raw, "the '# ' divider heading must come before the part's slides")
                kind = "divider"
            elif level == 2:
                if not any(s.kind == "divider" for s in slides):
                    problem(ln, raw, "a slide before the part's '# ' divider heading")
                kind = "slide"
            else:
                problem(ln, raw, f"'{'#' * level} ' headings are not used: '# ' divides parts, '## ' starts a slide")
                continue
            if not text:
                problem(ln, raw, "a heading needs a title")
            cur = Slide(kind, Text(text, [(0, ln)]), path, ln, part)
            if layout is not None:
                if kind != "slide" or layout not in LAYOUTS:
                    problem(ln, raw, f"unknown layout {{{layout}}}; slides take {{stack}}, {{columns}} or {{text}}")
                else:
                    cur.layout = layout
            slides.append(cur)
            continue
        if cur is None:
            problem(ln, raw, "text before the first heading (start the file with '# Part title')")
            continue

        m = _ITEM.match(raw)
        # An open list continues with its items and with lines indented under them; an
        # unindented line after a blank line (or after an item's equation) ends it.
        if lists and not m and indent < 2:
            last = lists[-1].items[-1]
            if was_blank or (last.children and isinstance(last.children[-1], Equation)):
                close_blocks()

        if stripped.startswith("$$"):
            body = [stripped[2:]]
            start = ln
            if not (len(stripped) >= 4 and stripped.endswith("$$")):
                while i < len(lines) and not lines[i].rstrip().endswith("$$"):
                    body.append(lines[i])
                    i += 1
                if i >= len(lines):
                    problem(start, raw, "display math opened with $$ is never closed")
                    continue
                body.append(lines[i].rstrip())
                i += 1
            latex = "\n".join(body).strip()
            latex = latex[:-2] if latex.endswith("$$") else latex
            if "$$" in latex:
                problem(start, raw, "one $$ ... $$ block per display equation")
                continue
            eq = Equation(latex.strip(), start)
            if lists and indent >= 2:  # indented under a list item: part of the item
                item_for(indent).children.append(eq)
                para = quote = None
            else:
                close_blocks()
                cur.blocks.append(eq)
            continue

        if stripped.startswith("!["):
            close_blocks()
            fig = _parse_figure(stripped, ln, problem)
            if fig is not None:
                if cur.kind != "slide":
                    problem(ln, raw, "figures go on '## ' slides, not on the divider")
                else:
                    cur.blocks.append(fig)
            continue

        if stripped.startswith(">"):
            body = stripped[1:].strip()
            if quote is None:
                close_blocks()
                quote = Quote()
                cur.blocks.append(quote)
            if not body:
                quote.paragraphs.append(Text(""))
                continue
            if quote.paragraphs and quote.paragraphs[-1].text:
                quote.paragraphs[-1].append(body, ln)
            elif quote.paragraphs:
                quote.paragraphs[-1] = Text(body, [(0, ln)])
            else:
                quote.paragraphs.append(Text(body, [(0, ln)]))
            continue
        if quote is not None:
            quote = None

        if m:
            para = None
            indent = len(m.group("indent"))
            ordered = m.group("marker")[0].isdigit()
            while lists and indent < lists[-1].indent:
                lists.pop()
            if lists and indent > lists[-1].indent and lists[-1].items:
                sub = ListBlock(ordered, indent=indent)
                lists[-1].items[-1].children.append(sub)
                lists.append(sub)
            elif not lists:
                lists.append(ListBlock(ordered, indent=indent))
                cur.blocks.append(lists[-1])
            elif lists[-1].ordered != ordered and indent == lists[-1].indent:
                # switching between bullets and numbers starts a new list at the same level
                fresh = ListBlock(ordered, indent=indent)
                if len(lists) == 1:
                    cur.blocks.append(fresh)
                else:
                    lists[-2].items[-1].children.append(fresh)
                lists[-1] = fresh
            lists[-1].items.append(Item(Text(m.group("text").strip(), [(0, ln)])))
            continue
        if lists:  # a line that belongs to the last item
            item = item_for(indent) if indent >= 2 else lists[-1].items[-1]
            last = item.children[-1] if item.children else None
            if isinstance(last, Paragraph) and not was_blank:
                last.text.append(stripped, ln)
            elif item.children or was_blank:
                item.children.append(Paragraph(Text(stripped, [(0, ln)])))
            else:
                item.text.append(stripped, ln)
            continue
        if para is None:
            para = Text(stripped, [(0, ln)])
            cur.blocks.append(Paragraph(para))
        else:
            para.append(stripped, ln)

    if title_lines:
        ln0 = title_lines[0][0]
        t = Slide("title", Text(title_lines[0][1], [(0, ln0)]), path, ln0, part)
        for ln, text in title_lines[1:]:
            if text.startswith("!["):  # the title slide's picture
                fig = _parse_figure(text, ln, problem)
                if fig is not None:
                    t.blocks.append(fig)
            else:
                t.lines.append(text)
        t.notes = title_notes
        slides.insert(0, t)
    if not any(s.kind == "divider" for s in slides):
        problems.append(Problem(path, 1, "", "", "no '# ' divider heading: the part has no title"))
    for s in slides:
        reported = any(p.file == path and p.line >= s.line and p.slide == s.title.text for p in problems)
        if s.kind == "slide" and not s.blocks and not reported:
            problems.append(Problem(path, s.line, s.title.text, "", "the slide is empty"))
    return PartFile(path, part, slides)


def _note_blocks(body: list[tuple[int, str]]) -> list:
    """The inside of a '::: notes' block: paragraphs (blank lines separate them) and one level
    of '- ' / '1. ' items; an indented line right under an item continues it."""
    blocks: list = []
    para: Text | None = None
    after_blank = False
    for ln, raw in body:
        stripped = raw.strip()
        if not stripped:
            para, after_blank = None, True
            continue
        m = _ITEM.match(raw)
        last = blocks[-1] if blocks else None
        if m:
            ordered = m.group("marker")[0].isdigit()
            if not (isinstance(last, ListBlock) and last.ordered == ordered):
                last = ListBlock(ordered)
                blocks.append(last)
            last.items.append(Item(Text(m.group("text").strip(), [(0, ln)])))
            para = None
        elif isinstance(last, ListBlock) and raw.startswith(" ") and not after_blank:
            last.items[-1].text.append(stripped, ln)
        elif para is None:
            para = Text(stripped, [(0, ln)])
            blocks.append(Paragraph(para))
        else:
            para.append(stripped, ln)
        after_blank = False
    return blocks


def _parse_figure(line: str, ln: int, problem) -> FigureRef | None:
    m = _FIGURE.match(line)
    if not m:
        problem(ln, line, "a figure line looks like ![caption](part1/name#steps){video}, alone on its line")
        return None
    ref = m.group("ref").strip()
    r = _REF.match(ref)
    if not r:
        problem(ln, line, f"bad figure reference {ref!r}: write partN/name, partN/name#2 or partN/name#1-3")
        return None
    steps = None
    spec = r.group("steps")
    if spec is not None:
        try:
            steps = parse_steps(spec)
        except ValueError as exc:
            problem(ln, line, str(exc))
            return None
    caption = m.group("cap").strip()
    fig = FigureRef(r.group("id"), steps, Text(caption, [(0, ln)]), False, ln, line, step_spec=spec or "")
    for opt in (m.group("opts") or "").split():
        key, _, value = opt.partition("=")
        if key not in FIGURE_OPTIONS or (key == "video") == bool(value):
            problem(ln, line, f"unknown figure option {opt!r}; figures take {{video}}, {{video hold=1.5 fade=0.5}}")
            return None
        if key == "video":
            fig.video = True
        else:
            try:
                setattr(fig, key, float(value))
            except ValueError:
                problem(ln, line, f"figure option {key} needs seconds, e.g. {key}=1.5, not {value!r}")
                return None
            if not 0 <= getattr(fig, key) <= 30:
                problem(ln, line, f"figure option {key}={value} must be between 0 and 30 seconds")
                return None
    if (m.group("opts") or "").strip() and not fig.video:
        problem(ln, line, "hold= and fade= only apply to {video} figures")
        return None
    return fig


def parse_dir(slides_dir: Path, parts: list[int] | None = None) -> tuple[list[PartFile], list[Problem]]:
    """Parse every `partN.md` in `slides_dir` (only the given part numbers when `parts`)."""
    slides_dir = Path(slides_dir)
    problems: list[Problem] = []
    files = sorted((p for p in slides_dir.glob("part*.md") if re.fullmatch(r"part\d+\.md", p.name)),
                   key=part_number)
    if parts:
        missing = sorted(set(parts) - {part_number(p) for p in files})
        if missing:
            raise DeckError(f"no slide file for part {', '.join(map(str, missing))} in {slides_dir}")
        files = [p for p in files if part_number(p) in parts]
    if not files:
        raise DeckError(f"no slide files (partN.md) in {slides_dir}")
    out = [parse_file(p, problems) for p in files]
    titled = [pf for pf in out if pf.slides and pf.slides[0].kind == "title"]
    if len(titled) > 1:
        for pf in titled[1:]:
            problems.append(Problem(pf.path, pf.slides[0].line, "", "% " + pf.slides[0].title.text,
                                    f"a second '%' title block (the first is in {titled[0].path.name})"))
    return out, problems
