"""The package's shape (docs/design.md §2): layers import only downwards, no import cycles, every test runs.

The import walk (`pipeline.cache.imports_of`, the same walk that keys the cache on every module a
figure imports) reads every `pipeline/**/*.py` with `ast`, module-level and function-level imports
alike, and resolves relative imports (`from . import quaternion`, `from .frames import x`) to the
modules they name.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

from pipeline.cache import imports_of

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "pipeline"

# The layer order; a module may import its own layer and the ones before it.
LAYERS = {
    "base": ("pipeline", "pipeline.checks", "pipeline.config", "pipeline.files", "pipeline.palette",
             "pipeline.presets"),
    "algebra": ("pipeline.algebra",),
    "geometry": ("pipeline.geometry",),
    "stage": ("pipeline.stage",),
    "render": ("pipeline.render",),
    "figures/cache": ("pipeline.figures", "pipeline.cache", "pipeline.executor", "pipeline.distributed",
                      "pipeline.scene", "pipeline.lint"),
    "deck/compare": ("pipeline.deck", "pipeline.compare"),
    "cli": ("pipeline.cli", "pipeline.__main__"),
}
ORDER = list(LAYERS)


def module_name(path: Path, root: Path = ROOT) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def layer_of(module: str) -> str | None:
    best, best_len = None, -1
    for layer, prefixes in LAYERS.items():
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > best_len:
                best, best_len = layer, len(p)
    return best


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    graph = {}
    for path in sorted((root / "pipeline").rglob("*.py")):
        graph[module_name(path, root)] = {m for m in imports_of(path, root) if m == "pipeline" or
                                          m.startswith("pipeline.")}
    return graph


def layer_violations(graph: dict[str, set[str]]) -> list[str]:
    bad = []
    for mod, deps in sorted(graph.items()):
        mine = layer_of(mod)
        if mine is None:
            bad.append(f"{mod} is in no layer (add it to LAYERS)")
            continue
        for d in sorted(deps):
            theirs = layer_of(d)
            if theirs is None:
                bad.append(f"{mod} imports {d}, which is in no layer")
            elif ORDER.index(theirs) > ORDER.index(mine):
                bad.append(f"{mod} ({mine}) imports {d} ({theirs}): against the layer order")
    return bad


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every strongly connected component with more than one module (Tarjan), plus self-imports."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in graph:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in graph.get(v, ()):
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_layers_import_only_downwards():
    assert layer_violations(import_graph()) == []


def test_no_import_cycle():
    assert cycles(import_graph()) == []


def test_the_walk_sees_relative_and_function_level_imports(tmp_path):
    pkg = tmp_path / "pipeline"
    (pkg / "algebra").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "algebra" / "__init__.py").write_text("")
    (pkg / "algebra" / "a.py").write_text("from . import b\nfrom .b import x\n")
    (pkg / "algebra" / "b.py").write_text("def f():\n    from pipeline.cli import main\n")
    (pkg / "cli.py").write_text("from pipeline.algebra import a\n")
    graph = import_graph(tmp_path)
    assert graph["pipeline.algebra.a"] == {"pipeline.algebra.b"}
    assert graph["pipeline.algebra.b"] == {"pipeline.cli"}
    assert layer_violations(graph) == [
        "pipeline.algebra.b (algebra) imports pipeline.cli (cli): against the layer order"]
    (pkg / "algebra" / "b.py").write_text("from . import a\n")
    assert cycles(import_graph(tmp_path)) == [["pipeline.algebra.a", "pipeline.algebra.b"]]


# Outside packages each low layer may use (the standard library is always allowed).
THIRD_PARTY = {
    "algebra": ("numpy", "scipy"),
    "geometry": ("numpy", "trimesh"),
    "base": ("numpy",),
}


@pytest.mark.parametrize("layer", sorted(THIRD_PARTY))
def test_low_layers_use_only_their_packages(layer):
    allowed = THIRD_PARTY[layer]
    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if layer_of(module_name(path)) != layer:
            continue
        for m in imports_of(path, ROOT):
            top = m.split(".")[0]
            if top != "pipeline" and top not in sys.stdlib_module_names and top not in allowed:
                bad.append(f"{module_name(path)} imports {m}")
    assert bad == []


def test_no_module_imports_another_modules_private_names():
    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("pipeline")):
                bad += [f"{module_name(path)} imports {node.module}.{a.name}" for a in node.names
                        if a.name.startswith("_") and a.name != "__version__"]
    assert bad == []


def test_no_folder_is_named_build():
    hits = [str(p.relative_to(ROOT)) for base in (PACKAGE, ROOT / "tests") for p in base.rglob("build") if p.is_dir()]
    assert hits == []


def test_every_test_file_is_collected():
    """pytest's defaults skip some folder names (build, dist, ...): every test_*.py must be collected."""
    files = {str(p.relative_to(ROOT)) for p in (ROOT / "tests").rglob("test_*.py")}
    r = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "tests"], cwd=ROOT,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    collected = {m.group(1) for m in re.finditer(r"^(tests/\S+?\.py)::", r.stdout, re.M)}
    assert files - collected == set(), "not collected by `make test`"


@pytest.mark.parametrize("doc", ["docs/design.md"])
def test_every_cited_design_section_exists(doc):
    """Every "docs/design.md §N" cited in the code names a section heading of that file."""
    text = (ROOT / doc).read_text(encoding="utf-8")
    sections = set(re.findall(r"^#+\s+(\d+(?:\.\d+)?)[.\s]", text, re.M))
    cited = {}
    for path in [*PACKAGE.rglob("*.py"), *(ROOT / "scenes").rglob("*.py"), *(ROOT / "tests").rglob("*.py"),
                 *(ROOT / "bench").rglob("*.py")]:
        src = path.read_text(encoding="utf-8")
        for m in re.finditer(r"design\.md\s*((?:§\s*\d+(?:\.\d+)?[,\s]*(?:and\s+)?)+)", src):
            for n in re.findall(r"§\s*(\d+(?:\.\d+)?)", m.group(1)):
                cited.setdefault(n, str(path.relative_to(ROOT)))
    missing = {n: where for n, where in cited.items() if n not in sections}
    assert cited and not missing, f"cited sections missing from {doc}: {missing}"


def test_no_reference_to_a_design_file_outside_the_repo():
    """Docstrings cite docs/design.md (in the repo), never a bare DESIGN.md or 'the seed's rule'."""
    bad = []
    for path in [*PACKAGE.rglob("*.py"), *(ROOT / "scenes").rglob("*.py"), *(ROOT / "tests").rglob("*.py"),
                 *(ROOT / "bench").rglob("*.py")]:
        if path == Path(__file__):
            continue
        for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if re.search(r"(?<!docs/)DESIGN(\.md)?\s*§|DESIGN\.md|the seed's rule", line):
                bad.append(f"{path.relative_to(ROOT)}:{i}: {line.strip()}")
    assert bad == []
