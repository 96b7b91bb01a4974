#!/usr/bin/env bash
# Times the compilation of a downstream translation unit: examples/downstream_5_3.cpp, which
# includes <armxfer/armxfer.hpp>, trains PPO on Env<PlanarArm<5>, Task<Push>> and transfers through
# a fitted Mapping<PlanarArm<5>, PlanarArm<3>>. No compiler cache, one job. Prints one line per
# compiler and mode: wall seconds and peak memory.
#
#   scripts/compile_downstream.sh [-O2] [--instances BUILD_DIR] [clang++-14] [g++] ...
#
# Defaults: -O2, clang++-14 then g++, header-only mode. With --instances, each compiler also
# compiles the file as a program that links armxfer::instances does (ARMXFER_INSTANCES and the
# instance list generated in BUILD_DIR, e.g. build/release, which must hold arm 5 and pair 5:3).
# Run from anywhere; needs /usr/bin/time (Debian's `time`) or falls back to bash's timer without
# the memory figure.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
opt=-O2
compilers=()
instances=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    -O*) opt=$1 ;;
    --instances) instances=$(cd "$2" && pwd)/src/instances/include; shift ;;
    *) compilers+=("$1") ;;
  esac
  shift
done
if [[ -n $instances && ! -f $instances/armxfer/instance_list.hpp ]]; then
  echo "compile_downstream: no $instances/armxfer/instance_list.hpp (configure with ARMXFER_BUILD_INSTANCES=ON)" >&2
  exit 2
fi
modes=(header-only)
[[ -n $instances ]] && modes+=(instances)
[[ ${#compilers[@]} -eq 0 ]] && compilers=(clang++-14 g++)
src=$root/examples/downstream_5_3.cpp
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for cxx in "${compilers[@]}"; do
  command -v "$cxx" > /dev/null || { echo "compile_downstream: no compiler $cxx" >&2; exit 2; }
  for mode in "${modes[@]}"; do
    args=(-std=c++20 "$opt" -march=native -DNDEBUG -ffp-contract=off -fno-math-errno -I"$root/include"
          -isystem /usr/include/eigen3 -c "$src" -o "$out/downstream.o")
    [[ $mode == instances ]] && args+=(-DARMXFER_INSTANCES=1 -I"$instances")
    if [[ -x /usr/bin/time ]]; then
      /usr/bin/time -f "%e %M" -o "$out/time" "$cxx" "${args[@]}"
      read -r secs kb < "$out/time"
      printf '%-12s %s %-11s %6.1f s  %5.2f GB peak\n' "$cxx" "$opt" "$mode" "$secs" "$(echo "$kb / 1048576" | bc -l)"
    else
      start=$(date +%s.%N)
      "$cxx" "${args[@]}"
      printf '%-12s %s %-11s %6.1f s\n' "$cxx" "$opt" "$mode" "$(echo "$(date +%s.%N) - $start" | bc -l)"
    fi
  done
done
