#!/usr/bin/env bash
# Renders an armxfer report.html in headless Chromium and checks that every figure rendered.
#
# Usage: check_report_html.sh <report.html> <out_dir>
#
# 1. `--dump-dom`: the page's script (see include/armxfer/eval/report.hpp) counts the inlined
#    figures whose <svg> has a non-empty bounding box and writes the count to <body
#    data-figures-rendered>; it must equal the number of <figure class="armxfer-figure"> in the
#    file, and be > 0.
# 2. `--screenshot` at 1280x2000: the PNG must exist and not be blank (more than 1% of its pixels
#    non-white), decoded by png_nonblank.py next to this script (python3's zlib and struct only).
#
# Exit codes: 0 pass, 1 fail, 77 skipped (chromium, or python3 for the PNG check, not installed;
# `scripts/bootstrap.sh --with-browser` installs both). Outputs in <out_dir>: dom.html,
# report.png, chromium-*.log.
set -uo pipefail

if [[ $# -ne 2 ]]; then
  echo "usage: $0 <report.html> <out_dir>" >&2
  exit 2
fi
html=$1
out=$2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

if ! command -v chromium >/dev/null 2>&1; then
  echo "chromium not installed: skipping"
  exit 77
fi
if [[ ! -f "$html" ]]; then
  echo "FAIL: $html does not exist"
  exit 1
fi
mkdir -p "$out" || exit 1
html_abs=$(cd "$(dirname "$html")" && pwd)/$(basename "$html")
out_abs=$(cd "$out" && pwd)
profile=$(mktemp -d "${TMPDIR:-/tmp}/armxfer-chromium.XXXXXX") || exit 1
trap 'rm -rf "$profile"' EXIT

flags=(--headless --no-sandbox --disable-gpu --no-first-run --disable-background-networking
       --disable-extensions --disable-sync --no-default-browser-check --mute-audio
       --hide-scrollbars "--user-data-dir=$profile")

expected=$(grep -o '<figure class="armxfer-figure"' "$html_abs" | wc -l)
if [[ "$expected" -le 0 ]]; then
  echo "FAIL: $html has no <figure class=\"armxfer-figure\"> elements"
  exit 1
fi

# 1. The DOM after the page's script ran.
timeout 120 chromium "${flags[@]}" --virtual-time-budget=5000 --dump-dom "file://$html_abs" \
  >"$out_abs/dom.html" 2>"$out_abs/chromium-dom.log"
rc=$?
if [[ $rc -ne 0 ]]; then
  echo "FAIL: chromium --dump-dom exited with $rc (log: $out_abs/chromium-dom.log)"
  tail -n 20 "$out_abs/chromium-dom.log"
  exit 1
fi
rendered=$(grep -o 'data-figures-rendered="[0-9]*"' "$out_abs/dom.html" | head -n 1 | grep -o '[0-9][0-9]*')
if [[ -z "$rendered" ]]; then
  echo "FAIL: no data-figures-rendered attribute on <body> in the rendered DOM ($out_abs/dom.html): the script did not run"
  exit 1
fi
if [[ "$rendered" -ne "$expected" ]]; then
  echo "FAIL: $rendered of $expected figures rendered with a non-empty bounding box"
  exit 1
fi
echo "dom: $rendered/$expected figures rendered"

# 2. A screenshot that is not blank.
rm -f "$out_abs/report.png"
timeout 120 chromium "${flags[@]}" --virtual-time-budget=5000 "--screenshot=$out_abs/report.png" \
  --window-size=1280,2000 "file://$html_abs" >"$out_abs/chromium-screenshot.log" 2>&1
rc=$?
if [[ $rc -ne 0 || ! -s "$out_abs/report.png" ]]; then
  echo "FAIL: chromium --screenshot exited with $rc and wrote no $out_abs/report.png (log: $out_abs/chromium-screenshot.log)"
  tail -n 20 "$out_abs/chromium-screenshot.log"
  exit 1
fi
if ! command -v python3 >/dev/null 2>&1; then
  echo "python3 not installed: the screenshot check is skipped (scripts/bootstrap.sh --with-browser installs it)"
  exit 77
fi
python3 "$here/png_nonblank.py" "$out_abs/report.png" 0.01 || exit 1
echo "PASS: $html"
