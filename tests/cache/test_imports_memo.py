"""`cache.imports_of` remembers a file's imports by its content (across processes, .cache/imports.json):
an edit is seen at once, whatever the file's size or mtime."""

from __future__ import annotations

import json
import os

from pipeline import cache


def test_an_edit_changes_the_imports_even_with_the_same_size_and_mtime(tmp_path, monkeypatch):
    monkeypatch.setattr(cache, "_imports_path", lambda: tmp_path / "imports.json")
    monkeypatch.setattr(cache, "_imports", {})
    monkeypatch.setattr(cache, "_imports_dirty", [])
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "aa.py").write_text("")
    (pkg / "bb.py").write_text("")
    mod = pkg / "m.py"
    mod.write_text("import pkg.aa\n")
    assert cache.imports_of(mod, tmp_path) == {"pkg.aa"}
    cache.save_imports_memo()
    stored = json.loads((tmp_path / "imports.json").read_text())
    assert any(k.startswith(str(mod)) and v == ["pkg.aa"] for k, v in stored.items())
    st = mod.stat()
    mod.write_text("import pkg.bb\n")  # same size
    os.utime(mod, ns=(st.st_atime_ns, st.st_mtime_ns))  # and the same mtime
    assert cache.imports_of(mod, tmp_path) == {"pkg.bb"}
    cache.save_imports_memo()
    stored = json.loads((tmp_path / "imports.json").read_text())
    assert [v for k, v in stored.items() if k.startswith(str(mod))] == [["pkg.bb"]], "the stale entry is dropped"


def test_a_fresh_process_reads_the_remembered_imports(tmp_path, monkeypatch):
    monkeypatch.setattr(cache, "_imports_path", lambda: tmp_path / "imports.json")
    monkeypatch.setattr(cache, "_imports_dirty", [])
    (tmp_path / "pkg").mkdir()
    mod = tmp_path / "pkg" / "m.py"
    mod.write_text("import json\n")
    monkeypatch.setattr(cache, "_imports", {})
    cache.imports_of(mod, tmp_path)
    cache.save_imports_memo()
    monkeypatch.setattr(cache, "_imports", {})  # as a new process starts
    calls = []
    monkeypatch.setattr(cache, "_parse_imports", lambda *a: calls.append(a) or set())
    assert cache.imports_of(mod, tmp_path) == {"json"} and calls == []
