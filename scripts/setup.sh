#!/usr/bin/env bash
# Installs the Debian packages nmsh needs (only those missing), then configures and
# builds into ${NMSH_BUILD_DIR:-build}. Idempotent; safe to run on a fresh Debian 12 as root.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(build-essential cmake libeigen3-dev libzstd-dev libdraco-dev draco doctest-dev libtbb-dev clang libclang-rt-14-dev)
scripts/install-missing.sh "${PACKAGES[@]}"

BUILD_DIR=${NMSH_BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" 2>&1 | grep -E "error|warning: unused|Error" || true
cmake --build "$BUILD_DIR" -j"$(nproc)" >/dev/null  # fails loudly if the first pass failed
