#!/usr/bin/env bash
# Copies a finished study's report into docs/results/ (what the README links to): REPORT.md, its
# SVG figures, summary.json and timing.json; and the sweep's table when there is one. Checkpoints,
# datasets and mappings stay in results/.
#   scripts/publish_results.sh [results/default] [results/sweep]
set -euo pipefail
study=${1:-results/default}
sweep=${2:-results/sweep}
out=docs/results
[[ -f $study/REPORT.md && -f $study/summary.json ]] || { echo "$study: no finished study (REPORT.md, summary.json)"; exit 1; }
mkdir -p "$out"
rm -f "$out"/*.svg
cp "$study"/REPORT.md "$study"/summary.json "$study"/timing.json "$study"/config.json "$out"/
cp "$study"/*.svg "$out"/
if [[ -f $sweep/sweep.md ]]; then cp "$sweep"/sweep.md "$sweep"/sweep.json "$out"/; fi
echo "published $study to $out: $(ls "$out" | wc -l) files, $(du -sh "$out" | cut -f1)"
