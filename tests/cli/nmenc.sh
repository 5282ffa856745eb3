#!/usr/bin/env bash
# nmenc command line: help lists every option, one-line errors with exit 1, no overwrite
# without -f, stdout output, --stats JSON, and a stream nmdec decodes. Args: BUILD_DIR SOURCE_DIR.
set -u
B=$1 S=$2
NMENC=$B/nmenc NMDEC=$B/nmdec
M=$S/corpus/fandisk.obj
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fails=$((fails + 1)); fi; }

[ -x "$NMENC" ] || { echo "nmenc not built"; exit 1; }
for opt in -o -f -q --target-psnr --target-size --best-effort --max-vertices --method --levels --aperture --foot-reach --vnm-levels --base-size --feature-angle --predictor --format-version --step --stats --threads -v --quiet --help; do
  check "--help lists $opt" '$NMENC --help | grep -qE -- "[ ,]$opt( |,|$)"'
done
check "no input: exit 1, one line" '[ "$($NMENC 2>&1 | wc -l)" = 1 ] && ! $NMENC 2>/dev/null'
check "missing file names the file" '$NMENC $T/nope.ply -o $T/x.nmsh 2>&1 | grep -q "nope.ply"'
check "bad -q is an error" '! $NMENC $M -o $T/x.nmsh -q 120 2>/dev/null'
check "bad method is an error" '! $NMENC $M -o $T/x.nmsh --method foo 2>/dev/null'
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n' > $T/bad.ply
check "malformed mesh: one line, exit 1" '[ "$($NMENC $T/bad.ply -o $T/x.nmsh 2>&1 | wc -l)" = 1 ] && ! $NMENC $T/bad.ply -o $T/x.nmsh 2>/dev/null'
check "encodes" '$NMENC $M -o $T/a.nmsh --quiet -q 40 --stats $T/a.json && [ -s $T/a.nmsh ]'
check "refuses to overwrite without -f" '! $NMENC $M -o $T/a.nmsh --quiet 2>/dev/null'
check "overwrites with -f" '$NMENC $M -o $T/a.nmsh --quiet -f -q 40'
check "stats JSON has per-level figures" 'python3 -c "import json,sys; d=json.load(open(\"$T/a.json\")); l=d[\"levels\"]; assert l and all(k in l[-1] for k in (\"vertices\",\"faces\",\"non_normal\",\"bytes\",\"rms\",\"hausdorff\",\"seconds\"))"'
check "stdout output equals the file" '$NMENC $M -o - --quiet -q 40 > $T/b.nmsh && cmp -s $T/a.nmsh $T/b.nmsh'
check "nmdec decodes it" '$NMDEC $T/a.nmsh -o $T/a.ply --quiet && [ -s $T/a.ply ]'
check "higher quality is larger" '$NMENC $M -o $T/c.nmsh --quiet -q 80 && [ $(stat -c %s $T/c.nmsh) -gt $(stat -c %s $T/a.nmsh) ]'
check "--threads 1 gives the bytes of every core" '$NMENC $M -o $T/t1.nmsh --quiet -q 40 --threads 1 && cmp -s $T/a.nmsh $T/t1.nmsh'
check "bad --threads is an error" '! $NMENC $M -o $T/x.nmsh --threads -1 2>/dev/null && ! $NMENC $M -o $T/x.nmsh --threads 1.5 2>/dev/null'
check "-v: a progress line per stage, with ETA" '$NMENC $M -o $T/p.nmsh -v -q 40 2>&1 | grep -E "^nmenc: +[0-9]+% remesh level 1/" | grep -q ETA'
check "--quiet: nothing on stderr" '[ -z "$($NMENC $M -o $T/q.nmsh --quiet -q 40 2>&1)" ]'

echo "nmenc cli: $fails failures"
[ $fails = 0 ]
