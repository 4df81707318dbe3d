#!/usr/bin/env bash
# What the browser tests of dasray serve need (tests/e2e): Debian's chromium and the npm test
# packages (playwright-core, ws) at the versions in package-lock.json. Uses the machine's
# Node.js >= 20 (Debian's nodejs 18 is too old for playwright-core, so it is not installed
# here); without node or npm the tests skip with a message.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! dpkg-query -W -f='${Status}' chromium 2>/dev/null | grep -q "install ok installed"; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium ||
    echo "note: chromium could not be installed; the browser test will be skipped"
fi
if command -v npm >/dev/null; then
  (cd tests/e2e && npm ci --no-audit --no-fund) || echo "note: npm ci failed; the e2e tests will be skipped"
else
  echo "note: npm not found; the e2e tests will be skipped"
fi
