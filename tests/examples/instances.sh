#!/usr/bin/env bash
# A program that links armxfer::instances compiles none of the instantiations the library holds,
# and runs on them. examples/downstream_5_3's object file must reference, and not define, PPO's
# training loop, Mapping<5, 3>::fit, record_aligned and both evaluate calls; the program must run.
#   instances.sh DOWNSTREAM_EXE DOWNSTREAM_OBJECT
set -euo pipefail
exe=$1 obj=$2
syms=$(nm -C "$obj")
fail=0
for pattern in 'armxfer::PPO<.*>::learn<' 'armxfer::Mapping<armxfer::PlanarArm<5, float>, armxfer::PlanarArm<3, float>, 64>::fit\(' \
               'armxfer::record_aligned<' 'armxfer::evaluate<armxfer::GaussianPolicy<' 'armxfer::evaluate<armxfer::Transferred<'; do
  if grep -E "^ +U (.* )?$pattern" <<< "$syms" > /dev/null; then
    if grep -E "^[0-9a-f]+ [TWtw] (.* )?$pattern" <<< "$syms" > /dev/null; then
      echo "FAIL: $obj defines $pattern (its extern template declaration did not apply)"
      fail=1
    fi
  else
    echo "FAIL: $obj does not reference $pattern from armxfer::instances"
    fail=1
  fi
done
[[ $fail -eq 0 ]] || exit 1
out=$("$exe" 16384)
echo "$out"
grep -Eq '^5-DoF Push after 16384 steps: success [0-9.]+; through Mapping<5, 3> \(end-effector error [0-9.]+\): [0-9.]+$' <<< "$out" ||
  { echo "FAIL: unexpected output"; exit 1; }
echo "instances: OK"
