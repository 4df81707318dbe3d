#!/usr/bin/env bash
# Line coverage of src/ and apps/ (the coverage preset: Debug + gcov, build/coverage), from the
# whole ctest suite; gcovr (Debian's) prints the table and writes build/coverage/coverage.html.
# Extra arguments go to ctest (e.g. -LE soak to leave the soak out).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset coverage >/dev/null
cmake --build --preset coverage -- -j"${JOBS:-$(nproc)}"
find build/coverage -name '*.gcda' -delete
ctest --preset coverage "$@" || echo "coverage: some tests failed (the figures below still count what ran)"
gcovr --root . --filter 'src/' --filter 'apps/' --exclude-unreachable-branches --gcov-ignore-parse-errors --print-summary \
  --html-details build/coverage/coverage.html --txt build/coverage/coverage.txt build/coverage
sort -t' ' -k1 build/coverage/coverage.txt | awk '$4 ~ /%$/ && $4+0 < 70 {print "under 70%:", $1, $4}'
