"""three.js for the deck's 3D views: installed from the npm registry with `npm ci` (versions pinned in
pipeline/deck/viewer/package-lock.json: three 0.187.0, esbuild 0.28.2) and bundled by esbuild into
one classic script, `three-viewer.js`, that sets `window.DeckThree`.

A classic script because the deck opens from file://, where Chromium refuses ES-module imports
from files (origin "null").  The bundle is cached by the hash of package.json, the lock and the
entry file (`figures/.deck-cache/three/<hash>/three-viewer.js`): npm runs once per machine and
version, never on a text-only rebuild.  Needs node and npm (on the machine image) and the npm
registry the first time; without them the deck is built without 3D views and says why.

    python -m pipeline.deck.three        build (or find) the bundle and print its path
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from pipeline.config import paths

VIEWER = Path(__file__).resolve().parent / "viewer"
SOURCES = ("package.json", "package-lock.json", "entry.js")
BUNDLE = "three-viewer.js"
NPM_TIMEOUT = 300  # seconds: a cold npm ci fetches ~12 MB


class ThreeUnavailable(RuntimeError):
    """three.js could not be installed or bundled (no npm, no registry, ...); the message says what to do."""


def bundle_key() -> str:
    h = hashlib.sha256()
    for name in SOURCES:
        h.update(name.encode())
        h.update((VIEWER / name).read_bytes())
    return h.hexdigest()[:20]


def cache_dir() -> Path:
    return paths().figures / ".deck-cache" / "three"


def bundle_path() -> Path:
    """Where the bundle of the current pinned versions lives (it may not exist yet)."""
    return cache_dir() / bundle_key() / BUNDLE


def ensure_bundle(log=None) -> Path:
    """The bundle, installing and bundling it first if needed.  Raises ThreeUnavailable saying why."""
    target = bundle_path()
    if target.is_file():
        return target
    log = log or (lambda msg: print(msg, file=sys.stderr))
    npm = shutil.which("npm")
    if npm is None:
        raise ThreeUnavailable("npm is not installed (the deck's 3D views need node and npm to install three.js "
                               "once; Debian: apt-get install nodejs npm)")
    target.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=".build.", dir=target.parent))
    try:
        for name in SOURCES:
            shutil.copyfile(VIEWER / name, work / name)
        log("deck: installing three.js for the 3D views (npm ci, once per version) ...")
        env = dict(os.environ, npm_config_update_notifier="false", npm_config_fund="false",
                   npm_config_audit="false")
        # --ignore-scripts: esbuild's postinstall only swaps its JS launcher for the binary
        _run([npm, "ci", "--ignore-scripts", "--no-audit", "--no-fund", "--loglevel=error"], work, env, "npm ci")
        esbuild = work / "node_modules" / ".bin" / "esbuild"
        out = work / BUNDLE
        _run([str(esbuild), "entry.js", "--bundle", "--format=iife", "--minify", "--target=es2020",
              "--legal-comments=eof", f"--outfile={out.name}", "--log-level=error"], work, env, "esbuild")
        tmp = target.with_name(f".{BUNDLE}.{os.getpid()}.tmp")
        shutil.copyfile(out, tmp)
        os.replace(tmp, target)
        return target
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _run(cmd: list[str], cwd: Path, env: dict, what: str) -> None:
    try:
        res = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=NPM_TIMEOUT)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise ThreeUnavailable(f"{what} failed: {exc}") from None
    if res.returncode != 0:
        tail = "\n".join((res.stderr or res.stdout).strip().splitlines()[-6:])
        raise ThreeUnavailable(f"{what} failed (exit {res.returncode}); is the npm registry reachable?\n{tail}")


if __name__ == "__main__":
    try:
        print(ensure_bundle())
    except ThreeUnavailable as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(1)
