#!/usr/bin/env bash
# examples/mapping_shift on small CLI-made files: it runs the same episodes and actions as
# `armxfer transfer-eval` (same success rate and mean return on both tasks), its errors are finite
# and non-negative, and it refuses a truncated mapping file, a missing argument and a bad number.
#   mapping_shift.sh ARMXFER MAPPING_SHIFT WORKDIR
set -euo pipefail
A=$(realpath "$1") MS=$(realpath "$2") D=$3
rm -rf "$D" && mkdir -p "$D" && cd "$D"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$A" train --arm 2 --task reach --steps 65536 --seed 1 --out r2 > /dev/null 2>&1
"$A" train --arm 3 --task reach --steps 65536 --seed 1 --out r3 > /dev/null 2>&1
"$A" train --arm 2 --task push --steps 65536 --seed 1 --out p2 > /dev/null 2>&1
"$A" record --source 2 --target 3 --source-checkpoint r2/checkpoint.bin --target-checkpoint r3/checkpoint.bin \
  --episodes 10 --out data.bin > /dev/null 2>&1
"$A" fit-mapping --source 2 --target 3 --dataset data.bin --align time --set mapping.epochs=3 --out map.bin > /dev/null 2>&1

"$MS" --mapping map.bin --reach-policy r2/checkpoint.bin --push-policy p2/checkpoint.bin --episodes 20 --eval-seed 7 > shift.txt
cat shift.txt
for task in reach push; do
  policy=r2; [ "$task" = push ] && policy=p2
  "$A" transfer-eval --source 2 --target 3 --task $task --checkpoint $policy/checkpoint.bin --mapping map.bin \
    --episodes 20 --eval-seed 7 > eval-$task.json 2> /dev/null
  python3 - "$task" shift.txt eval-$task.json <<'PY' || fail "$task: mapping_shift disagrees with transfer-eval"
import json, math, re, sys
task, shift, ev = sys.argv[1], open(sys.argv[2]).read(), json.load(open(sys.argv[3]))
line = next(l for l in shift.splitlines() if l.startswith(task))
num = lambda key: float(re.search(key + r" (-?[0-9.]+)", line).group(1))
succ, ret = num("success"), num("return")
errs = [num("error mean"), num("error mean [0-9.]+ p90"), num("displacement error mean"),
        num("displacement error mean [0-9.]+ p90")]
print(task, "mapping_shift", succ, ret, "transfer-eval", ev["success_rate"], ev["mean_return"], "errors", errs)
assert abs(succ - ev["success_rate"]) < 1e-9, (succ, ev["success_rate"])
assert abs(ret - ev["mean_return"]) <= 1e-3 * abs(ev["mean_return"]) + 1e-3, (ret, ev["mean_return"])
assert all(math.isfinite(e) and e >= 0 for e in errs), errs
PY
done

head -c 100 map.bin > truncated.bin
if "$MS" --mapping truncated.bin --reach-policy r2/checkpoint.bin --push-policy p2/checkpoint.bin 2> err.txt; then
  fail "a truncated mapping file was accepted"
fi
grep -q "truncated" err.txt || fail "the error does not say what is wrong: $(cat err.txt)"
if "$MS" --mapping map.bin --reach-policy r2/checkpoint.bin 2> err.txt; then fail "a missing --push-policy was accepted"; fi
grep -q "usage" err.txt || fail "no usage line for a missing argument"
if "$MS" --mapping map.bin --reach-policy r2/checkpoint.bin --push-policy p2/checkpoint.bin --episodes 2x 2> err.txt; then
  fail "--episodes 2x was accepted"
fi
grep -q "episodes '2x'" err.txt || fail "the error does not name the bad value: $(cat err.txt)"
echo "mapping_shift: OK"
