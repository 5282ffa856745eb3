#!/usr/bin/env bash
# README command 1: set up (packages + build) and run the main job on a bundled mesh.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
"${NMSH_BUILD_DIR:-build}"/nmdemo "${1:-corpus/fandisk.obj}"
