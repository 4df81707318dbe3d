#!/usr/bin/env bash
# The main job on a built-in default: install what is missing, build Release, then render
#  1. the built-in 256^3 Shepp–Logan CT phantom (ct-bone) to dasray-phantom.png, and
#  2. the real head CT that Debian's invesalius-examples ships (Cranium.inv3, Hounsfield units)
#     to dasray-ct.png with ray-casting DAS, when that package could be installed,
# printing rays, samples per ray and the per-stage times of each.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh dasray_cli
dasray=./build/release/dasray
$dasray render --phantom shepp-logan --preset ct-bone --size 512x512 --azimuth 30 --elevation 20 \
  -o dasray-phantom.png
cranium=/usr/share/doc/invesalius-examples/examples/Cranium.inv3
if [[ -f "$cranium" ]]; then
  $dasray render "$cranium" --preset ct-bone --mode das --size 512x512 --azimuth 20 --elevation 10 -o dasray-ct.png
else
  echo "(invesalius-examples is not installed: skipped the real-CT render)"
fi
