#!/usr/bin/env bash
# Every test: install what is missing, build Release, run ctest (real-scan tests skip with a
# message when ../shared/data is absent).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/install-e2e-deps.sh
bash scripts/build.sh
ctest --preset release "$@"
