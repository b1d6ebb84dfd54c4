#!/usr/bin/env bash
# Sets up what `make figures` and `make test` need on a fresh machine:
#   1. a working libLLVM (>= 17) for Dr.Jit's LLVM backend (Debian: libllvm19), where we can;
#   2. the venv .venv with the exact versions of requirements.lock, and this project.
# Safe to re-run; it does only what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3}"
VENV=.venv

say() { printf '[setup] %s\n' "$*" >&2; }

# --- 1. Python -------------------------------------------------------------
if ! command -v "$PY" >/dev/null 2>&1; then
  say "error: $PY not found; install Python 3.11 or newer (Debian: apt-get install python3 python3-venv)"
  exit 1
fi
if ! "$PY" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
  say "error: Python 3.11+ is required, found $("$PY" --version 2>&1)"
  exit 1
fi

# --- 2. libLLVM for Dr.Jit -------------------------------------------------
have_llvm() {
  for f in /usr/lib/x86_64-linux-gnu/libLLVM*.so* /usr/lib/llvm-*/lib/libLLVM*.so* /usr/local/lib/libLLVM*.so*; do
    [ -e "$f" ] || continue
    v=$(basename "$f" | sed -E 's/^libLLVM-?([0-9]+).*/\1/')
    case "$v" in ''|*[!0-9]*) continue ;; esac
    [ "$v" -ge 17 ] && return 0
  done
  return 1
}
if ! have_llvm; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    say "installing libllvm19 (Dr.Jit's LLVM backend needs LLVM >= 17)"
    apt-get update -qq >/dev/null
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libllvm19 >/dev/null \
      || say "warning: apt-get install libllvm19 failed; rendering will fall back to the slower scalar_rgb variant"
  else
    say "warning: no libLLVM >= 17 found and cannot install it here (needs root and apt)."
    say "         Install LLVM 17+ (Debian 12: apt-get install libllvm19) or set DRJIT_LIBLLVM_PATH;"
    say "         until then rendering uses the scalar_rgb variant (about 1.7x slower)."
  fi
fi

# --- 2b. Chromium (and a math font) for the slide deck -----------------------
# `make deck-pdf` prints the deck with headless Chromium, and the deck's browser test
# (tests/deck/test_deck_browser.py, part of `make test`) opens it there.  fonts-dejavu-extra has
# DejaVu Math TeX Gyre, the math font the deck embeds for its MathML.
have_chromium() {
  [ -n "${CHROMIUM:-}" ] && return 0
  for b in chromium chromium-browser google-chrome google-chrome-stable; do
    command -v "$b" >/dev/null 2>&1 && return 0
  done
  return 1
}
deck_pkgs=""
have_chromium || deck_pkgs=" chromium"
[ -e /usr/share/fonts/truetype/dejavu/DejaVuMathTeXGyre.ttf ] || deck_pkgs="$deck_pkgs fonts-dejavu-extra"
if [ -n "$deck_pkgs" ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    say "installing${deck_pkgs} for the slide deck (PDF printing and its browser test)"
    apt-get update -qq >/dev/null 2>&1 || say "warning: apt-get update failed; trying the install anyway"
    # shellcheck disable=SC2086
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $deck_pkgs >/dev/null \
      || say "warning: apt-get install${deck_pkgs} failed; make deck-pdf and the deck's browser test need Chromium"
  else
    say "warning: missing${deck_pkgs} and cannot install it here (needs root and apt)."
    case "$deck_pkgs" in *chromium*)
      say "         make deck-pdf and the deck's browser test need Chromium: install it (Debian/Ubuntu:"
      say "         apt-get install chromium) or set CHROMIUM=/path/to/chrome.  On CI (CI set) that test"
      say "         fails without it; locally it is skipped."
    esac
  fi
fi

# --- 3. the venv -----------------------------------------------------------
stamp="$VENV/.installed"
if [ ! -x "$VENV/bin/python" ]; then
  say "creating $VENV"
  "$PY" -m venv "$VENV"
fi
if [ ! -f "$stamp" ] || [ requirements.lock -nt "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
  say "installing pinned packages from requirements.lock"
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r requirements.lock

  touch "$stamp"
fi
