#!/usr/bin/env bash
# nmremesh CLI (issue 4's interface): the finest level as a mesh, every level with
# --all-levels, per-level JSON, colours, --vnm-levels, --help, one-line errors.
# usage: nmremesh.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
source "$(dirname "$0")/lib/common.sh"
cli_setup nmremesh spot.obj

# 1. Stats JSON: `levels` with level / vertices / non_normal, vertices growing as V + E;
#    the output mesh is the finest level.
if "$tool" "$mesh" -o "$tmp/out.ply" --method vnm --levels 2 --stats "$tmp/s.json" --all-levels --quiet \
  --samples 20000 2>"$tmp/err"; then
  python3 - "$tmp/s.json" "$tmp/out.ply" "$tmp/out.L0.ply" "$tmp/out.L2.ply" <<'PY' || fail "JSON / mesh check"
import json, sys
r = json.load(open(sys.argv[1]))
lv = r["levels"]
assert [l["level"] for l in lv] == [0, 1, 2], lv
for l in lv:
    for k in ("vertices", "non_normal", "rms", "hausdorff", "volume_percent"):
        assert k in l, k
    assert 0 <= l["non_normal"] <= l["vertices"], l
assert lv[0]["vertices"] == r["base_vertices"] and lv[0]["non_normal"] == 0
assert lv[1]["vertices"] > lv[0]["vertices"] and lv[2]["vertices"] > lv[1]["vertices"]
assert lv[2]["rms"] < lv[1]["rms"] < lv[0]["rms"], lv
def ply_vertices(p):
    for line in open(p, "rb").read(600).split(b"\n"):
        if line.startswith(b"element vertex"):
            return int(line.split()[2])
assert ply_vertices(sys.argv[2]) == lv[2]["vertices"]
assert ply_vertices(sys.argv[3]) == lv[0]["vertices"]
assert ply_vertices(sys.argv[4]) == lv[2]["vertices"]
PY
else
  fail "vnm run exited non-zero: $(cat "$tmp/err")"
fi

# 2. --colors writes vertex colours; INM and --vnm-levels run; VVM reports every odd vertex non-normal.
"$tool" "$mesh" -o "$tmp/c.ply" --levels 1 --colors --quiet --samples 20000 2>/dev/null || fail "--colors run failed"
head -c 400 "$tmp/c.ply" | grep -q 'property uchar red' || fail "--colors wrote no colours"
"$tool" "$mesh" -o "$tmp/i.ply" --method inm --levels 2 --quiet --samples 20000 2>/dev/null || fail "inm run failed"
"$tool" "$mesh" --stats "$tmp/v1.json" --levels 2 --vnm-levels 1 --quiet --samples 20000 2>/dev/null ||
  fail "--vnm-levels run failed"
"$tool" "$mesh" --stats "$tmp/vvm.json" --method vvm --levels 1 --quiet --samples 20000 2>/dev/null || fail "vvm failed"
python3 - "$tmp/vvm.json" <<'PY' || fail "vvm non-normal count"
import json, sys
lv = json.load(open(sys.argv[1]))["levels"]
assert lv[1]["non_normal"] == lv[1]["vertices"] - lv[0]["vertices"], lv
PY

# 3. Help on stdout, exit 0, lists every option.
help=$("$tool" --help) || fail "--help exit status"
for opt in -o --method --levels --aperture --foot-reach --vnm-levels --base-size --all-levels --colors --stats --samples -v \
  --quiet; do
  echo "$help" | grep -q -- "$opt" || fail "--help does not list $opt"
done

# 4. Errors: one line on stderr starting with "nmremesh: error:" naming the problem, exit 1, no output file.
check_error "missing file" "nope.obj" "$tmp/nope.obj" -o "$tmp/x.ply"
check_error "no input" ""
check_error "unknown option" "--frobnicate" "$mesh" -o "$tmp/x.ply" --frobnicate
check_error "bad method" "--method" "$mesh" -o "$tmp/x.ply" --method nope
check_error "bad aperture" "--aperture" "$mesh" -o "$tmp/x.ply" --aperture 0
check_error "non-numeric levels" "--levels" "$mesh" -o "$tmp/x.ply" --levels two
check_error "negative vnm levels" "--vnm-levels" "$mesh" -o "$tmp/x.ply" --vnm-levels -1
check_error "bad foot reach" "--foot-reach" "$mesh" -o "$tmp/x.ply" --foot-reach 9
# Integers are range-checked before any cast (issue 12): 1e10 was undefined behaviour.
check_error "levels 1e10" "--levels" "$mesh" -o "$tmp/x.ply" --levels 1e10
check_error "levels 2.5" "--levels" "$mesh" -o "$tmp/x.ply" --levels 2.5
check_error "levels 11" "--levels" "$mesh" -o "$tmp/x.ply" --levels 11
check_error "base size 1e10" "--base-size" "$mesh" -o "$tmp/x.ply" --base-size 1e10
check_error "vnm levels beyond int" "--vnm-levels" "$mesh" -o "$tmp/x.ply" --vnm-levels 99999999999999999999
[ -e "$tmp/x.ply" ] && fail "an output was written on error"

if [ "$failures" -ne 0 ]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "nmremesh CLI: all checks passed"
