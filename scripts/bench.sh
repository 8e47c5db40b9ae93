#!/usr/bin/env bash
# Run every benchmarks/bench_*.py; each prints one JSON object as its last stdout line.
# Collects those lines into out/bench.json (one object keyed by benchmark name).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PY="$ROOT/.venv/bin/python"
mkdir -p "$ROOT/out" "$ROOT/.venv/logs"
# The benchmarks' anchors (Robotics Toolbox, Unified Planning with pyperplan) are the `bench`
# extra: installed here when missing (idempotent; a second run only checks the imports).
if ! "$PY" -c "import roboticstoolbox, unified_planning, up_pyperplan" >/dev/null 2>&1; then
  echo "[bench] installing the bench extra (log: .venv/logs/bench-pip.log)" >&2
  if ! "$PY" -m pip install -e "$ROOT[bench]" >"$ROOT/.venv/logs/bench-pip.log" 2>&1; then
    echo "[bench] installing the bench extra failed; see .venv/logs/bench-pip.log" >&2
    exit 1
  fi
fi
shopt -s nullglob
benches=("$ROOT"/benchmarks/bench_*.py)
if [ ${#benches[@]} -eq 0 ]; then
  echo "[bench] no benchmarks/bench_*.py yet" >&2
  exit 0
fi
status=0
results="{}"
for b in "${benches[@]}"; do
  name=$(basename "$b" .py)
  echo "[bench] $name" >&2
  if out=$("$PY" "$b" | tee /dev/stderr | tail -n 1); then
    results=$("$PY" -c 'import json,sys; r=json.loads(sys.argv[1]); r[sys.argv[2]]=json.loads(sys.argv[3]); print(json.dumps(r))' "$results" "$name" "$out")
  else
    echo "[bench] $name FAILED" >&2
    status=1
  fi
done
echo "$results" >"$ROOT/out/bench.json"
echo "[bench] figures in out/bench.json" >&2
exit $status
