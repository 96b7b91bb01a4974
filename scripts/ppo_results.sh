#!/usr/bin/env bash
# Reproduces the README's PPO results table: default config, 3 seeds per arm and task
# (Push: as many seeds as SEEDS_PUSH lists). One thread per run (results do not depend on it).
# Usage: scripts/ppo_results.sh [build/release/apps/armxfer] [results/ppo]
set -euo pipefail
bin=${1:-build/release/apps/armxfer}
out=${2:-results/ppo}
mkdir -p "$out"
run() {  # arm task steps seed
  local dir="$out/$2$1-s$4"
  /usr/bin/time -f "%e" -o "$dir.time" "$bin" train --arm "$1" --task "$2" --steps "$3" --seed "$4" \
    --eval-every $(( $3 / 10 )) --out "$dir" --set ppo.threads=1 --quiet | tee -a "$out/summary.txt"
}
for s in 1 2 3; do run 2 reach 8000000 $s; done
for s in 1 2 3; do run 3 reach 8000000 $s; done
for s in ${SEEDS_PUSH:-1 2 3}; do run 2 push 40000000 $s; done
for s in ${SEEDS_PUSH:-1 2 3}; do run 3 push 40000000 $s; done
