#!/usr/bin/env bash
# The whole suite once more, built with clang (so every test compiles with both GCC and
# clang) under AddressSanitizer + UndefinedBehaviorSanitizer (NMSH_SANITIZE), in its own
# build dir (${NMSH_SANITIZE_BUILD_DIR:-build-asan}). The vendored-build tests are left
# to the main run: they compile format/ with their own flags, sanitizers have no say.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${NMSH_SANITIZE_BUILD_DIR:-build-asan}
CXX=${NMSH_SANITIZE_CXX:-clang++} NMSH_BUILD_DIR=$dir scripts/setup.sh -DNMSH_SANITIZE=ON
# The thread-count and rate-control tests repeat whole encodes that the other sanitized tests
# already run once; under ASan they took 867 s, 527 s and 174 s of a 1,093 s run (2026-12-16),
# so they run in the main suite only.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir "$dir" --output-on-failure -j2 -E 'vendored|test_threads|test_rate_control|nmenc_rate' "$@"
