#!/usr/bin/env python3
"""Compares two `volperf report --format json` outputs number by number (tests/bench/cv_scale.sh).

Timings (fit_ms), the generation time, the tool version and the database path are left out; every other number must agree
to a relative REL (default 1e-9), every string and list length exactly.
  tests/bench/compare_reports.py A.json B.json [REL]
Prints the count of numbers compared, the largest relative difference and its place; exit 1 on a
difference beyond REL or a structural one.
"""
import json
import math
import sys

SKIP = {"fit_ms", "generated_at", "tool_version", "database"}


def walk(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) - SKIP != set(b) - SKIP:
            out["structure"].append(f"{path}: keys differ")
            return
        for k in a:
            if k not in SKIP:
                walk(a[k], b[k], f"{path}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out["structure"].append(f"{path}: {len(a)} vs {len(b)} items")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{path}[{i}]", out)
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        out["numbers"] += 1
        if math.isnan(a) and math.isnan(b) or a == b:
            return
        rel = abs(a - b) / max(abs(a), abs(b))
        if rel > out["max"][0]:
            out["max"] = (rel, path, a, b)
    elif a != b:
        out["structure"].append(f"{path}: {a!r} vs {b!r}")


def main():
    a, b = (json.load(open(p)) for p in sys.argv[1:3])
    rel = float(sys.argv[3]) if len(sys.argv) > 3 else 1e-9
    out = {"numbers": 0, "max": (0.0, "", None, None), "structure": []}
    walk(a, b, "", out)
    m = out["max"]
    print(f"{out['numbers']} numbers, largest relative difference {m[0]:.3g}" + (f" at {m[1]} ({m[2]} vs {m[3]})" if m[1] else ""))
    for s in out["structure"][:10]:
        print("differs:", s)
    sys.exit(1 if out["structure"] or m[0] > rel else 0)


if __name__ == "__main__":
    main()
