#!/usr/bin/env bash
# Runs every libFuzzer target of the sanitize preset (build/sanitize/tests/fuzz_NAME) for SECONDS
# each, on a copy of its seed corpus (tests/fuzz/corpus/NAME/) plus its regressions, so that the
# committed corpora stay as they are. Prints one line per target with its executions; a crash,
# leak, timeout, out-of-memory or sanitizer report stops the run with its input saved under
# build/sanitize/fuzz/findings/NAME/ (copy it to tests/fuzz/regressions/NAME/ and fix the code:
# the sanitize preset's replay test then keeps it fixed).
#
#   scripts/fuzz.sh [--seconds 20] [--jobs 1] [NAME ...]      (make fuzz-smoke: 20 s each, two at a time)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=20
jobs=1
names=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    *) names+=("$1"); shift ;;
  esac
done
bin=build/sanitize/tests
out=build/sanitize/fuzz
if [[ ${#names[@]} -eq 0 ]]; then
  for f in "$bin"/fuzz_*; do names+=("$(basename "$f" | sed 's/^fuzz_//')"); done
fi
[[ ${#names[@]} -gt 0 && -x "$bin/fuzz_${names[0]}" ]] || { echo "fuzz.sh: build the sanitize preset's fuzz targets first (make fuzz-smoke)" >&2; exit 2; }
run_one() {
  local name=$1 work findings log
  work=$(mktemp -d)
  findings=$out/findings/$name
  log=$out/logs/$name.log
  mkdir -p "$findings" "$out/logs"
  cp -r tests/fuzz/corpus/"$name"/. "$work"/
  local extra=()
  [[ -d tests/fuzz/regressions/$name ]] && extra+=(tests/fuzz/regressions/"$name")
  local rc=0
  "$bin/fuzz_$name" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
    -artifact_prefix="$findings/" "$work" "${extra[@]}" > "$log" 2>&1 || rc=$?
  rm -rf "$work"
  local execs
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  if [[ $rc -ne 0 ]]; then
    echo "fuzz $name: FAILED after $execs executions (exit $rc); input in $findings/, log $log"
    grep -m3 -E "ERROR|SUMMARY|runtime error|deadly signal" "$log" || true
    return 1
  fi
  echo "fuzz $name: $execs executions in $seconds s, no finding"
}
export -f run_one
export bin out seconds
status=0
if [[ $jobs -gt 1 ]]; then
  printf '%s\n' "${names[@]}" | xargs -P "$jobs" -I{} bash -c 'run_one {}' || status=1
else
  for n in "${names[@]}"; do run_one "$n" || status=1; done
fi
exit $status
