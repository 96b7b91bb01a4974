#!/usr/bin/env bash
# `armxfer eval` lists the episodes that failed: indices k in [0, episodes), ascending, one per
# failure (as many as (1 - success_rate) * episodes), so a failing evaluation target can be
# looked at (its seed is VecEnv::episode_seed(eval_seed, k, 0)).
#   cli_eval.sh ARMXFER WORKDIR
set -euo pipefail
A=$(realpath "$1") D=$2
rm -rf "$D" && mkdir -p "$D" && cd "$D"
"$A" train --arm 2 --task reach --steps 65536 --seed 1 --out r2 --quiet > /dev/null
"$A" eval --arm 2 --task reach --checkpoint r2/checkpoint.bin --episodes 40 --eval-seed 7 > eval.json
python3 - eval.json <<'PY'
import json, sys
e = json.load(open(sys.argv[1]))
failed, n = e["failed_episodes"], e["episodes"]
print("success", e["success_rate"], "failed", failed)
assert n == 40, n
assert all(isinstance(k, int) and 0 <= k < n for k in failed), failed
assert failed == sorted(set(failed)), failed
assert len(failed) == round((1 - e["success_rate"]) * n), (len(failed), e["success_rate"])
assert 0 < len(failed) < n, "a 65k-step policy should both fail and succeed on some of 40 episodes"
PY
echo "cli_eval: OK"
