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
# Threads: fandisk at 5 levels, the last refining 29,952 edges (over 16,384), so two threads
# split it.
check "--threads 1 and 2 write the same mesh" '$B/nmenc $S/corpus/fandisk.obj -o $T/fan.nmsh --quiet -q 60 --levels 5 && $NMDEC $T/fan.nmsh -o $T/t1.ply --threads 1 --quiet && $NMDEC $T/fan.nmsh -o $T/t2.ply --threads 2 --quiet && cmp -s $T/t1.ply $T/t2.ply && $NMDEC $T/fan.nmsh --info | grep -q "\"edges\": [0-9]\{6,\}"'
check "bad --threads is an error" '! $NMDEC $F -o $T/x.ply --threads -1 2>/dev/null && ! $NMDEC $F -o $T/x.ply --threads 1.5 2>/dev/null'
# Limits (issue 12): one line naming the limit and the option that raises it.
check "--max-vertices below the stream is a one-line error naming it" '! $NMDEC $F -o $T/lim.ply --max-vertices 641 2>$T/err && [ "$(wc -l <$T/err)" = 1 ] && grep -q "max_vertices = 641 (raise it with --max-vertices)" $T/err && [ ! -e $T/lim.ply ]'
check "--max-vertices at the stream decodes" '$NMDEC $F -o $T/lim.ply --max-vertices 642 --quiet'
check "--max-vertices on a coarser --level only counts that level" '$NMDEC $F -o $T/lim1.ply --level 1 --max-vertices 42 --quiet -f'
check "--max-memory too small names max_memory" '! $NMDEC $F -o $T/mem.ply --max-memory 1K 2>$T/err && grep -q "max_memory = 1024 (raise it with --max-memory)" $T/err'
check "--max-memory takes suffixes" '$NMDEC $F -o $T/mem.ply --max-memory 64M --quiet'
check "--max-memory banana is refused" '! $NMDEC $F -o $T/mem2.ply --max-memory banana 2>$T/err && grep -q "^nmdec: error: --max-memory" $T/err'
check "--level 1e10 is a clean error" '! $NMDEC $F -o $T/lv.ply --level 1e10 2>$T/err && [ "$(wc -l <$T/err)" = 1 ] && grep -q -- "--level" $T/err'
check "--max-vertices 99999999999999999999 is a clean error" '! $NMDEC $F -o $T/lv.ply --max-vertices 99999999999999999999 2>$T/err && grep -q -- "--max-vertices" $T/err'
# The issue-12 bomb: 24 KB claiming 3 vertices and 10^8 triangles.
python3 - "$T/bomb.nmsh" <<'PY'
import struct, sys, zlib, random
def varint(v):
    out = b""
    while v >= 0x80:
        out += bytes([v & 0x7F | 0x80]); v >>= 7
    return out + bytes([v])
def chunk(t, p):
    head = bytes([ord(t)]) + struct.pack("<I", len(p)) + p
    return head + struct.pack("<I", zlib.crc32(head))
h = bytes([0, 0]) + varint(3) + varint(150000000) + varint(100000000) + varint(0) + varint(0) + b"\0" * 24
random.seed(1)
b = struct.pack("<4f", 0, 0, 0, 0.01) + bytes(random.randrange(256) for _ in range(24400))
open(sys.argv[1], "wb").write(b"NMSH\x02" + chunk("H", h) + chunk("B", b) + chunk("E", b""))
PY
check "the 24 KB bomb is refused from its header" '! $NMDEC $T/bomb.nmsh -o $T/bomb.ply 2>$T/err && grep -q "inconsistent (V=3, E=150000000, F=100000000)" $T/err && [ ! -e $T/bomb.ply ]'

[ $fails = 0 ] && echo "nmdec CLI: all checks passed"
exit $((fails > 0))
