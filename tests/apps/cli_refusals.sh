#!/usr/bin/env bash
# The single-command CLI refuses bad input: `train`, `eval`, `render`, `record`, `fit-mapping`
# and `transfer-eval`, each given a bad option value, --set key or value, a missing, corrupt or
# truncated file, or a file of the wrong arm, task or kind, exit non-zero with a message that
# names the bad value, print no result and write no file (the work folder is compared before and
# after each command). Each command is also run once on good input, so the fixtures are valid.
#   cli_refusals.sh ARMXFER WORKDIR
set -euo pipefail
A=$(realpath "$1") W=$2
rm -rf "$W" && mkdir -p "$W/log" && cd "$W"
W=$(pwd)

# ---- fixtures (each a command that must succeed) ----------------------------------------------
"$A" train --arm 2 --task reach --steps 65536 --seed 1 --out r2 --quiet > /dev/null
"$A" train --arm 3 --task reach --steps 65536 --seed 1 --out r3 --quiet > /dev/null
"$A" train --arm 2 --task push --steps 65536 --seed 1 --out p2 --quiet > /dev/null
"$A" eval --arm 2 --task reach --checkpoint r2/checkpoint.bin --episodes 5 | grep -q '"success_rate"'
"$A" record --source 2 --target 3 --source-checkpoint r2/checkpoint.bin --target-checkpoint r3/checkpoint.bin \
  --episodes 10 --out aligned.bin --csv aligned.csv > /dev/null
"$A" fit-mapping --source 2 --target 3 --dataset aligned.bin --set mapping.epochs=2 --out map.bin | grep -q '"ee_error_mean"'
"$A" transfer-eval --source 2 --target 3 --task push --checkpoint p2/checkpoint.bin --mapping map.bin --episodes 5 \
  | grep -q '"kept_fraction"'
for f in r2/checkpoint.bin r3/checkpoint.bin p2/checkpoint.bin aligned.bin aligned.csv map.bin; do
  [[ -s $f ]] || { echo "fixture $f missing"; exit 1; }
done
# Damaged copies: truncated, one byte changed, empty, text, and a folder.
size=$(stat -c %s r2/checkpoint.bin)
head -c $((size / 2)) r2/checkpoint.bin > cut.bin
cp r2/checkpoint.bin flip.bin
printf '\x5a' | dd of=flip.bin bs=1 seek=$((size - 100)) conv=notrunc status=none
cmp -s r2/checkpoint.bin flip.bin && { echo "flip.bin is not damaged"; exit 1; }
: > empty.bin
echo "not an armxfer file" > text.bin
head -c $(($(stat -c %s aligned.bin) - 7)) aligned.bin > cut_aligned.bin
head -c $(($(stat -c %s map.bin) / 3)) map.bin > cut_map.bin
mkdir -p folder.bin

# ---- the check --------------------------------------------------------------------------------
snapshot() { find "$W" -path "$W/log" -prune -o -printf '%P %y %s %T@\n' | LC_ALL=C sort; }
fail=0 n=0
# refuse NEEDLE... -- ARGS...: `armxfer ARGS` must fail, its message contain every NEEDLE, its
# stdout stay empty and the work folder stay as it was.
refuse() {
  local needles=() rc=0 before after msg
  while [[ $1 != -- ]]; do needles+=("$1"); shift; done
  shift
  n=$((n + 1))
  before=$(snapshot)
  timeout 60 "$A" "$@" > log/stdout 2> log/stderr || rc=$?
  after=$(snapshot)
  msg=$(cat log/stderr)
  local why=""
  if [[ $rc -eq 0 || $rc -eq 124 ]]; then why="not refused (exit $rc)"; fi
  for s in "${needles[@]}"; do
    [[ -n $why || $msg == *"$s"* ]] || why="message lacks '$s'"
  done
  [[ -n $why || ! -s log/stdout ]] || why="printed a result: $(head -c 200 log/stdout)"
  [[ -n $why || $before == "$after" ]] ||
    why="wrote files: $(diff <(echo "$before") <(echo "$after") | grep '^[<>]' | head -5 | tr '\n' ' ' || true)"
  if [[ -n $why ]]; then
    echo "FAIL: armxfer $*: $why; stderr: $msg"
    fail=1
  else
    echo "ok: armxfer $* -> ${msg//$'\n'/ }"
  fi
}

