#!/usr/bin/env bash
# Installs armxfer's build, test and docs dependencies from Debian's packages.
# Idempotent: does nothing (no apt-get at all) when every package is already installed.
# Usage: scripts/bootstrap.sh [--with-browser]   (--with-browser adds chromium and python3 for the HTML
# report check: chromium renders report.html, python3 decodes its screenshot)
set -euo pipefail
pkgs=(build-essential clang-14 libclang-rt-14-dev cmake make libeigen3-dev libboost-dev catch2
      libbenchmark-dev libcli11-dev nlohmann-json3-dev doxygen)
if [[ "${1:-}" == "--with-browser" ]]; then pkgs+=(chromium python3); fi
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "bootstrap: all ${#pkgs[@]} packages present"
  exit 0
fi
echo "bootstrap: installing ${missing[*]}"
SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
