#!/usr/bin/env bash
# Rewrites the golden PNGs of tests/golden_image_test.cpp from the current build. Run it only
# when a picture is meant to change (say why in the commit), never to make a test pass.
#   bash tests/golden/regenerate.sh [build-dir]     (default build/release)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="${1:-$here/../../build/release}"
cmake --build "$build" --target golden_image_test
DASRAY_GOLDEN_WRITE=1 "$build/tests/golden_image_test" --gtest_filter='AllModes/*'
ls "$here"/*.png | wc -l | xargs echo "golden PNGs:"
