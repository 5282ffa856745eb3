#!/usr/bin/env bash
# The whole suite once more, built with clang (so every test compiles with both GCC and
# clang) under AddressSanitizer + UndefinedBehaviorSanitizer (NMSH_SANITIZE), in its own
# build dir (${NMSH_SANITIZE_BUILD_DIR:-build-asan}). The vendored-build tests are left
# to the main run: they compile format/ with their own flags, sanitizers have no say.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${NMSH_SANITIZE_BUILD_DIR:-build-asan}
CXX=${NMSH_SANITIZE_CXX:-clang++} NMSH_BUILD_DIR=$dir scripts/setup.sh -DNMSH_SANITIZE=ON
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir "$dir" --output-on-failure -j2 -E 'vendored' "$@"
