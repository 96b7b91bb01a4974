#!/usr/bin/env bash
# Two studies started together on one results folder (one --out, one --name) both finish: a stage
# one of them is building is claimed, and the other waits for it, says by whom, and reuses it. A
# third run then finds every stage cached and writes the same summary.json, byte for byte. No
# partial folder or claim file is left.
# Usage: two_runs.sh <armxfer> <out_root>
set -euo pipefail
bin=$1
root=$2
rm -rf "$root"
mkdir -p "$root"
args=(study --quick --quiet --out "$root/shared" --name run --set study.seeds=1 --set study.reach_steps=200000
      --set study.record_reach_steps=200000 --set study.src_push_steps=300000 --set study.scratch_push_steps=300000
      --set study.finetune_push_steps=100000 --set study.finetune_reach_steps=100000 --set study.record_episodes=20
      --set study.mapping_epochs=3 --set study.eval_episodes=20 --set study.workers=1)
"$bin" "${args[@]}" > "$root/a.out" 2> "$root/a.err" &
pa=$!
"$bin" "${args[@]}" > "$root/b.out" 2> "$root/b.err" &
pb=$!
ra=0
rb=0
wait "$pa" || ra=$?
wait "$pb" || rb=$?
cat "$root/a.out" "$root/b.out"
if (( ra != 0 || rb != 0 )); then
  echo "exit codes $ra and $rb"
  tail -n 5 "$root/a.err" "$root/b.err"
  exit 1
fi
grep -h "is being built by process" "$root/a.err" "$root/b.err" | head -n 3 ||
  { echo "neither run waited for a stage the other was building"; exit 1; }
cp "$root/shared/run/summary.json" "$root/summary_after_two.json"
third=$("$bin" "${args[@]}")
echo "$third"
stages=$(find "$root/shared/run/stages" -mindepth 1 -maxdepth 1 | wc -l)
[[ $third == *"($stages of $stages stages cached)"* ]] || { echo "the third run rebuilt stages"; exit 1; }
cmp "$root/summary_after_two.json" "$root/shared/run/summary.json"
if find "$root/shared/run/stages" -mindepth 1 -maxdepth 1 \( -name "*.partial-*" -o -name "*.lock" \) | grep .; then
  echo "partial folders or claims left behind"
  exit 1
fi
echo "two concurrent runs: both finished; a third run found all $stages stages cached, summary.json identical"
