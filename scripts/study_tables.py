#!/usr/bin/env python3
"""Prints the README's tables of a finished `armxfer study` run from its summary.json and timing.json.

Usage: scripts/study_tables.py results/default [results/other ...]
With more than one directory, also prints a table of zero-shot and fine-tuned success per method
side by side (e.g. the default fine-tuning settings against PPO's scratch defaults).
"""
import json
import sys


def fmt(x, p=3):
    if x is None or x.get("mean") is None:
        return "n/a"
    if x.get("lo") is None:
        return f"{x['mean']:.{p}f}"
    return f"{x['mean']:.{p}f} [{x['lo']:.{p}f}, {x['hi']:.{p}f}]"


def steps(x):
    if x is None or x.get("mean") is None:
        return "never"
    return f"{x['mean'] / 1e6:.2f}M"


def median(r):
    # Summaries written before this field existed lack it.
    m = r.get("speedup_vs_scratch_all_counted_median_all_seeds")
    return float("nan") if m is None else m


def tables(d):
    s = json.load(open(d + "/summary.json"))
    t = json.load(open(d + "/timing.json"))
    out = []
    for task in ("push", "reach"):
        T = s["tasks"][task]
        sc = T["scratch"]
        out.append(f"\n**Target {task}** (threshold = 0.9 x scratch final success = {T['threshold_success']:.3f}; "
                   f"scratch reaches it at {steps(sc['time_to_threshold'])}; scratch's last evaluation changed its "
                   f"success by {fmt(sc['last_eval_gain'])})\n")
        out.append("| method | zero-shot success | kept of source's | normalised zero-shot return | fine-tuned success "
                   "| jumpstart | time to threshold (fine-tune / + recording / + target Reach PPO) | speed-up vs scratch (seeds reaching it / median of all, never = 0) |")
        out.append("| --- | --- | --- | --- | --- | --- | --- | --- |")
        out.append(f"| source policy on the source arm | {fmt(T['source_policy_on_source_arm']['success'])} | 1 | | | | | |")
        out.append(f"| random | {fmt(T['random']['success'])} | | 0 | | | | |")
        out.append(f"| scratch ({sc['steps'] / 1e6:.1f}M steps) | | | 1 | {fmt(sc['success'])} | 0 | "
                   f"{steps(sc['time_to_threshold'])} | 1 / 1 |")
        for m, r in T["methods"].items():
            out.append(f"| {m} | {fmt(r['zero_shot_success'])} | {fmt(r['zero_shot_success_kept_of_source'])} | "
                       f"{fmt(r['normalized_zero_shot_return'])} | {fmt(r['finetuned_success'])} | {fmt(r['jumpstart'])} | "
                       f"{steps(r['time_to_threshold'])} / {steps(r['time_to_threshold_with_recording'])} / "
                       f"{steps(r['time_to_threshold_with_recording_and_reach'])} "
                       f"({r['seeds_reaching_threshold']}/{s['seeds']} seeds) | {fmt(r['speedup_vs_scratch_all_counted'], 2)} / "
                       f"{median(r):.2f} |")
    out.append("\n**Mappings (validation episodes; mean and interval over seeds)**\n")
    out.append("| variant | T_s end-effector error / reach | T_a end-effector displacement error | "
               "joint cycle error tgt->src->tgt | src->tgt->src |")
    out.append("| --- | --- | --- | --- | --- |")
    for m, r in s["mappings"].items():
        out.append(f"| {m} | {fmt(r['ee_error_mean'], 4)} | {fmt(r['ee_displacement_error_mean'], 4)} | "
                   f"{fmt(r['joint_cycle_error_dst'])} | {fmt(r['joint_cycle_error_src'])} |")
    out.append(f"\nWall time {t['wall_seconds']:.0f} s, {t['env_steps_run'] / 1e6:.0f}M env steps run, "
               f"{t['cached_stages']} of {t['stages']} stages cached.")
    return "\n".join(out)


def compare(dirs):
    sums = [json.load(open(d + "/summary.json")) for d in dirs]
    out = ["\n**Zero-shot -> fine-tuned success per method, " + " vs ".join(dirs) + "**\n"]
    out.append("| task | method | " + " | ".join(f"{d}" for d in dirs) + " |")
    out.append("| --- | --- | " + " | ".join("---" for _ in dirs) + " |")
    for task in ("push", "reach"):
        for m in sums[0]["tasks"][task]["methods"]:
            cells = []
            for s in sums:
                r = s["tasks"][task]["methods"][m]
                cells.append(f"{fmt(r['zero_shot_success'])} -> {fmt(r['finetuned_success'])}")
            out.append(f"| {task} | {m} | " + " | ".join(cells) + " |")
    return "\n".join(out)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    print(tables(sys.argv[1]))
    if len(sys.argv) > 2:
        print(compare(sys.argv[1:]))
