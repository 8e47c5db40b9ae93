"""mypy over iras against a baseline that only shrinks (part of ``make lint``).

Runs ``mypy`` (settings in pyproject.toml ``[tool.mypy]``) and counts its errors per file and
error code. Fails (exit 1, naming the codes and the files) when, for some error code, the
whole tree has more errors than ``mypy-baseline.json`` allows: new code is typed, old code is
fixed over time. Counting per code over the tree (the per-file counts are kept for the
record) lets code move between modules without a false alarm. With ``--update`` it writes the
current counts, refusing to raise any code's total (fix the new errors instead). When the
counts fell, it says so and asks for ``--update``, so the baseline keeps shrinking.

Usage: ``.venv/bin/python scripts/mypy_baseline.py [--update]``
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASELINE = ROOT / "mypy-baseline.json"
LINE = re.compile(r"^(?P<file>[^:]+):\d+(?::\d+)?: error: .*\[(?P<code>[a-z0-9-]+)\]$")


def current() -> tuple[Counter, str]:
    """Error counts by ``file [code]``, and mypy's output."""
    res = subprocess.run(
        [sys.executable, "-m", "mypy", "iras"], cwd=ROOT, capture_output=True, text=True
    )
    if res.returncode not in (0, 1):  # 2: mypy itself failed (bad config, crash)
        sys.exit(f"mypy failed to run (exit {res.returncode}):\n{res.stdout}{res.stderr}")
    counts: Counter = Counter()
    for ln in res.stdout.splitlines():
        m = LINE.match(ln.strip())
        if m:
            counts[f"{m['file']} [{m['code']}]"] += 1
    return counts, res.stdout


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--update", action="store_true", help="write the current (lower) counts")
    args = ap.parse_args()
    counts, out = current()
    base = Counter(json.loads(BASELINE.read_text())) if BASELINE.is_file() else Counter()
    def by_code(c: Counter) -> Counter:
        out: Counter = Counter()
        for k, v in c.items():
            out[k.rsplit(" [", 1)[1].rstrip("]")] += v
        return out

    now_codes, base_codes = by_code(counts), by_code(base)
    worse_codes = {c for c, v in now_codes.items() if v > base_codes.get(c, 0)}
    worse = {
        k: (v, base.get(k, 0))
        for k, v in counts.items()
        if v > base.get(k, 0) and k.rsplit(" [", 1)[1].rstrip("]") in worse_codes
    }
    if args.update and not BASELINE.is_file():
        worse = {}  # the first baseline: what there is
    if worse:
        print("mypy: more errors than the baseline (mypy-baseline.json) allows:", file=sys.stderr)
        for k, (v, b) in sorted(worse.items()):
            print(f"  {k}: {v} (baseline {b})", file=sys.stderr)
        keys = {k.split(" [")[0] for k in worse}
        for ln in out.splitlines():
            if ln.split(":", 1)[0] in keys:
                print(f"    {ln}", file=sys.stderr)
        return 1
    total, btotal = sum(counts.values()), sum(base.values())
    if args.update:
        BASELINE.write_text(json.dumps(dict(sorted(counts.items())), indent=1) + "\n")
        print(f"mypy: baseline written: {total} errors (was {btotal})")
        return 0
    if total < btotal:
        print(
            f"mypy: {total} errors, baseline {btotal}: run `scripts/mypy_baseline.py --update` "
            "to lower it"
        )
    else:
        print(f"mypy: {total} errors, none new (baseline {btotal})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
