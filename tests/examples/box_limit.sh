#!/usr/bin/env bash
# examples/box_limit at its default seed exits 0 and shows the null-space step bringing some
# samples into the box: 0.588 of 20000 lie outside it with the minimum-norm action, 0.522 after the
# step (measured; the last digit may move with another CPU's rounding). A step that did nothing
# would print the same fraction twice.
#   box_limit.sh BOX_LIMIT
set -euo pipefail
out=$("$1" --samples 20000)
echo "$out"
read -r before after < <(sed -nE 's/.*outside the box ([0-9.]+) .* inside ([0-9.]+) .*/\1 \2/p' <<< "$out") || true
[[ -n ${before:-} && -n ${after:-} ]] || { echo "FAIL: no fractions in the output"; exit 1; }
awk -v b="$before" -v a="$after" 'BEGIN {
  ok = b >= 0.578 && b <= 0.598 && a >= 0.512 && a <= 0.532 && b - a >= 0.05
  if (!ok) { printf "FAIL: outside the box %s before the step, %s after (expected 0.588 and 0.522, +-0.01)\n", b, a; exit 1 }
}'
echo "box_limit: OK"
