#!/usr/bin/env bash
# Fails when a file speaks of how the work was organised instead of the product: the word for a
# working period (the word spelt in `word` below, any case) or a tracker reference (issue, issues,
# PR or pull request, then a number, with or without a hash). The product speaks of its versions,
# commands and results.
#
#   scripts/check_wording.sh PATH...   every text file under each PATH (a file or a folder)
#
# Prints each offending line as FILE:LINE:TEXT and exits 1 if there is one; exits 0 otherwise.
set -euo pipefail
if [ "$#" -eq 0 ]; then
  echo "usage: $0 PATH..." >&2
  exit 2
fi
for p in "$@"; do
  if [ ! -e "$p" ]; then
    echo "check_wording: $p: no such file or folder" >&2
    exit 2
  fi
done
word="sess""ions?"  # split so that this script does not match itself
tracker="(issues?|PR|pull request)[[:space:]]*#?[0-9]+"
# -I: skip binary files (fuzz corpora, checkpoints); -w on the word only.
if grep -r -n -I -i -E -e "\\b${word}\\b" -e "\\b${tracker}\\b" \
     --exclude-dir=.git --exclude-dir=build --exclude-dir=results "$@"; then
  echo "check_wording: the lines above name a working period or a tracker reference;" \
       "say what the product does, or move the history to docs/experiments.md by date and commit" >&2
  exit 1
fi
echo "check_wording: $# path(s) clean"
