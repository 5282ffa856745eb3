#!/usr/bin/env bash
# nmdist CLI: JSON keys and values, table output, determinism, one-line errors.
# usage: nmdist.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
source "$(dirname "$0")/lib/common.sh"
cli_setup nmdist fandisk.obj

# 1. A mesh against itself: JSON with every documented key, zero distances, psnr null.
if "$tool" "$mesh" "$mesh" --json --samples 100000 >"$tmp/self.json" 2>"$tmp/self.err"; then
  [ "$(wc -l <"$tmp/self.json")" -eq 1 ] || fail "--json printed more than one line"
  python3 - "$tmp/self.json" <<'PY' || fail "self JSON check"
import json, sys
r = json.load(open(sys.argv[1]))
for k in ("rms", "mean", "hausdorff", "psnr", "a_to_b", "b_to_a", "diagonal", "samples", "seconds"):
    assert k in r, "missing key " + k
for d in ("a_to_b", "b_to_a"):
    for k in ("max", "mean", "rms", "max_abs", "mean_abs", "rms_abs", "samples", "vertices", "seconds"):
        assert k in r[d], "missing %s.%s" % (d, k)
    assert 99000 < r[d]["samples"] < 101000, r[d]["samples"]
    assert r[d]["vertices"] > 0
assert r["rms"] == 0 and r["mean"] == 0 and r["hausdorff"] == 0, r
assert r["psnr"] is None, "psnr of identical meshes must be null (infinite)"
assert r["diagonal"] > 0 and r["samples"] == 100000
PY
else
  fail "self distance exited non-zero: $(cat "$tmp/self.err")"
fi

# 2. A copy shifted by 0.1% of the diagonal along x: non-zero, finite PSNR, repeatable.
diag=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["diagonal"])' "$tmp/self.json")
shift=$(python3 -c "print($diag * 0.001)")
awk -v s="$shift" '$1 == "v" { printf "v %.17g %s %s\n", $2 + s, $3, $4; next } { print }' "$mesh" >"$tmp/shifted.obj"
"$tool" "$mesh" "$tmp/shifted.obj" --json --samples 50000 >"$tmp/s1.json" 2>/dev/null || fail "shifted run failed"
"$tool" "$mesh" "$tmp/shifted.obj" --json --samples 50000 --threads 1 >"$tmp/s2.json" 2>/dev/null || fail "shifted run 2 failed"
python3 - "$tmp/s1.json" "$tmp/s2.json" <<'PY' || fail "shifted JSON check"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for r in (a, b):
    r.pop("seconds"); r["a_to_b"].pop("seconds"); r["b_to_a"].pop("seconds")
assert a == b, "two runs (2 threads, 1 thread) differ"
assert 0 < a["rms"] <= a["hausdorff"] <= 0.001 * (1 + 1e-9), a
assert abs(a["hausdorff"] - 0.001) < 1e-6, a["hausdorff"]  # the side faces facing -x move by exactly the shift
assert a["psnr"] > 60, a["psnr"]
PY

# 3. The human table.
out=$("$tool" "$mesh" "$tmp/shifted.obj" --samples 20000 2>/dev/null) || fail "table run failed"
echo "$out" | grep -q '^symmetric' || fail "table has no symmetric row"
echo "$out" | grep -q '^PSNR [0-9.]* dB' || fail "table has no PSNR line"

# 4. Errors: one line on stderr starting with "nmdist: error:", exit 1, nothing on stdout.
check_error "missing file" "no_such_mesh.ply" "$mesh" "$tmp/no_such_mesh.ply"
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n' >"$tmp/broken.ply"
check_error "broken file" "broken.ply" "$tmp/broken.ply" "$mesh"
check_error "one argument" "two meshes" "$mesh"
check_error "unknown option" "--frobnicate" "$mesh" "$mesh" --frobnicate
check_error "bad sample count" "--samples" "$mesh" "$mesh" --samples 0
check_error "missing option value" "--seed" "$mesh" "$mesh" --seed

# 5. --help: stdout, exit 0, lists every option.
help=$("$tool" --help) || fail "--help exit non-zero"
for opt in --samples --seed --threads --json --no-validate -v --quiet --help; do
  echo "$help" | grep -qF -- "$opt" || fail "--help does not list $opt"
done

# 6. Any triangle soup is measured (issue 12): Draco's quantized output has degenerate
# and duplicate faces; the corpus/bad files are non-manifold, duplicated, flipped.
command -v draco_encoder >/dev/null && command -v draco_decoder >/dev/null ||
  fail "draco_encoder/draco_decoder not installed (package draco, scripts/setup.sh)"
for m in spot.obj fandisk.obj; do
  for qp in 6 7 8; do
    draco_encoder -i "$src/corpus/$m" -o "$tmp/d.drc" -qp $qp -cl 7 >/dev/null 2>&1 &&
      draco_decoder -i "$tmp/d.drc" -o "$tmp/d$qp.obj" >/dev/null 2>&1 || { fail "draco round trip of $m at qp $qp"; continue; }
    "$tool" "$src/corpus/$m" "$tmp/d$qp.obj" --json --samples 20000 >"$tmp/d.json" 2>"$tmp/d.err" ||
      { fail "Draco qp $qp output of $m not measured: $(cat "$tmp/d.err")"; continue; }
    python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); assert 0 < r["rms"] <= r["hausdorff"] < 0.2, r' "$tmp/d.json" ||
      fail "Draco qp $qp of $m: implausible distances"
  done
done
for bad in non_manifold_edge.obj duplicate_face.obj flipped_face.obj non_manifold_vertex.off; do
  "$tool" "$src/corpus/bad/$bad" "$src/corpus/bad/$bad" --json --samples 5000 >"$tmp/b.json" 2>"$tmp/b.err" ||
    fail "$bad against itself not measured: $(cat "$tmp/b.err")"
done
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 2 2\nf 1 2 3\nf 1 1 2\nf 1 2 4\nf 1 2 4\n' >"$tmp/soup.obj"
"$tool" "$tmp/soup.obj" "$mesh" --json --samples 5000 >/dev/null 2>"$tmp/s.err" ||
  fail "a soup with a repeated-corner face not measured: $(cat "$tmp/s.err")"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\n' >"$tmp/points.obj"
check_error "no triangles" "no triangles" "$tmp/points.obj" "$mesh"
check_error "NaN coordinate" "non-finite" "$src/corpus/bad/nan.obj" "$mesh"
check_error "empty file" "empty" "$src/corpus/bad/empty.ply" "$mesh"

if [ $failures -ne 0 ]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "nmdist CLI: all checks passed"
