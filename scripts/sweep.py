#!/usr/bin/env python3
"""The morphology sweep: the study's pipeline on several source -> target arm pairs, one table.

Runs `armxfer study --source N --target M` for each pair of the sweep (each its own results folder
results/<out>/<pair name>/, resumable like any study: a rerun reuses every finished stage), with
--set study.seeds=SEEDS, --set study.unn=false (the table has no UNN column) and the pair's link
lengths. Every pair's stages/ is a link to one results/<out>/stages/, so a stage that trains on one
arm only (the Reach and Push policies of an arm, whose keys name that arm and not the pair) is
trained once and shared by every pair with that arm. Then it writes results/<out>/sweep.md and
sweep.json, with a row for every pair of the sweep whose study has finished in results/<out>/ (so a
rerun of some pairs with --only keeps the others' rows): per pair and task, the oracle's kept
share of the source's zero-shot success, the best learned mapping's kept share, its normalised
zero-shot return, and its median speed-up against PPO from scratch (every target step counted),
each with its 95% interval over seeds.

The program must have the two-arm commands for every pair: configure it with
  cmake --preset release -DARMXFER_CLI_PAIRS="2:3;3:2;2:4;4:2;3:4;4:3;2:5"
  scripts/sweep.py --armxfer build/release/apps/armxfer [--seeds 3] [--out results/sweep]
Extra --set arguments go to every study (e.g. --set study.workers=2).
"""
import argparse
import json
import os
import subprocess
import sys

# name, source joints, target joints, source lengths, target lengths (None: equal links of reach 1)
PAIRS = [
    ("2-3", 2, 3, None, None),
    ("3-2", 3, 2, None, None),
    ("2-4", 2, 4, None, None),
    ("4-2", 4, 2, None, None),
    ("3-4", 3, 4, None, None),
    ("4-3", 4, 3, None, None),
    ("2-5", 2, 5, None, None),
    ("2-3-unequal", 2, 3, "0.6,0.4", "0.45,0.35,0.2"),
]
TASKS = ["reach", "push"]


def interval(x):
    if not x or x.get("n", 0) == 0 or x.get("mean") is None:
        return "n/a"
    return f"{x['mean']:.2f} [{x['lo']:.2f}, {x['hi']:.2f}]"


def row(name, task, t):
    m = t["methods"]
    best = t.get("best_learned_method")
    b = m.get(best, {}) if best else {}
    speed = b.get("speedup_vs_scratch_all_counted_median_all_seeds")
    return {
        "pair": name, "task": task,
        "source_success": t["source_policy_on_source_arm"]["success"],
        "oracle_kept": m["analytic"]["zero_shot_success_kept_of_source"],
        "best_learned": best,
        "best_learned_kept": b.get("zero_shot_success_kept_of_source"),
        "best_learned_normalized_return": b.get("normalized_zero_shot_return"),
        "best_learned_speedup_median": speed,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--armxfer", default="build/release/apps/armxfer")
    ap.add_argument("--out", default="results/sweep")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--only", help="comma-separated pair names to run (default: all)")
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    a = ap.parse_args()
    if a.seeds < 3:
        sys.exit("--seeds: at least 3, for intervals")
    chosen = [p for p in PAIRS if not a.only or p[0] in a.only.split(",")]
    for i, (name, n, m, ls, ld) in enumerate(chosen):
        shared = os.path.join(a.out, "stages")
        os.makedirs(shared, exist_ok=True)
        os.makedirs(os.path.join(a.out, name), exist_ok=True)
        link = os.path.join(a.out, name, "stages")
        if not os.path.lexists(link):
            os.symlink(os.path.join("..", "stages"), link)
        elif not os.path.samefile(link, shared):
            sys.exit(f"{link}: exists and is not the shared {shared}; move it away to rerun the sweep")
        cmd = [a.armxfer, "study", "--source", str(n), "--target", str(m), "--out", a.out, "--name", name,
               "--set", f"study.seeds={a.seeds}", "--set", "study.unn=false"]
        if ls:
            cmd += ["--set", f"arm.source.lengths={ls}"]
        if ld:
            cmd += ["--set", f"arm.target.lengths={ld}"]
        for o in a.overrides:
            cmd += ["--set", o]
        print(f"[sweep] pair {i + 1}/{len(chosen)} {name}: {' '.join(cmd)}", flush=True)
        subprocess.run(cmd, check=True)
    rows = []
    for name, *_ in PAIRS:
        path = os.path.join(a.out, name, "summary.json")
        if not os.path.exists(path):
            print(f"[sweep] {name}: no finished study in {a.out}, left out of the table", flush=True)
            continue
        s = json.load(open(path))
        for task in TASKS:
            rows.append(row(name, task, s["tasks"][task]))
    lines = ["| pair | task | source success | oracle kept | best learned | kept | normalised return | speed-up (median) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        sp = r["best_learned_speedup_median"]
        lines.append(f"| {r['pair']} | {r['task']} | {interval(r['source_success'])} | {interval(r['oracle_kept'])} | "
                     f"{r['best_learned']} | {interval(r['best_learned_kept'])} | "
                     f"{interval(r['best_learned_normalized_return'])} | {'n/a' if sp is None else f'{sp:.2f}x'} |")
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "sweep.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(a.out, "sweep.json"), "w") as f:
        json.dump(rows, f, indent=1)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
