#!/usr/bin/env python3
"""Where the compile time of armxfer's translation units goes.

Compiles each given source file once with clang++-14 -ftime-trace (the project's include paths
and warning flags, -std=c++20, the optimisation level of --opt) and prints, per file: the wall
time, the front end's share (parsing and template instantiation) against the back end's
(optimisation and code generation), and the templates whose instantiations cost the most, with
how often each was instantiated. Template arguments are cut off, so that every instantiation of
`Eigen::internal::generic_product_impl<...>` counts towards one row.

  scripts/compile_profile.py [--opt=-O2] [--top 25] [--cxx clang++-14] FILE.cpp [FILE.cpp ...]

Generated sources (apps/pair_N_M.cpp) are under build/<preset>/apps/ once CMake has configured.
Run from the repository root. Needs nothing but clang++-14 and python3.
"""
import argparse
import collections
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def template_name(detail):
    """`ns::name<args>::member` -> `ns::name<>::member`: one row per template."""
    out, depth = [], 0
    for ch in detail:
        if ch == "<":
            if depth == 0:
                out.append("<>")
            depth += 1
        elif ch == ">" and depth > 0:
            depth -= 1
        elif depth == 0:
            out.append(ch)
    return re.sub(r"\s+", " ", "".join(out)).strip()


def profile(cxx, source, opt, extra):
    # The library, the CLI's headers, and the source's own folder (generated pair sources include
    # files generated next to them).
    includes = ["-I" + os.path.join(ROOT, "include"), "-I" + os.path.join(ROOT, "apps"),
                "-I" + os.path.dirname(os.path.abspath(source)), "-isystem", "/usr/include/eigen3"]
    with tempfile.TemporaryDirectory(prefix="armxfer-ftime-") as tmp:
        obj = os.path.join(tmp, "tu.o")
        cmd = [cxx, "-std=c++20", opt, "-march=native", "-ffp-contract=off", "-fno-math-errno", "-Wall", "-Wextra",
               "-Wpedantic", "-ftime-trace", "-ftime-trace-granularity=500",
               '-DARMXFER_SOURCE_DIR="%s"' % ROOT, '-DARMXFER_BINARY_DIR="%s"' % os.path.join(ROOT, "build"),
               *includes, *extra, "-c", source, "-o", obj]
        t0 = time.monotonic()
        p = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.monotonic() - t0
        if p.returncode != 0:
            sys.exit(f"{cxx} failed on {source} (exit {p.returncode}):\n{p.stderr[-4000:]}")
        with open(os.path.join(tmp, "tu.json")) as f:
            events = json.load(f)["traceEvents"]
    totals, per_template, counts = {}, collections.defaultdict(float), collections.Counter()
    for e in events:
        name, dur = e.get("name", ""), e.get("dur", 0) / 1e6  # microseconds -> seconds
        if name.startswith("Total "):
            totals[name[6:]] = dur
        elif name in ("InstantiateClass", "InstantiateFunction"):
            t = template_name(e.get("args", {}).get("detail", "?"))
            per_template[t] += dur
            counts[t] += 1
    return wall, totals, per_template, counts


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+", help="translation units to compile")
    ap.add_argument("--cxx", default="clang++-14", help="compiler with -ftime-trace (default clang++-14)")
    ap.add_argument("--opt", default="-O2", help="optimisation flag, written --opt=-O1 (default -O2)")
    ap.add_argument("--top", type=int, default=25, help="template rows per file (default 25)")
    ap.add_argument("--extra", action="append", default=[], help="one more compiler flag (repeatable)")
    a = ap.parse_args()
    if shutil.which(a.cxx) is None:
        sys.exit(f"compile_profile: {a.cxx} not found (Debian: apt-get install clang-14)")
    for source in a.files:
        if not os.path.isfile(source):
            sys.exit(f"compile_profile: no such file: {source}")
        wall, totals, per_template, counts = profile(a.cxx, source, a.opt, a.extra)
        front, back = totals.get("Frontend", 0.0), totals.get("Backend", 0.0)
        print(f"{source}: {wall:.1f} s wall ({a.cxx} {a.opt}): front end {front:.1f} s "
              f"(parsing {totals.get('Source', 0.0):.1f} s; instantiating classes "
              f"{totals.get('InstantiateClass', 0.0):.1f} s, functions {totals.get('InstantiateFunction', 0.0):.1f} s, "
              f"which overlap), "
              f"back end {back:.1f} s (optimiser {totals.get('OptModule', totals.get('OptFunction', 0.0)):.1f} s)")
        print(f"  {'seconds':>8} {'count':>6}  template (instantiations of at least 0.5 ms; nested ones counted in each)")
        for t, s in sorted(per_template.items(), key=lambda kv: -kv[1])[: a.top]:
            print(f"  {s:8.2f} {counts[t]:6d}  {t[:150]}")
        print()


if __name__ == "__main__":
    main()