# ---- train ------------------------------------------------------------------------------------
t=(train --steps 4096 --quiet --out out-train)
refuse "--arm" "9" -- "${t[@]}" --arm 9
refuse "--arm" "1" -- "${t[@]}" --arm 1
refuse "--task" "walk" -- "${t[@]}" --task walk
# Unequal links: the training's config names them and its checkpoint carries them.
"$A" train --arm 2 --task reach --steps 4096 --quiet --out uneq --set arm.lengths=0.7,0.3 > /dev/null
grep -q '"lengths": "0.7,0.3"' uneq/config.json
"$A" eval --arm 2 --task reach --checkpoint uneq/checkpoint.bin --episodes 5 | grep -q '"success_rate"'
refuse "arm.lengths" "1 lengths for an arm of 2 joints" -- "${t[@]}" --arm 2 --set arm.lengths=0.5
refuse "arm.lengths" "link 1 length -0.5 must be finite and > 0" -- "${t[@]}" --arm 2 --set arm.lengths=0.5,-0.5
refuse "arm.lengths" '"x" is not a number' -- "${t[@]}" --arm 2 --set arm.lengths=0.5,x
refuse "arm.lengths" "link 0 length inf" -- "${t[@]}" --arm 2 --set arm.lengths=inf,1
refuse "--steps" "0" -- train --steps 0 --quiet --out out-train
refuse "--eval-every" "-5" -- "${t[@]}" --eval-every -5
refuse "foo.lr=1" "must start with ppo. or task." -- "${t[@]}" --set foo.lr=1
refuse 'unknown key "ppo.nope"' -- "${t[@]}" --set ppo.nope=1
refuse 'ppo.gamma = "abc"' -- "${t[@]}" --set ppo.gamma=abc
refuse "ppo.gamma = 1.5" -- "${t[@]}" --set ppo.gamma=1.5
refuse 'ppo.num_envs = "1e9"' -- "${t[@]}" --set ppo.num_envs=1e9
refuse "ppo.minibatch_size = 1000" -- "${t[@]}" --set ppo.minibatch_size=1000
refuse 'malformed override "ppo.gamma"' -- "${t[@]}" --set ppo.gamma
refuse "task.eps = 2" -- "${t[@]}" --set task.eps=2
refuse "task.max_steps = 0" -- "${t[@]}" --task push --set task.max_steps=0
# A Push parameter is not a Reach one.
refuse 'unknown key "task.ball_radius"' -- "${t[@]}" --task reach --set task.ball_radius=0.04

# ---- eval and render: the checkpoint ----------------------------------------------------------
for cmd in eval render; do
  c=("$cmd" --arm 2 --task reach)
  [[ $cmd == render ]] && c+=(--out out-render)
  refuse "nosuch.bin" -- "${c[@]}" --checkpoint nosuch.bin
  refuse "folder.bin" -- "${c[@]}" --checkpoint folder.bin
  refuse "cut.bin" "truncated" -- "${c[@]}" --checkpoint cut.bin
  refuse "flip.bin" "checksum mismatch" -- "${c[@]}" --checkpoint flip.bin
  refuse "empty.bin" "truncated" -- "${c[@]}" --checkpoint empty.bin
  refuse "text.bin" "bad magic" -- "${c[@]}" --checkpoint text.bin
  refuse "aligned.bin" "kind" -- "${c[@]}" --checkpoint aligned.bin
  # A checkpoint of another arm or task than --arm and --task say.
  refuse "r3/checkpoint.bin" "shape mismatch" "arm=3" -- "${c[@]}" --checkpoint r3/checkpoint.bin
  refuse "p2/checkpoint.bin" "shape mismatch" "task=push" -- "${c[@]}" --checkpoint p2/checkpoint.bin
  refuse "r2/checkpoint.bin" "shape mismatch" "task=push" -- "$cmd" --arm 2 --task push --checkpoint r2/checkpoint.bin
  refuse "--arm" "8" -- "$cmd" --arm 8 --checkpoint r2/checkpoint.bin
  refuse "--task" "walk" -- "$cmd" --arm 2 --task walk --checkpoint r2/checkpoint.bin
  refuse "--checkpoint" -- "$cmd" --arm 2 --task reach
