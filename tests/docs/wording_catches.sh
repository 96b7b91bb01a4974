#!/usr/bin/env bash
# check_wording.sh refuses each kind of line it is meant to catch, names the file and line, and
# passes a clean file and the HTML entity of an apostrophe.
# Usage: wording_catches.sh <check_wording.sh> <scratch folder>
set -euo pipefail
check=$1
dir=$2
rm -rf "$dir"
mkdir -p "$dir"
printf 'clean text, &#39;quoted&#39;, colour #333, 5 issues found\n' > "$dir/clean.md"
bash "$check" "$dir/clean.md" > /dev/null
# The words are split so that this file itself passes the check.
w="Sess""ion"
i="iss""ue"
n=0
for line in "measured in $w 12" "two ${w}s later" "see $i 4" "see $i #4" "closes P""R 7" "I${i:1}s 3 and 4"; do
  n=$((n + 1))
  printf 'fine\n%s\n' "$line" > "$dir/bad$n.md"
  if out=$(bash "$check" "$dir" 2> /dev/null); then
    echo "not caught: '$line'"
    exit 1
  fi
  grep -q "bad$n.md:2:" <<< "$out" || { echo "no FILE:LINE for '$line': $out"; exit 1; }
  rm "$dir/bad$n.md"
done
echo "all $n kinds caught"
