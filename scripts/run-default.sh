#!/usr/bin/env bash
# The main job on the built-in default: install what is missing, build Release, render the
# 256^3 Shepp–Logan CT phantom with the ct-bone preset to dasray-default.png and print the
# per-stage times.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh dasray_cli
./build/release/dasray render --phantom shepp-logan --preset ct-bone --size 512x512 \
  --azimuth 30 --elevation 20 -o dasray-default.png
