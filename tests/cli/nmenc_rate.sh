#!/usr/bin/env bash
# nmenc's rate controller from the command line: --target-psnr out of reach exits 1 with one
# line naming the best PSNR and its setting and writes nothing; --best-effort writes it with a
# warning; --target-size stays within the size; --max-vertices caps the finest level; PSNR
# rises with -q; --stats reports the trials. Args: BUILD_DIR SOURCE_DIR.
set -u
build=$1 src=$2
. "$src/tests/cli/lib/common.sh"
cli_setup nmenc spot.obj

stat_of() {  # stat_of FILE.json EXPR: a value from nmenc's --stats JSON
  python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print($2)" "$1"
}

# Out of reach: spot's remesh stays below 80 dB at any level count under the vertex cap
# (with a simplified base: the input as base mesh reaches 95 dB, checked after these).
check_error "--target-psnr 95 out of reach" "highest PSNR reached is" "$mesh" -o "$tmp/x.nmsh" --target-psnr 95 --no-input-base
[ ! -e "$tmp/x.nmsh" ] || fail "--target-psnr out of reach wrote a file"
grep -qE "cannot reach 95.00 dB: the highest PSNR reached is [0-9.]+ dB \([0-9]+ levels?, step" "$tmp/check_err" ||
  fail "message names neither the PSNR reached nor the setting: $(cat "$tmp/check_err")"
"$tool" "$mesh" -o "$tmp/b.nmsh" --target-psnr 95 --no-input-base --best-effort --stats "$tmp/b.json" 2>"$tmp/b.err" ||
  fail "--best-effort exits non-zero"
[ -s "$tmp/b.nmsh" ] || fail "--best-effort wrote nothing"
grep -q "^nmenc: warning: cannot reach 95.00 dB" "$tmp/b.err" || fail "--best-effort gave no warning: $(cat "$tmp/b.err")"
[ "$(stat_of "$tmp/b.json" 'd["rate_control"]["reached"]')" = False ] || fail "--stats does not say the target was missed"
"$tool" "$mesh" -o "$tmp/i.nmsh" --quiet --target-psnr 95 --stats "$tmp/i.json" || fail "--target-psnr 95 with the input as base failed"
python3 -c "import json,sys; r=json.load(open(sys.argv[1]))['rate_control']; assert r['reached'] and r['input_base'] is True, r" "$tmp/i.json" ||
  fail "--target-psnr 95: not reached with the input as base"

# Reachable target: reached, and said so in the stats.
"$tool" "$mesh" -o "$tmp/p.nmsh" --quiet --target-psnr 62 --stats "$tmp/p.json" || fail "--target-psnr 62 failed"
python3 -c "import json,sys; r=json.load(open(sys.argv[1]))['rate_control']; assert r['reached'] and r['psnr'] >= 62 and r['trial_count'] == len(r['trials']) > 0, r" "$tmp/p.json" ||
  fail "--target-psnr 62: not reached or trials not reported"

# Size: within the budget; an impossible budget is an error that writes nothing.
"$tool" "$mesh" -o "$tmp/s.nmsh" --quiet --target-size 2500 || fail "--target-size 2500 failed"
[ "$(stat -c %s "$tmp/s.nmsh")" -le 2500 ] || fail "--target-size 2500 wrote $(stat -c %s "$tmp/s.nmsh") bytes"
check_error "--target-size below the smallest file" "smallest file is" "$mesh" -o "$tmp/t.nmsh" --target-size 20
[ ! -e "$tmp/t.nmsh" ] || fail "--target-size out of reach wrote a file"

# Vertex cap, even when the quality would like more levels.
"$tool" "$mesh" -o "$tmp/v.nmsh" --quiet -q 90 --max-vertices 6000 --stats "$tmp/v.json" || fail "--max-vertices 6000 failed"
[ "$(stat_of "$tmp/v.json" 'd["levels"][-1]["vertices"]')" -le 6000 ] || fail "--max-vertices 6000 exceeded"
check_error "--max-vertices below one level" "max-vertices" "$mesh" -o "$tmp/w.nmsh" --max-vertices 10
check_error "--step with a target" "--step" "$mesh" -o "$tmp/w.nmsh" --step 0.01 --target-psnr 60

# PSNR rises with -q (or stays at the reported ceiling).
prev=0
for q in 20 40 60; do
  "$tool" "$mesh" -o "$tmp/q$q.nmsh" --quiet -q $q --stats "$tmp/q$q.json" || fail "-q $q failed"
  p=$(stat_of "$tmp/q$q.json" 'd["rate_control"]["psnr"]')
  python3 -c "import sys; p,prev=float(sys.argv[1]),float(sys.argv[2]); sys.exit(0 if p > prev else 1)" "$p" "$prev" ||
    fail "-q $q: PSNR $p not above $prev"
  prev=$p
done

echo "nmenc rate cli: $failures failures"
[ $failures = 0 ]
