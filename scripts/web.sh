#!/usr/bin/env bash
# The browser decoder and viewer (web/):
#   scripts/web.sh [--port N]   set up, build web/dist/nmsh_decoder.wasm, serve the viewer on
#                               http://127.0.0.1:N/web/viewer/ (default 8080; Ctrl-C stops)
#   scripts/web.sh --test       set up, build, run the browser tests in headless chromium
#   scripts/web.sh --bench      also build the native tools, make the horse/igea streams
#                               (build/web-bench/) and run the decode benchmark against draco3d
set -euo pipefail
cd "$(dirname "$0")/.."
mode=serve port=8080
while (($#)); do
  case $1 in
    --test) mode=test ;;
    --bench) mode=bench ;;
    --port) port=${2:?--port needs a number}; shift ;;
    -h|--help) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "web.sh: error: unknown option '$1' (try --help)" >&2; exit 1 ;;
  esac
  shift
done
scripts/web-setup.sh
case $mode in
  test) cd web && exec node --test test/decoder.test.js test/viewer.test.js test/package.test.js ;;
  bench)
    scripts/setup.sh
    web/bench/make-streams.sh
    exec node web/bench/run.js ;;
  serve) exec node web/serve.js --port "$port" ;;
esac
