#!/usr/bin/env python3
"""Where a study's time went, per stage type: the PPO training seconds of each from-scratch stage
(the last `wall_seconds` of its curve.csv: training only, evaluations excluded) summed over
seeds, and the environment steps, against the run's wall time (timing.json) times its workers.
Fine-tuning curves carry no wall time; they, the evaluations, the recordings, the fits and the
report make up "the rest".

  scripts/stage_times.py results/default
"""
import csv
import json
import os
import re
import sys
from collections import defaultdict

STAGE = re.compile(r"^(?P<name>[a-z-]+)-s\d+-[0-9a-f]{16}$")


def main():
    d = sys.argv[1]
    timing = json.load(open(os.path.join(d, "timing.json")))
    workers = json.load(open(os.path.join(d, "config.json")))["study"]["workers"]
    secs, steps, count = defaultdict(float), defaultdict(float), defaultdict(int)
    for s in os.listdir(os.path.join(d, "stages")):
        m = STAGE.match(s)
        if not m:
            continue
        name = m.group("name")
        count[name] += 1
        path = os.path.join(d, "stages", s, "curve.csv")
        rows = list(csv.DictReader(open(path))) if os.path.isfile(path) else []
        if rows:
            steps[name] += float(rows[-1]["timesteps"])
        if rows:
            secs[name] += float(rows[-1]["wall_seconds"])
    budget = timing["wall_seconds"] * workers
    total = sum(secs.values())
    print(f"wall {timing['wall_seconds']:.0f} s x {workers} workers = {budget:.0f} worker-seconds; "
          f"PPO training {total:.0f} s ({100 * total / budget:.0f}%), the rest {budget - total:.0f} s")
    print()
    print("| stage type | stages | env steps | seconds | share of worker-seconds |")
    print("| --- | --- | --- | --- | --- |")
    for name in sorted(count, key=lambda n: -secs[n]):
        if secs[name] == 0:
            continue
        print(f"| {name} | {count[name]} | {steps[name] / 1e6:.1f}M | {secs[name]:.0f} | {100 * secs[name] / budget:.1f}% |")


if __name__ == "__main__":
    main()
