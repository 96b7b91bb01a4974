#!/usr/bin/env bash
# A compiler launcher that logs the wall time of every compile: one line "SECONDS OUTPUT_FILE"
# appended to $TIME_COMPILE_LOG (default /tmp/armxfer-build-times.log). Use it as
#
#   cmake --preset release -DCMAKE_CXX_COMPILER_LAUNCHER="$PWD/scripts/time_compile.sh"
#   cmake --build --preset release -j2 && sort -n /tmp/armxfer-build-times.log | tail
#
# It does not combine with ccache; remove it with -DCMAKE_CXX_COMPILER_LAUNCHER= .
start=$(date +%s.%N)
"$@"
rc=$?
out="" prev=""
for a in "$@"; do
  [[ $prev == -o ]] && out=$a
  prev=$a
done
printf '%.1f %s\n' "$(echo "$(date +%s.%N) - $start" | bc -l)" "$out" >> "${TIME_COMPILE_LOG:-/tmp/armxfer-build-times.log}"
exit $rc