done
refuse "--episodes" "0" -- eval --arm 2 --checkpoint r2/checkpoint.bin --episodes 0
# render's .svg file goes into an existing folder.
refuse "no/such/dir/ep.svg" "does not exist" -- render --arm 2 --checkpoint r2/checkpoint.bin --out no/such/dir/ep.svg

# ---- record -----------------------------------------------------------------------------------
r=(record --source 2 --target 3 --episodes 4 --out out.bin)
refuse "nosuch.bin" -- "${r[@]}" --source-checkpoint nosuch.bin --target-checkpoint r3/checkpoint.bin
refuse "cut.bin" "truncated" -- "${r[@]}" --source-checkpoint cut.bin --target-checkpoint r3/checkpoint.bin
refuse "flip.bin" "checksum mismatch" -- "${r[@]}" --source-checkpoint r2/checkpoint.bin --target-checkpoint flip.bin
# Arms swapped, a target of the source's arm, and Push instead of Reach.
refuse "r3/checkpoint.bin" "shape mismatch" -- "${r[@]}" --source-checkpoint r3/checkpoint.bin --target-checkpoint r2/checkpoint.bin
refuse "r2/checkpoint.bin" "shape mismatch" -- "${r[@]}" --source-checkpoint r2/checkpoint.bin --target-checkpoint r2/checkpoint.bin
refuse "p2/checkpoint.bin" "shape mismatch" "task=push" -- "${r[@]}" --source-checkpoint p2/checkpoint.bin --target-checkpoint r3/checkpoint.bin
refuse "--source 2 --target 2" "must differ" -- record --source 2 --target 2 --source-checkpoint r2/checkpoint.bin --target-checkpoint r2/checkpoint.bin --out out.bin
refuse "--source 3 --target 4" -- record --source 3 --target 4 --source-checkpoint r3/checkpoint.bin --target-checkpoint r3/checkpoint.bin --out out.bin
refuse "--source" "9" -- record --source 9 --target 3 --source-checkpoint r2/checkpoint.bin --target-checkpoint r3/checkpoint.bin --out out.bin
refuse "--episodes" "0" -- record --source 2 --target 3 --episodes 0 --source-checkpoint r2/checkpoint.bin --target-checkpoint r3/checkpoint.bin --out out.bin
refuse "--out" -- record --source 2 --target 3 --source-checkpoint r2/checkpoint.bin --target-checkpoint r3/checkpoint.bin
refuse "no/such/dir/out.bin" "does not exist" -- record --source 2 --target 3 --episodes 4 --source-checkpoint r2/checkpoint.bin --target-checkpoint r3/checkpoint.bin --out no/such/dir/out.bin
# The CSV's folder is missing: no dataset either.
refuse "no/such/dir/out.csv" "does not exist" -- "${r[@]}" --source-checkpoint r2/checkpoint.bin --target-checkpoint r3/checkpoint.bin --csv no/such/dir/out.csv

