#!/usr/bin/env bash
# nmdemo option parsing: every bad value is a one-line error before any work (issue 12:
# `-q banana` used to encode at quality 0). usage: nmdemo.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
source "$(dirname "$0")/lib/common.sh"
cli_setup nmdemo spot.obj

check_error "quality banana" "-q" "$mesh" --out "$tmp/o" -q banana
check_error "quality 101" "-q" "$mesh" --out "$tmp/o" -q 101
check_error "quality nan" "-q" "$mesh" --out "$tmp/o" -q nan
check_error "bad method" "--method" "$mesh" --out "$tmp/o" --method nope
check_error "piece 0" "--piece" "$mesh" --out "$tmp/o" --piece 0
check_error "piece -1" "--piece" "$mesh" --out "$tmp/o" --piece -1
check_error "piece 1e3" "--piece" "$mesh" --out "$tmp/o" --piece 1e3
check_error "missing value" "-q" "$mesh" -q
check_error "unknown option" "--frobnicate" "$mesh" --frobnicate
[ -e "$tmp/o" ] && fail "an output folder was made on error"
"$tool" --help | grep -q -- "--piece" || fail "--help does not list --piece"

if [ "$failures" -ne 0 ]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "nmdemo CLI: all checks passed"
