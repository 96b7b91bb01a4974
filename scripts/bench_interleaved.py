#!/usr/bin/env python3
"""Runtime of two builds, measured interleaved: A, B, B, A, A, B, ... on the same machine.

For each suite (bench_rl, bench_env, bench_transfer) and a filter of its benchmarks, runs the
binaries of builds A and B `--rounds` times, A first in even rounds and B first in odd ones (the
first run of a round tends to be slower on this machine), and prints per benchmark the median
time per iteration of each build and B's change against A (negative: B is faster).

  scripts/bench_interleaved.py OLD_BUILD_DIR NEW_BUILD_DIR [--rounds 5] [--min-time 0.3]

The default filters are PPO training throughput (one thread), env stepping and mapping inference.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

SUITES = {
    "bench_rl": "BM_PpoTrainingThroughput/1/",
    "bench_env": "BM_VecEnvStep<(ReachTask|PushTask), (2|3|7)>/1024|BM_EnvStep",
    "bench_transfer": "BM_InferenceLoop|BM_LearnedInferenceBatched|BM_TransferredAct",
}


def run(binary, flt, min_time):
    out = subprocess.run([binary, f"--benchmark_filter={flt}", f"--benchmark_min_time={min_time}",
                          "--benchmark_format=json"], check=True, capture_output=True, text=True).stdout
    return {b["name"]: b["real_time"] for b in json.loads(out)["benchmarks"] if b.get("run_type") != "aggregate"}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--min-time", type=float, default=0.3)
    args = ap.parse_args()
    worst = 0.0
    for suite, flt in SUITES.items():
        bins = [os.path.join(d, "benchmarks", suite) for d in (args.old, args.new)]
        for b in bins:
            if not os.access(b, os.X_OK):
                sys.exit(f"bench_interleaved: {b} is not an executable (build target {suite})")
        times = [{}, {}]
        for r in range(args.rounds):
            # A then B in even rounds, B then A in odd ones, so that neither always runs first.
            for i in ((0, 1) if r % 2 == 0 else (1, 0)):
                for name, t in run(bins[i], flt, args.min_time).items():
                    times[i].setdefault(name, []).append(t)
        for name in times[0]:
            a, b = statistics.median(times[0][name]), statistics.median(times[1].get(name, [float("nan")]))
            change = (b - a) / a * 100
            worst = max(worst, change)
            print(f"{suite:15s} {name:55s} {a:12.1f} {b:12.1f}  {change:+6.1f}%")
    print(f"slowest change of B against A: {worst:+.1f}% (median of {args.rounds} interleaved rounds; time per iteration)")


if __name__ == "__main__":
    main()
