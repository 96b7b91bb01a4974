#!/usr/bin/env bash
# A study killed with SIGKILL in the middle and started again finishes with the same numbers as
# an uninterrupted run; the uninterrupted run uses 2 workers, the interrupted one 1 (results do
# not depend on the number of workers).
# Usage: kill_resume.sh <armxfer> <out_root>
set -euo pipefail
bin=$1
root=$2
rm -rf "$root"
mkdir -p "$root"
args=(study --quick --quiet --set study.seeds=1 --set study.reach_steps=200000 --set study.record_reach_steps=100000
      --set study.src_push_steps=300000
      --set study.scratch_push_steps=300000 --set study.finetune_push_steps=100000 --set study.finetune_reach_steps=100000
      --set study.record_episodes=20 --set study.mapping_epochs=3 --set study.eval_episodes=20)
"$bin" "${args[@]}" --out "$root/a" --name run --set study.workers=2
"$bin" "${args[@]}" --out "$root/b" --name run --set study.workers=1 &
pid=$!
# Kill it once some, but not all, stages are finished.
for _ in $(seq 1 600); do
  # The stages folder appears only once the run has started: until then find fails, and under
  # `set -e -o pipefail` that must not end this script while the run goes on in the background.
  n=$(find "$root/b/run/stages" -maxdepth 2 -name stage.json 2> /dev/null | wc -l || true)
  if (( n >= 3 )); then break; fi
  sleep 0.1
done
kill -9 "$pid" 2> /dev/null || { echo "the run ended before it could be killed"; exit 1; }
wait "$pid" 2> /dev/null || true
done_before=$(find "$root/b/run/stages" -maxdepth 2 -name stage.json | wc -l)
echo "killed after $done_before finished stages"
[[ ! -e $root/b/run/summary.json ]] || { echo "summary written before the kill?"; exit 1; }
"$bin" "${args[@]}" --out "$root/b" --name run --set study.workers=1
ls -d "$root"/b/run/stages/*.partial-* 2> /dev/null && { echo "partial stage left behind"; exit 1; }
ls "$root"/a/run/stages | grep -q "^reach-rec-s1-" || { echo "no reach-rec stage (record_reach_steps != reach_steps)"; exit 1; }
cmp "$root/a/run/summary.json" "$root/b/run/summary.json"
echo "resumed run: summary.json identical to the uninterrupted run"
