#!/usr/bin/env bash
# Installs, with apt-get, the Debian 12 packages dasray needs to build and test, skipping
# those already present. Run as root (or with sudo).
set -euo pipefail
packages=(
  cmake ninja-build g++ pkg-config
  libgtest-dev libgmock-dev libbenchmark-dev
  zlib1g-dev libpng-dev libtbb-dev nlohmann-json3-dev libcli11-dev
)
extra_file="$(dirname "$0")/debian-packages.txt"
if [[ -f "$extra_file" ]]; then
  while read -r name _; do [[ -n "$name" && "$name" != \#* ]] && packages+=("$name"); done <"$extra_file"
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
export DEBIAN_FRONTEND=noninteractive
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  apt-get update -qq || true
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# Optional: a real head CT in Hounsfield units (Cranium.inv3) for the default run and its
# tests. Without it the default run falls back to the phantom and the tests skip.
if ! dpkg-query -W -f='${Status}' invesalius-examples 2>/dev/null | grep -q "install ok installed"; then
  apt-get install -y -qq --no-install-recommends invesalius-examples ||
    echo "note: invesalius-examples could not be installed; the real-CT default render will be skipped"
fi
