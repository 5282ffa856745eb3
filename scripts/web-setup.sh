#!/usr/bin/env bash
# Set-up for the browser side (web/): installs what is missing of Debian's emscripten and
# chromium (and node/npm when there is no node at all), the npm packages of web/ from its
# lock file (puppeteer-core drives the Debian chromium and downloads no browser; draco3d
# is the benchmark's reference), then builds web/dist/nmsh_decoder.wasm. Idempotent; kept
# apart from scripts/setup.sh so the C++ set-up stays lean.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(emscripten chromium node-typescript)  # tsc: the package test type-checks nmsh.d.ts
command -v node >/dev/null || PACKAGES+=(nodejs)
command -v npm >/dev/null || PACKAGES+=(npm)
scripts/install-missing.sh "${PACKAGES[@]}"

# npm packages: reinstall only when the lock file changed since the last install.
stamp=web/node_modules/.nmsh-lock
if ! cmp -s web/package-lock.json "$stamp" 2>/dev/null; then
  echo "web-setup: npm ci in web/" >&2
  (cd web && PUPPETEER_SKIP_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  cp web/package-lock.json "$stamp"
fi

bash web/build.sh
