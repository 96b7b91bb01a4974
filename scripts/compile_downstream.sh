#!/usr/bin/env bash
# Times the compilation of a downstream translation unit: examples/downstream_5_3.cpp, which
# includes <armxfer/armxfer.hpp>, trains PPO on Env<PlanarArm<5>, Task<Push>> and transfers through
# a fitted Mapping<PlanarArm<5>, PlanarArm<3>>. Header-only mode, no compiler cache, one job.
# Prints one line per compiler: wall seconds and peak memory.
#
#   scripts/compile_downstream.sh [-O2] [clang++-14] [g++] ...
#
# Defaults: -O2, clang++-14 then g++. Run from anywhere; needs /usr/bin/time (Debian's `time`) or
# falls back to bash's timer without the memory figure.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
opt=-O2
compilers=()
for a in "$@"; do
  case "$a" in
    -O*) opt=$a ;;
    *) compilers+=("$a") ;;
  esac
done
[[ ${#compilers[@]} -eq 0 ]] && compilers=(clang++-14 g++)
src=$root/examples/downstream_5_3.cpp
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for cxx in "${compilers[@]}"; do
  command -v "$cxx" > /dev/null || { echo "compile_downstream: no compiler $cxx" >&2; exit 2; }
  args=(-std=c++20 "$opt" -march=native -DNDEBUG -ffp-contract=off -fno-math-errno -I"$root/include"
        -isystem /usr/include/eigen3 -c "$src" -o "$out/downstream.o")
  if [[ -x /usr/bin/time ]]; then
    /usr/bin/time -f "%e %M" -o "$out/time" "$cxx" "${args[@]}"
    read -r secs kb < "$out/time"
    printf '%-12s %s  %6.1f s  %5.2f GB peak\n' "$cxx" "$opt" "$secs" "$(echo "$kb / 1048576" | bc -l)"
  else
    start=$(date +%s.%N)
    "$cxx" "${args[@]}"
    printf '%-12s %s  %6.1f s\n' "$cxx" "$opt" "$(echo "$(date +%s.%N) - $start" | bc -l)"
  fi
done
