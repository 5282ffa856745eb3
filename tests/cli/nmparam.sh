#!/usr/bin/env bash
# nmparam CLI: JSON keys and invariants, base/patch outputs, determinism, one-line errors.
# usage: nmparam.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
source "$(dirname "$0")/lib/common.sh"
cli_setup nmparam fertility.off

# 1. JSON: one object with the documented keys; no folds, all mapped, topology kept.
if "$tool" "$mesh" --json --base-out "$tmp/base.obj" --patches-out "$tmp/patches.ply" >"$tmp/a.json" 2>"$tmp/a.err"; then
  [ "$(wc -l <"$tmp/a.json")" -eq 1 ] || fail "--json printed more than one line"
  python3 - "$tmp/a.json" <<'PY' || fail "JSON check"
import json, sys
r = json.load(open(sys.argv[1]))
for k in ("folds", "unmapped_vertices", "base_vertices", "base_faces", "seconds", "distortion_median",
          "distortion_max", "distortion_median_before", "euler_input", "euler_base", "peak_rss_mb",
          "stretch_l2", "stretch_l2_before", "stretch_linf_p99", "stretch_linf_max", "area_median", "area_p99",
          "area_max", "area_over4", "fold_retries", "kept_for_folds"):
    assert k in r, "missing key " + k
assert r["folds"] == 0 and r["unmapped_vertices"] == 0, r
assert r["euler_input"] == r["euler_base"] == -6, r  # fertility has genus 4
assert 4 <= r["base_vertices"] < r["vertices"], r
assert r["base_faces"] == 2 * r["base_vertices"] + 12, r  # closed genus 4: F = 2V - 2chi
assert 1 <= r["distortion_median"] <= r["distortion_median_before"], r
assert 0.999 <= r["stretch_l2"] <= r["stretch_l2_before"], r  # Sander L2 in face units is >= 1
assert r["area_median"] > 0 and r["area_p99"] >= r["area_median"] and r["area_max"] >= r["area_p99"], r
assert 0 <= r["area_over4"] <= 1, r
PY
else
  fail "fertility run exited non-zero: $(cat "$tmp/a.err")"
fi

# 2. The base mesh file has base_vertices vertices; the patch PLY has the input's vertices
#    with colours.
if [ -f "$tmp/base.obj" ]; then
  nv=$(grep -c '^v ' "$tmp/base.obj")
  bv=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["base_vertices"])' "$tmp/a.json")
  [ "$nv" -eq "$bv" ] || fail "base.obj has $nv vertices, JSON says $bv"
else
  fail "--base-out wrote nothing"
fi
if [ -f "$tmp/patches.ply" ]; then
  head -c 400 "$tmp/patches.ply" | grep -q 'element vertex 4494' || fail "patch PLY vertex count"
  head -c 400 "$tmp/patches.ply" | grep -q 'property uchar red' || fail "patch PLY has no colours"
else
  fail "--patches-out wrote nothing"
fi

# 3. Deterministic: a second run, on one thread, gives the same map (all but the timings).
"$tool" "$mesh" --json --threads 1 >"$tmp/b.json" 2>/dev/null || fail "second run failed"
python3 - "$tmp/a.json" "$tmp/b.json" <<'PY' || fail "two runs differ"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for r in (a, b):
    for k in list(r):
        if k.endswith("seconds") or k == "peak_rss_mb":
            r.pop(k)
assert a == b, (a, b)
PY
"$tool" "$mesh" --threads -1 2>/dev/null && fail "--threads -1 accepted"

# 3b. The stretch relaxation (off by default) lowers the L2 stretch on the same base.
if "$tool" "$mesh" --json --stretch-rounds 4 >"$tmp/s4.json" 2>/dev/null &&
  "$tool" "$mesh" --json --stretch-rounds 0 >"$tmp/s0.json" 2>/dev/null; then
  python3 - "$tmp/s4.json" "$tmp/s0.json" <<'PY' || fail "--stretch-rounds comparison"
import json, sys
a, b = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert a["base_vertices"] == b["base_vertices"], (a["base_vertices"], b["base_vertices"])
assert a["stretch_l2"] < b["stretch_l2"], (a["stretch_l2"], b["stretch_l2"])
PY
else
  fail "--stretch-rounds run failed"
fi

# 4. --base-size is honoured.
"$tool" "$mesh" --json --base-size 300 >"$tmp/c.json" 2>/dev/null || fail "--base-size run failed"
python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["base_vertices"] == 300, r' "$tmp/c.json" ||
  fail "--base-size 300 not honoured"

# 5. Help on stdout, exit 0, lists every option.
help=$("$tool" --help) || fail "--help exit status"
for opt in --json --base-out --patches-out --base-size --smooth-iterations --stretch-rounds --max-area-ratio \
  --feature-angle -v --quiet; do
  echo "$help" | grep -q -- "$opt" || fail "--help does not list $opt"
done

# 6. Errors: one line on stderr starting with "nmparam: error:", exit 1, nothing on stdout.
check_error "missing file" "" "$tmp/nope.obj"
check_error "no input" ""
check_error "unknown option" "" "$mesh" --frobnicate
check_error "bad base size" "" "$mesh" --base-size -3
check_error "base size 1e10" "--base-size" "$mesh" --base-size 1e10
check_error "feature angle 200" "--feature-angle" "$mesh" --feature-angle 200
check_error "smooth iterations banana" "--smooth-iterations" "$mesh" --smooth-iterations banana
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 2 5\n' >"$tmp/bad.obj"
check_error "out-of-range index" "" "$tmp/bad.obj"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 1 1 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n' >"$tmp/nonmanifold.obj"
# A non-manifold edge is repaired, not refused (tests/cli/repair.sh covers the repairs).
"$tool" "$tmp/nonmanifold.obj" >/dev/null 2>"$tmp/nm.err" || fail "non-manifold edge: exit $?, want 0 (repaired)"
grep -q "repaired: cut 1 non-manifold edge into manifold sheets" "$tmp/nm.err" || fail "non-manifold edge: no repair line"

if [ "$failures" -ne 0 ]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "nmparam CLI: all checks passed"
