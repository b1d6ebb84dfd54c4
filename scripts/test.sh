#!/usr/bin/env bash
# `make test`: setup, unit tests, ci renders, image diffs -- each phase timed.
set -uo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
declare -a names secs
phase() {  # phase NAME COMMAND...
  local name=$1; shift
  local t0=$SECONDS
  "$@"
  local rc=$?
  names+=("$name"); secs+=($((SECONDS - t0)))
  return $rc
}
summary() {
  printf '\nmake test timing:'
  for i in "${!names[@]}"; do printf ' %s %ss,' "${names[$i]}" "${secs[$i]}"; done
  printf ' total %ss\n' "$SECONDS"
}
trap summary EXIT
phase setup bash scripts/bootstrap.sh || exit 1
phase unit "$PY" -m pytest -q tests || exit 1
phase renders "$PY" -m pipeline build --quality ci --no-progress || exit 1
phase diffs "$PY" -m pipeline diff --no-progress || exit 1