# ---- fit-mapping ------------------------------------------------------------------------------
f=(fit-mapping --source 2 --target 3 --set mapping.epochs=1 --out out-map.bin)
refuse "nosuch.bin" -- "${f[@]}" --dataset nosuch.bin
refuse "text.bin" "bad magic" -- "${f[@]}" --dataset text.bin
refuse "cut_aligned.bin" "truncated" -- "${f[@]}" --dataset cut_aligned.bin
refuse "r2/checkpoint.bin" "kind" -- "${f[@]}" --dataset r2/checkpoint.bin
refuse "map.bin" "kind" -- "${f[@]}" --dataset map.bin
refuse "--align" "spline" -- "${f[@]}" --dataset aligned.bin --align spline
refuse "ppo.gamma=0.9" "must start with mapping." -- "${f[@]}" --dataset aligned.bin --set ppo.gamma=0.9
refuse 'unknown key "mapping.nope"' -- "${f[@]}" --dataset aligned.bin --set mapping.nope=1
refuse 'mapping.epochs = "x"' -- "${f[@]}" --dataset aligned.bin --set mapping.epochs=x
refuse "mapping.epochs = 0" -- "${f[@]}" --dataset aligned.bin --set mapping.epochs=0
refuse "mapping.kinematic_samples = 5" -- "${f[@]}" --dataset aligned.bin --preset pair-cycle --set mapping.kinematic_samples=5
refuse "--preset" "best" -- "${f[@]}" --dataset aligned.bin --preset best
refuse "no/such/dir/map.bin" "does not exist" -- fit-mapping --source 2 --target 3 --set mapping.epochs=1 --dataset aligned.bin --out no/such/dir/map.bin
refuse "--source 2 --target 2" "must differ" -- fit-mapping --source 2 --target 2 --dataset aligned.bin --out out-map.bin

# ---- transfer-eval ----------------------------------------------------------------------------
x=(transfer-eval --source 2 --target 3 --episodes 5)
refuse "nosuch.bin" -- "${x[@]}" --task push --checkpoint nosuch.bin --mapping analytic
refuse "arm.target.lengths" "2 lengths for an arm of 3 joints" -- "${x[@]}" --task reach --checkpoint r2/checkpoint.bin --mapping analytic --set arm.target.lengths=0.5,0.5
refuse "ppo.gamma=0.9" "arm.target.lengths only" -- "${x[@]}" --task reach --checkpoint r2/checkpoint.bin --mapping analytic --set ppo.gamma=0.9
refuse "cut.bin" "truncated" -- "${x[@]}" --task reach --checkpoint cut.bin --mapping analytic
refuse "p2/checkpoint.bin" "shape mismatch" -- "${x[@]}" --task reach --checkpoint p2/checkpoint.bin --mapping analytic
refuse "r2/checkpoint.bin" "shape mismatch" -- "${x[@]}" --task push --checkpoint r2/checkpoint.bin --mapping analytic
refuse "r3/checkpoint.bin" "shape mismatch" -- "${x[@]}" --task reach --checkpoint r3/checkpoint.bin --mapping analytic
refuse "--task" "walk" -- "${x[@]}" --task walk --checkpoint p2/checkpoint.bin --mapping analytic
refuse "--episodes" "0" -- transfer-eval --source 2 --target 3 --task push --checkpoint p2/checkpoint.bin --episodes 0
# --mapping: a mapping file, analytic or naive.
refuse "nosuch_map.bin" -- "${x[@]}" --task push --checkpoint p2/checkpoint.bin --mapping nosuch_map.bin
refuse "Analytic" -- "${x[@]}" --task push --checkpoint p2/checkpoint.bin --mapping Analytic
refuse "cut_map.bin" "truncated" -- "${x[@]}" --task push --checkpoint p2/checkpoint.bin --mapping cut_map.bin
refuse "text.bin" "bad magic" -- "${x[@]}" --task push --checkpoint p2/checkpoint.bin --mapping text.bin
refuse "aligned.bin" "kind" -- "${x[@]}" --task push --checkpoint p2/checkpoint.bin --mapping aligned.bin
refuse "r2/checkpoint.bin" "kind" -- "${x[@]}" --task push --checkpoint p2/checkpoint.bin --mapping r2/checkpoint.bin
refuse "--source 3 --target 2" -- transfer-eval --source 3 --target 2 --task reach --checkpoint r3/checkpoint.bin --mapping analytic

echo "$n refusals checked"
[[ $fail -eq 0 ]] || exit 1
echo "cli_refusals: OK"
