#!/usr/bin/env bash
# nmdec command line: help, decoding, --level, --info JSON, --incremental files,
# no overwrite without -f, one-line errors with exit 1. Args: BUILD_DIR SOURCE_DIR.
set -u
B=$1 S=$2
NMDEC=$B/nmdec
G=$S/corpus/golden
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fails=$((fails + 1)); fi; }

[ -x "$NMDEC" ] || { echo "nmdec not built"; exit 1; }
check "--help exits 0 and lists options" '$NMDEC --help | grep -q -- "--incremental" '
check "no input is an error" '! $NMDEC 2>/dev/null'
check "unknown option is a one-line error" '[ "$($NMDEC --bogus 2>&1 | wc -l)" = 1 ] && ! $NMDEC --bogus 2>/dev/null'

F=$G/icosahedron-vnm-3.nmsh
check "decodes the finest level to PLY" '$NMDEC $F -o $T/out.ply --quiet && [ -s $T/out.ply ]'
check "PLY has 642 vertices" 'grep -a -q "element vertex 642" $T/out.ply'
check "refuses to overwrite" '! $NMDEC $F -o $T/out.ply 2>$T/err && grep -q "already exists" $T/err'
check "-f overwrites" '$NMDEC $F -o $T/out.ply -f'
check "--level 1 gives 42 vertices (OFF)" '$NMDEC $F -o $T/l1.off --level 1 && sed -n 2p $T/l1.off | grep -q "^42 80 "'
check "--level beyond the stream is an error" '! $NMDEC $F -o $T/l9.obj --level 9 2>$T/err && grep -q "levels 0..3" $T/err'
check "--info prints JSON with per-level counts" '$NMDEC $F --info > $T/info.json && python3 -c "
import json,sys; d=json.load(open(\"$T/info.json\")); assert d[\"version\"]==1 and d[\"levels\"]==3
assert [l[\"vertices\"] for l in d[\"per_level\"]]==[12,42,162,642]
assert sum(l[\"bytes\"] for l in d[\"per_level\"])+d[\"header_bytes\"]+9==d[\"bytes\"]"'
check "--incremental writes every level" '$NMDEC $F -o $T/inc.obj --incremental 37 && for k in 0 1 2 3; do [ -s $T/inc.L$k.obj ] || exit 1; done'
check "incremental finest level equals one-shot" '$NMDEC $F -o $T/one.obj && cmp -s $T/one.obj $T/inc.L3.obj'
check "stdin input" '$NMDEC - -o $T/stdin.obj < $F && cmp -s $T/one.obj $T/stdin.obj'
check "corrupt file: exit 1, one line naming the file" '! $NMDEC $G/invalid/level-payload-bit-flip.nmsh -o $T/x.ply 2>$T/err && [ "$(wc -l < $T/err)" = 1 ] && grep -q "level-payload-bit-flip.nmsh: level 1 chunk: checksum mismatch" $T/err'
check "truncated file is an error" '! $NMDEC $G/invalid/truncated-in-level-1.nmsh -o $T/x.ply 2>$T/err && grep -q "ends early" $T/err'
check "truncated file still gives its complete levels incrementally" '! $NMDEC $G/invalid/truncated-in-level-1.nmsh -o $T/t.ply --incremental 64 2>/dev/null; [ -s $T/t.L0.ply ] && [ ! -e $T/t.L1.ply ]'
check "missing input file" '! $NMDEC $T/nope.nmsh -o $T/x.ply 2>$T/err && grep -q "nope.nmsh: cannot open" $T/err'
check "bad output extension" '! $NMDEC $F -o $T/x.xyz 2>/dev/null'
[ $fails = 0 ] && echo "nmdec CLI: all checks passed"
exit $((fails > 0))
