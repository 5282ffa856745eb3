#!/usr/bin/env bash
# Set-up for the browser side (web/): installs what is missing of Debian's emscripten and
# chromium (and node/npm when there is no node at all), the npm packages of web/ from its
# lock file (puppeteer-core drives the Debian chromium and downloads no browser; draco3d
# is the benchmark's reference), then builds web/dist/nmsh_decoder.wasm. Idempotent; kept
# apart from scripts/setup.sh so the C++ set-up stays lean.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(emscripten chromium)
command -v node >/dev/null || PACKAGES+=(nodejs)
command -v npm >/dev/null || PACKAGES+=(npm)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "web-setup: installing ${missing[*]}" >&2
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# npm packages: reinstall only when the lock file changed since the last install.
stamp=web/node_modules/.nmsh-lock
if ! cmp -s web/package-lock.json "$stamp" 2>/dev/null; then
  echo "web-setup: npm ci in web/" >&2
  (cd web && PUPPETEER_SKIP_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  cp web/package-lock.json "$stamp"
fi

bash web/build.sh
