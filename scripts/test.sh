#!/usr/bin/env bash
# One command: install what is missing (with the test readers), build, and run the whole test suite.
# Extra arguments go to ctest, e.g. scripts/test.sh -L regression.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --test
scripts/build.sh
cd build
ctest --output-on-failure -j "$(nproc 2>/dev/null || echo 2)" --timeout 1500 "$@"
