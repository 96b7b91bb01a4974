#!/usr/bin/env python3
"""Compares two study summaries (results/<name>/summary.json) number by number.

Prints every value that differs, with its path, and a last line counting them per method and
task; exits 0 either way. Used to check which numbers a change moves (docs/experiments.md).

  scripts/compare_summaries.py OLD/summary.json NEW/summary.json
"""
import json
import sys
from collections import Counter


def walk(a, b, path, out):
    if isinstance(a, dict):
        for k in a:
            if k not in b:
                out.append((f"{path}/{k}", a[k], "(missing)"))
            else:
                walk(a[k], b[k], f"{path}/{k}", out)
    elif isinstance(a, list):
        if len(a) != len(b):
            out.append((path, f"{len(a)} entries", f"{len(b)} entries"))
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{path}[{i}]", out)
    elif a != b:
        out.append((path, a, b))


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    old, new = (json.load(open(p)) for p in sys.argv[1:])
    diffs = []
    walk(old, new, "", diffs)
    for path, a, b in diffs:
        print(f"{path}: {a} -> {b}")
    groups = Counter("/".join(p.split("/")[:5]) if p.startswith("/tasks/") else "/".join(p.split("/")[:3])
                     for p, _, _ in diffs)
    print(f"{len(diffs)} values differ" + ("".join(f"; {g}: {n}" for g, n in sorted(groups.items())) if diffs else ""))


if __name__ == "__main__":
    main()
