#!/usr/bin/env bash
# README command 2: set up (packages + build) and run the whole test suite through ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
ctest --test-dir "${NMSH_BUILD_DIR:-build}" --output-on-failure -j2 "$@"
