#!/usr/bin/env bash
# Sets up what `make figures` and `make test` need on a fresh machine:
#   1. a working libLLVM (>= 17) for Dr.Jit's LLVM backend (Debian: libllvm19), where we can;
#   2. the venv .venv with the exact versions of requirements.lock, and this project.
# Safe to re-run; it does only what is missing.
set -euo pipefail
cd "$(dirname "$0")/../.."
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
