#!/usr/bin/env bash
# The wheel check of .ci/run: build iras's wheel, install it into a fresh venv outside the
# checkout, and run `iras doctor`, `iras plan paper` and one `iras run` from a folder outside it,
# so nothing can come from the source tree (Prolog sources, data, the URDF are package data).
# Uses the SWI-Prolog that `make setup` chose (its record in the cache); janus-swi is built
# against it. Prints one line per step; exit 1 naming the step that failed (its log beside).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PY="$ROOT/.venv/bin/python"
WORK="$(mktemp -d "${TMPDIR:-/tmp}/iras-wheel-check.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
LOG="$ROOT/.venv/logs"
mkdir -p "$LOG"

step() { echo "[wheel] $*" >&2; }
fail() { echo "[wheel] FAILED: $*" >&2; exit 1; }

SWIPL_EXE=$(sed -n 's/^IRAS_SWIPL=//p' "$ROOT/.venv/iras-swipl.env" 2>/dev/null | head -n1 || true)
if [ -z "$SWIPL_EXE" ]; then
  SWIPL_EXE=$("$PY" -c "from iras.logic.swipl import find_installation as f; print(f().executable)")
fi

step "building the wheel"
"$PY" -m pip wheel --quiet --no-deps -w "$WORK/dist" "$ROOT" >"$LOG/wheel-build.log" 2>&1 \
  || fail "pip wheel; see $LOG/wheel-build.log"
wheel=$(ls "$WORK"/dist/iras-*.whl)

step "installing $(basename "$wheel") into a fresh venv ($WORK/venv)"
"$PY" -m venv "$WORK/venv"
SWIPL="$SWIPL_EXE" PATH="$(dirname "$SWIPL_EXE"):$PATH" "$WORK/venv/bin/python" -m pip install \
  --quiet --no-binary janus-swi "$wheel" >"$LOG/wheel-install.log" 2>&1 \
  || fail "pip install of the wheel; see $LOG/wheel-install.log"

mkdir -p "$WORK/elsewhere"
cd "$WORK/elsewhere"
IRAS="$WORK/venv/bin/iras"
for cmd in "doctor --json" "plan paper --json" "run --seed 1 --json"; do
  step "iras $cmd"
  # shellcheck disable=SC2086
  if ! env -u IRAS_DATA -u IRAS_PROLOG_DIR "$IRAS" $cmd >"$WORK/out.json" 2>"$LOG/wheel-run.log"; then
    cat "$LOG/wheel-run.log" >&2
    fail "iras $cmd; see $LOG/wheel-run.log"
  fi
  "$WORK/venv/bin/python" - "$WORK/out.json" "$ROOT" <<'EOF' || fail "iras $cmd: output"
import json, sys
text = open(sys.argv[1]).read()
d = json.loads(text)
assert d.get("ok", True) is not False and d.get("success", True) is not False, text[:500]
import iras
assert not iras.__file__.startswith(sys.argv[2]), f"iras came from the checkout: {iras.__file__}"
EOF
done
step "ok: the installed wheel plans and runs"
