#!/usr/bin/env bash
# `armxfer study` refuses a bad configuration before it runs anything: a non-zero exit, a message
# naming the key and the value, and no results directory.
# Usage: bad_config.sh <armxfer> <out_root>
set -uo pipefail
bin=$1
root=$2
rm -rf "$root"
fail=0
expect() {  # expect "<text the message must contain>" <study args...>
  local want=$1
  shift
  local msg rc
  msg=$(timeout 60 "$bin" study --out "$root" --quiet "$@" 2>&1)
  rc=$?
  if [[ $rc -eq 0 || $rc -eq 124 ]]; then
    echo "FAIL: study $* was not refused (exit $rc)"
    fail=1
  elif [[ $msg != *"$want"* ]]; then
    echo "FAIL: study $*: message lacks '$want': $msg"
    fail=1
  elif [[ -e $root ]]; then
    echo "FAIL: study $* wrote $root before refusing"
    fail=1
  else
    echo "ok: study $* -> $msg"
  fi
  rm -rf "$root"
}
expect "study.reach_steps = 0" --set study.reach_steps=0
expect "arm.source.lengths = \"1,2,3\": 3 lengths for an arm of 2 joints" --set arm.source.lengths=1,2,3
expect "arm.target.lengths = \"0.5,0,0.5\": link 1 length 0 must be finite and > 0" --set arm.target.lengths=0.5,0,0.5
expect "study.record_reach_steps = 0" --set study.record_reach_steps=0
expect "study.scratch_push_steps = -5" --set study.scratch_push_steps=-5
# A budget below one PPO iteration of its stage's configuration (64 x 256 = 16384 steps here).
expect "study.finetune_reach_steps = 10000: must be >= one PPO iteration (16384 steps)" \
  --set ppo.n_steps=256 --set study.finetune_reach_steps=10000
expect "ppo.minibatch_size" --set ppo.minibatch_size=1000
expect "ppo.gamma = 1.5" --set ppo.gamma=1.5
expect "study.seeds = 0" --set study.seeds=0
expect 'unknown key "study.nope"' --set study.nope=1
# A key the study sets itself would be overwritten without a word.
expect "the study sets mapping.epochs itself: set study.mapping_epochs" --set mapping.epochs=20
expect "Value 9 not in range" --source 9
expect "--source 3 --target 4" --source 3 --target 4
exit $fail
