#!/usr/bin/env bash
# PPO hyperparameter sweep over seeds: trains every (config, seed) pair with `armxfer train`, two
# runs at a time (one thread each; results do not depend on it), and prints per-seed success and
# the mean and minimum per config. Reproduces the README's seed-variance tables.
# Usage: scripts/ppo_sweep.sh ARM TASK STEPS "SEEDS" [NAME=OVERRIDES ...]
#   e.g. scripts/ppo_sweep.sh 2 reach 3000000 "1 2 3 4 5" base= ns256=ppo.n_steps=256 \
#          ns128-ep10=ppo.n_steps=128,ppo.epochs=10
# Environment: BIN (default build/release/apps/armxfer), OUT (default results/sweep), JOBS (2).
set -euo pipefail
arm=$1 task=$2 steps=$3 seeds=$4
shift 4
bin=${BIN:-build/release/apps/armxfer}
out=${OUT:-results/sweep}
mkdir -p "$out"
jobs=()
for spec in "$@"; do
  [[ $spec == *=* ]] || { echo "ppo_sweep.sh: '$spec' is not NAME=OVERRIDES (use '$spec=' for the defaults)" >&2; exit 2; }
  name=${spec%%=*}
  sets=${spec#*=}
  for s in $seeds; do jobs+=("$name $s ${sets:--}"); done  # "-": no overrides (xargs -L joins lines ending in a blank)
done
run_one() {  # name seed overrides(comma-separated)
  local dir="$out/$1-$task$arm-$steps-s$2" args=()  # the budget in the name: a rerun with another reuses nothing
  # Reuse a finished run unless the binary is newer: a rebuild may have changed the defaults that
  # the run's name does not spell out (`base=`), and the name is all this check sees.
  [[ -f $dir/eval.json && ! $bin -nt $dir/eval.json ]] && return 0
  IFS=, read -ra kv <<< "$3"
  for o in "${kv[@]}"; do [[ $o != - ]] && args+=(--set "$o"); done
  "$bin" train --arm "$arm" --task "$task" --steps "$steps" --seed "$2" --eval-every $((steps / 10)) \
    --out "$dir" --set ppo.threads=1 "${args[@]}" --quiet > "$dir.log" 2>&1
}
export -f run_one
export bin out arm task steps
printf '%s\n' "${jobs[@]}" | xargs -P "${JOBS:-2}" -L 1 bash -c 'run_one "$0" "$1" "$2"'
python3 - "$out" "$arm" "$task" "$steps" "$seeds" "$@" <<'PY'
import json, sys
out, arm, task, steps, seeds, specs = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5].split(), sys.argv[6:]
print(f"| config | overrides | success per seed ({' / '.join(seeds)}) | mean | min |")
print("| --- | --- | --- | --- | --- |")
for spec in specs:
    name, _, sets = spec.partition("=")
    r = [json.load(open(f"{out}/{name}-{task}{arm}-{steps}-s{s}/eval.json"))["success_rate"] for s in seeds]
    print(f"| {name} | {sets or 'defaults'} | {' / '.join(f'{x:.3f}' for x in r)} | {sum(r)/len(r):.3f} | {min(r):.3f} |")
PY
