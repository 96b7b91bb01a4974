#!/usr/bin/env bash
# Runs `armxfer study --quick` and checks the structure of its outputs and sanity bounds on its
# numbers; then runs it again and checks that every stage is reused and the summary is identical.
# Usage: study_quick.sh <armxfer> <out_root>
set -euo pipefail
bin=$1
root=$2
rm -rf "$root"
mkdir -p "$root"
"$bin" study --quick --out "$root" --quiet
dir=$root/quick
for f in config.json summary.json timing.json REPORT.md report.html curves_push.svg curves_push_finetune.svg \
         curves_reach.svg curves_reach_finetune.svg zeroshot_push.svg zeroshot_reach.svg push_transfer.svg \
         mapping_error_time.svg mapping_error_dtw.svg mapping_error_kinematic.svg; do
  [[ -s $dir/$f ]] || { echo "missing or empty: $dir/$f"; exit 1; }
done
for st in xfer-push-kinematic-s2- unn-reach-src-s2- unn-push-src-s2- unn-align-s2- xfer-push-unn-s2- xfer-reach-unn-s2-; do
  ls "$dir"/stages | grep -q "^$st" || { echo "no stage $st*"; exit 1; }
done
if ! command -v python3 > /dev/null; then echo "python3 not installed: skipping the number checks"; exit 77; fi
python3 - "$dir" <<'PY'
import json, sys, math, re
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
c = json.load(open(d + "/config.json"))
assert c["version"] and c["study"]["seeds"] == 2, c
def iv(x, lo=-math.inf, hi=math.inf, what=""):
    assert x["n"] >= 1, (what, x)
    assert x["lo"] <= x["mean"] <= x["hi"], (what, x)
    assert lo <= x["mean"] <= hi, (what, x)
for task in ("push", "reach"):
    t = s["tasks"][task]
    assert set(t["methods"]) == {"naive", "time", "dtw", "kinematic", "analytic", "unn"}, t["methods"].keys()
    iv(t["scratch"]["success"], 0, 1, task + " scratch")
    iv(t["random"]["success"], 0, 0.1, task + " random")
    iv(t["unn_source_policy_on_source_arm"]["success"], 0, 1, task + " source UNN")
    for m, r in t["methods"].items():
        for k in ("zero_shot_success", "finetuned_success", "asymptotic"):
            iv(r[k], 0, 1, task + " " + m + " " + k)
        iv(r["zero_shot_return"], -1000, 20, task + " " + m)
        iv(r["zero_shot_final_distance"], 0, 2.5, task + " " + m)
# Sanity bounds that hold at the quick budgets (measured: analytic zero-shot Reach 0.35, source
# Reach 0.65; kinematic mapping end-effector error 0.020 against 0.65 for the time-aligned one,
# whose Reach policies are still weak at 0.6M steps).
reach = s["tasks"]["reach"]
assert reach["methods"]["analytic"]["zero_shot_success"]["mean"] >= 0.2, reach["methods"]["analytic"]
assert reach["methods"]["analytic"]["zero_shot_success"]["mean"] >= reach["random"]["success"]["mean"] + 0.15
maps = s["mappings"]
for m in ("time", "dtw", "kinematic"):
    e = maps[m]["ee_error_mean"]["mean"]
    assert 0 < e < 1.5, (m, e)
assert maps["kinematic"]["ee_error_mean"]["mean"] < 0.1, maps["kinematic"]
assert maps["kinematic"]["ee_error_mean"]["mean"] < 0.5 * maps["time"]["ee_error_mean"]["mean"], maps
# The UNN alignment pulls the target encoder's latents onto the source's on held-out pairs.
ua = s["unn_alignment"]
assert ua["latent"]["after"]["mean"] < 0.5 * ua["latent"]["before"]["mean"], ua
assert ua["total"]["after"]["mean"] < ua["total"]["before"]["mean"], ua
# REPORT.md's transfer-metrics tables end each method's row with the summary's median speed-up.
rep = open(d + "/REPORT.md").read().splitlines()
for task in ("push", "reach"):
    head = next(i for i, l in enumerate(rep) if l.startswith(f"**Target {task}: transfer metrics"))
    end = next(i for i in range(head + 2, len(rep)) if not rep[i].startswith("|"))
    rows = {l.split(" | ")[0].lstrip("| "): l.rstrip(" |").split(" | ")[-1] for l in rep[head + 2:end]}
    for m, r in s["tasks"][task]["methods"].items():
        med = r["speedup_vs_scratch_all_counted_median_all_seeds"]
        assert med >= 0 and rows[r["label"]] == f"{med:.2f}", (task, m, rows.get(r["label"]), med)
# Every learned mapping is the best of study.mapping_restarts fits by held-out T_s joint error.
import glob
fits = sorted(glob.glob(d + "/stages/map-*/mapping.json"))
assert len(fits) == 3 * c["study"]["seeds"] and c["study"]["mapping_restarts"] == 2, (fits, c["study"])
for f in fits:
    mj = json.load(open(f))
    errs = mj["restart_errors"]
    assert len(errs) == c["study"]["mapping_restarts"] and errs[0] != errs[1], (f, mj)
    assert mj["restart"] == errs.index(min(errs)) and mj["joint_pair_error"] == min(errs), (f, mj)
    # Only the kinematic variant's T_a is refined at inference (study.refine_action).
    desc = json.load(open(f.rsplit("/", 1)[0] + "/stage.json"))["description"]
    assert ("mapping.refine_action=true" in desc) == ("/map-kinematic-" in f), (f, desc)
    # ... and its key names the refinement's revision, so stages of an earlier one are not reused.
    assert ("action_refinement_revision=3\n" in desc) == ("/map-kinematic-" in f), (f, desc)
assert c["study"]["refine_action"] is True, c["study"]
# A stage that trains on one arm names that arm, not the pair, so studies of other pairs share it;
# the others name the pair.
for f in sorted(glob.glob(d + "/stages/*/stage.json")):
    desc = json.load(open(f))["description"]
    one_arm = re.match(r".*/stages/(reach-src|reach-dst|reach-rec|push-src|push-scratch)-s\d+-", f)
    assert (" N=2 M=3\n" not in desc) == bool(one_arm), (f, desc.splitlines()[0])
    if one_arm:
        assert ("\nsource_lengths=" in desc) != ("\ntarget_lengths=" in desc), (f, desc)
html = open(d + "/report.html").read()
assert html.count("<figure class=\"armxfer-figure\"") >= 10 and "src=\"http" not in html
print("quick study outputs OK")
PY
# The report speaks of the product only: no working periods or tracker references in what it writes.
bash "$(dirname "$0")/../../scripts/check_wording.sh" "$dir"/*.md "$dir"/*.html "$dir"/*.svg "$dir"/*.json
cp "$dir/summary.json" "$root/summary.first.json"
"$bin" study --quick --out "$root" --quiet
python3 - "$dir" <<'PY'
import json, sys
t = json.load(open(sys.argv[1] + "/timing.json"))
assert t["cached_stages"] == t["stages"] and t["env_steps_run"] == 0, t
print("second run reused all", t["stages"], "stages")
PY
cmp "$root/summary.first.json" "$dir/summary.json"
echo "summary identical on the cached run"
