#!/usr/bin/env bash
# scripts/sweep.py with a stand-in for armxfer that writes a pair's summary.json: the table has a
# row per task for every pair whose study has finished in the folder, so a rerun of some pairs with
# --only keeps the others' rows; every pair's stages/ is the one shared folder; the studies get the
# sweep's settings; a failed study stops the sweep with a non-zero exit.
# Usage: sweep_table.sh <source dir> <work dir>
set -euo pipefail
src=$1
root=$2
rm -rf "$root"
mkdir -p "$root"
if ! command -v python3 > /dev/null; then echo "python3 not installed"; exit 77; fi
cat > "$root/fake-armxfer" <<'PY'
#!/usr/bin/env python3
# Stand-in for `armxfer study`: records its arguments and writes a summary whose numbers encode
# the pair (oracle kept = N / 10 + M / 100), or fails for the pair named in $FAIL_PAIR.
import json, os, sys
args = sys.argv[1:]
val = lambda flag: args[args.index(flag) + 1]
n, m, out, name = int(val("--source")), int(val("--target")), val("--out"), val("--name")
if os.environ.get("FAIL_PAIR") == name:
    sys.exit(3)
with open(os.path.join(out, "calls.txt"), "a") as f:
    f.write(" ".join(args) + "\n")
iv = lambda x: {"mean": x, "lo": x - 0.01, "hi": x + 0.01, "n": 3}
task = lambda: {"source_policy_on_source_arm": {"success": iv(0.9)}, "best_learned_method": "kinematic",
                "methods": {"analytic": {"zero_shot_success_kept_of_source": iv(n / 10 + m / 100)},
                            "kinematic": {"zero_shot_success_kept_of_source": iv(0.5),
                                          "normalized_zero_shot_return": iv(0.4),
                                          "speedup_vs_scratch_all_counted_median_all_seeds": 2.5}}}
json.dump({"tasks": {"reach": task(), "push": task()}}, open(os.path.join(out, name, "summary.json"), "w"))
PY
chmod +x "$root/fake-armxfer"
out=$root/sweep
sweep() { python3 "$src/scripts/sweep.py" --armxfer "$root/fake-armxfer" --out "$out" --seeds 3 "$@"; }

sweep --only 2-3 > "$root/first.txt"
sweep --only 3-2,4-2 > "$root/second.txt"
python3 - "$out" "$root/second.txt" <<'PY'
import json, os, sys
out, log = sys.argv[1], open(sys.argv[2]).read()
rows = json.load(open(os.path.join(out, "sweep.json")))
pairs = [r["pair"] for r in rows]
assert pairs == ["2-3", "2-3", "3-2", "3-2", "4-2", "4-2"], pairs  # the sweep's order, both tasks
for r in rows:
    n, m = int(r["pair"][0]), int(r["pair"][2])
    assert abs(r["oracle_kept"]["mean"] - (n / 10 + m / 100)) < 1e-9, r
    assert r["best_learned"] == "kinematic" and r["best_learned_speedup_median"] == 2.5, r
md = open(os.path.join(out, "sweep.md")).read().splitlines()
assert len(md) == 2 + 6 and md[2].startswith("| 2-3 | reach | 0.90 [0.89, 0.91] | 0.23 [0.22, 0.24] | kinematic"), md
assert "[sweep] 2-4: no finished study" in log and "[sweep] 2-3: no finished study" not in log, log
calls = open(os.path.join(out, "calls.txt")).read().splitlines()
assert len(calls) == 3, calls  # 2-3, then 3-2 and 4-2: the first pair was not run again
for c in calls:
    assert "--set study.seeds=3" in c and "--set study.unn=false" in c, c
for name in ("2-3", "3-2", "4-2"):
    assert os.path.samefile(os.path.join(out, name, "stages"), os.path.join(out, "stages")), name
PY
# A failed study stops the sweep, and the table is not rewritten.
before=$(cat "$out/sweep.md")
if FAIL_PAIR=2-4 sweep --only 2-4 > "$root/third.txt" 2>&1; then echo "a failed study must fail the sweep"; exit 1; fi
[ "$(cat "$out/sweep.md")" = "$before" ] || { echo "the table changed after a failed study"; exit 1; }
echo "sweep table: ok"
