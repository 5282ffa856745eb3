#!/usr/bin/env bash
# Installs the Debian packages nmsh needs (only those missing), then configures and
# builds into ${NMSH_BUILD_DIR:-build}. Idempotent; safe to run on a fresh Debian 12 as root.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(build-essential cmake libopenmesh-dev libeigen3-dev libzstd-dev libdraco-dev draco doctest-dev clang libclang-rt-14-dev)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

BUILD_DIR=${NMSH_BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" 2>&1 | grep -E "error|warning: unused|Error" || true
cmake --build "$BUILD_DIR" -j"$(nproc)" >/dev/null  # fails loudly if the first pass failed
