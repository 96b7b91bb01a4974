#!/usr/bin/env bash
# Reproduces the README's PPO results table: default config, 3 seeds per arm and task.
# Usage: scripts/ppo_results.sh [build/release/apps/armxfer] [results/ppo]
set -euo pipefail
bin=${1:-build/release/apps/armxfer}
out=${2:-results/ppo}
mkdir -p "$out"
run() {  # arm task steps seed
  local dir="$out/$2$1-s$4"
  /usr/bin/time -f "%e" -o "$dir.time" "$bin" train --arm "$1" --task "$2" --steps "$3" --seed "$4" \
    --eval-every $(( $3 / 10 )) --out "$dir" --quiet | tee -a "$out/summary.txt"
}
for s in 1 2 3; do run 2 reach 3000000 $s; done
for s in 1 2 3; do run 3 reach 4000000 $s; done
for s in 1 2 3; do run 2 push 40000000 $s; done
for s in 1 2 3; do run 3 push 40000000 $s; done
