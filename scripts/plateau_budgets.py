#!/usr/bin/env python3
"""Applies the study's plateau rule to the learning curves of a study's PPO stages.

The rule: a budget B is at its plateau when the mean evaluation success over the seeds, at every
evaluation in [0.75 B, B], is within TOL (default 0.01) of its value at B. A stage type's budget is
the smallest evaluated B from which the rule holds at every later evaluation of a run measured to a
longer budget (so a curve that flattens for a while and then climbs again is not cut short). For
each stage type (reach-src, reach-dst, reach-rec, push-src, push-scratch, unn-reach-src,
unn-push-src), prints the mean success over seeds at each evaluation, the first budget at which
the rule holds, the budget from which it holds at every later evaluation (`plateau from`), or that
it does not hold at the measured budget. A flat curve near zero (a stage that has not
started to learn) holds the rule too: read the success next to the verdict. Run it on a study
measured with long budgets and dense evaluations, e.g.

  armxfer study --name budgets --set study.eval_points=16
  scripts/plateau_budgets.py results/budgets [--tol 0.01]
"""
import argparse
import csv
import os
import re
import sys
from collections import defaultdict

STAGE = re.compile(r"^(?P<name>[a-z-]+)-s(?P<seed>\d+)-[0-9a-f]{16}$")
TYPES = ["reach-src", "reach-dst", "reach-rec", "push-src", "push-scratch", "unn-reach-src", "unn-push-src"]


def curves(study_dir):
    """{stage type: {seed: [(timesteps, success)]}} of the finished stages with a curve."""
    out = defaultdict(dict)
    stages = os.path.join(study_dir, "stages")
    for d in sorted(os.listdir(stages)):
        m = STAGE.match(d)
        path = os.path.join(stages, d, "curve.csv")
        if not m or m.group("name") not in TYPES or not os.path.isfile(path):
            continue
        with open(path) as f:
            rows = list(csv.DictReader(f))
        out[m.group("name")][int(m.group("seed"))] = [
            (int(float(r["timesteps"])), float(r["eval/success_rate"])) for r in rows]
    return out


def holds(points, i, tol):
    """Whether the rule holds at budget points[i]: every point in [0.75 B, B] within tol of B's."""
    b, mb = points[i]
    window = [m for t, m in points[: i + 1] if t >= 0.75 * b]
    return b > 0 and len(window) >= 2 and max(abs(m - mb) for m in window) < tol


def first_hold(points, tol):
    """The smallest evaluated budget at which the rule holds, or None."""
    return next((points[i][0] for i in range(len(points)) if holds(points, i, tol)), None)


def plateau(points, tol):
    """The smallest evaluated budget from which the rule holds at every later evaluation, or None."""
    for i in range(len(points)):
        if all(holds(points, j, tol) for j in range(i, len(points))):
            return points[i][0]
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study_dir")
    ap.add_argument("--tol", type=float, default=0.01)
    a = ap.parse_args()
    found = curves(a.study_dir)
    if not found:
        sys.exit(f"{a.study_dir}: no finished PPO stages with curves")
    for name in TYPES:
        if name not in found:
            continue
        seeds = found[name]
        steps = sorted(set.intersection(*(set(t for t, _ in c) for c in seeds.values())))
        mean = [(t, sum(dict(c)[t] for c in seeds.values()) / len(seeds)) for t in steps]
        p = plateau(mean, a.tol)
        first = first_hold(mean, a.tol)
        full = steps[-1]
        print(f"## {name} ({len(seeds)} seeds: {', '.join(map(str, sorted(seeds)))}; budget {full / 1e6:.3g}M)")
        print()
        print("| steps | " + " | ".join(f"{t / 1e6:.3g}M" for t in steps) + " |")
        print("| --- |" + " --- |" * len(steps))
        print("| mean success | " + " | ".join(f"{m:.3f}" for _, m in mean) + " |")
        print()
        at = lambda t: dict(mean)[t]
        first_s = f"first holds at {first / 1e6:.3g}M ({at(first):.3f})" if first else "never holds"
        if p is None:
            plateau_s = f"no plateau at the measured {full / 1e6:.3g}M ({at(full):.3f})"
        elif p == full:
            plateau_s = f"at its plateau at the measured {full / 1e6:.3g}M only ({at(full):.3f}; no earlier budget from which it holds)"
        else:
            plateau_s = f"plateau from {p / 1e6:.3g}M ({at(p):.3f}; {at(full):.3f} at {full / 1e6:.3g}M)"
        print(f"{plateau_s}; {first_s} (tolerance {a.tol})")
        print()


if __name__ == "__main__":
    main()
