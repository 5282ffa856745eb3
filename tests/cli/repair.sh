#!/usr/bin/env bash
# Real-file repairs end to end: files that were refused (a bowtie vertex in sphereWithHole.stl,
# inconsistent orientation in OBJ / ASCII STL / binary STL, non-manifold edges in an STL
# assembly, duplicate faces in an OBJ) are repaired with one stderr line per kind, then
# parameterized (nmparam exits 0), encoded (nmenc, counts in --stats) and decoded.
# usage: repair.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
source "$(dirname "$0")/lib/common.sh"
cli_setup nmparam sphereWithHole.stl
nmenc=$build/nmenc
nmdec=$build/nmdec
python3 "$src/tests/cli/lib/repair_cases.py" "$tmp" || { echo "FAIL: generator"; exit 1; }

# run_case NAME FILE [nostats]: nmparam and nmenc (--stats unless nostats: measuring the
# errors is what takes time) on FILE; leaves $tmp/NAME.{param.err,enc.err,json}.
run_case() {
  local name=$1 file=$2 stats=(--stats "$tmp/$1.json")
  [ "${3:-}" = nostats ] && stats=()
  if ! "$tool" "$file" --json >"$tmp/$name.param.json" 2>"$tmp/$name.param.err"; then
    fail "$name: nmparam exited non-zero: $(grep error "$tmp/$name.param.err")"
  fi
  python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["folds"] == 0 and r["unmapped_vertices"] == 0, r' \
    "$tmp/$name.param.json" 2>/dev/null || fail "$name: nmparam reports folds or unmapped vertices"
  if "$nmenc" "$file" -o "$tmp/$name.nmsh" -q 30 "${stats[@]}" 2>"$tmp/$name.enc.err"; then
    "$nmdec" "$tmp/$name.nmsh" -o "$tmp/$name.ply" --quiet || fail "$name: nmdec failed"
  else
    fail "$name: nmenc exited non-zero: $(grep error "$tmp/$name.enc.err")"
  fi
}
# stat_is NAME KEY VALUE: the --stats repairs count KEY is VALUE.
stat_is() {
  python3 -c 'import json,sys; r=json.load(open(sys.argv[1]))["repairs"]; assert r[sys.argv[2]] == int(sys.argv[3]), r' \
    "$tmp/$1.json" "$2" "$3" 2>/dev/null || fail "$1: --stats repairs.$2 is not $3"
}
expect() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]][sys.argv[3]])' "$tmp/expect.json" "$1" "$2"; }

# 1. sphereWithHole.stl (corpus/, from assimp's test models): its boundary touches itself at
#    two vertices; each is split into one vertex per fan.
run_case sphere "$mesh"
grep -q "^nmparam: .*: repaired: split 2 non-manifold vertices into one vertex per fan (2 vertices added)$" \
  "$tmp/sphere.param.err" || fail "sphereWithHole: no split line on nmparam's stderr: $(cat "$tmp/sphere.param.err")"
grep -q "^nmenc: repaired: split 2 non-manifold vertices" "$tmp/sphere.enc.err" ||
  fail "sphereWithHole: no split line on nmenc's stderr"
stat_is sphere split_vertices 2
stat_is sphere added_vertices 2
stat_is sphere flipped_faces 0

# 2. The spider in three formats: the same repair, reported the same way, in each.
flipped=$(expect spider flipped_faces)
for f in spider.obj spider_ascii.stl spider_binary.stl; do
  name=${f%.*}
  run_case "$name" "$tmp/$f" "$([ "$f" = spider.obj ] || echo nostats)"
  for err in "$tmp/$name.param.err" "$tmp/$name.enc.err"; do
    grep -q "repaired: flipped $flipped faces to orient 2 components consistently$" "$err" ||
      fail "$f: no orientation line (want $flipped faces, 2 components): $(cat "$err")"
    [ "$(grep -c 'repaired:' "$err")" -eq 1 ] || fail "$f: other repairs than orientation"
  done
done
stat_is spider flipped_faces "$flipped"
stat_is spider reoriented_components 2

# 3. An STL assembly whose boxes share an edge and a face: cut into manifold sheets.
run_case max_export "$tmp/max_export.stl"
grep -q "repaired: cut [0-9]* non-manifold edges\? into manifold sheets$" "$tmp/max_export.param.err" ||
  fail "max_export: no cut line: $(cat "$tmp/max_export.param.err")"
grep -q "repaired: removed 2 duplicate faces (same vertices as another face; 2 reversed" \
  "$tmp/max_export.param.err" || fail "max_export: the shared face is not reported as a reversed duplicate"
python3 -c 'import json,sys; r=json.load(open(sys.argv[1]))["repairs"]; assert r["cut_edges"] >= 1, r' \
  "$tmp/max_export.json" 2>/dev/null || fail "max_export: --stats cut_edges < 1"

# 4. Duplicate faces (5 repeated, 3 reversed), a face naming one vertex twice, an unused vertex.
run_case duplicates "$tmp/duplicates.obj"
for line in "removed 1 face with repeated vertex indices" \
  "removed 8 duplicate faces (same vertices as another face; 3 reversed: of a two-sided sheet one side is kept)" \
  "removed 1 unreferenced vertex"; do
  grep -qF "repaired: $line" "$tmp/duplicates.param.err" || fail "duplicates: missing '$line'"
done
[ "$(grep -c 'repaired:' "$tmp/duplicates.param.err")" -eq 3 ] || fail "duplicates: unexpected repair lines"
stat_is duplicates duplicate_faces 8
stat_is duplicates reversed_duplicate_faces 3
stat_is duplicates repeated_index_faces 1
stat_is duplicates unreferenced_vertices 1
python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["input_vertices"] == int(sys.argv[2]), r' \
  "$tmp/duplicates.json" "$(expect duplicates vertices)" 2>/dev/null || fail "duplicates: vertex count changed"

# 5. An unrepaired file reports all-zero counts; what cannot become a mesh is still one line.
"$nmenc" "$src/corpus/spot.obj" -o "$tmp/spot.nmsh" -q 10 --stats "$tmp/spot.json" 2>/dev/null || fail "spot: nmenc"
python3 -c 'import json,sys; r=json.load(open(sys.argv[1]))["repairs"]; assert r and not any(r.values()), r' \
  "$tmp/spot.json" 2>/dev/null || fail "spot: non-zero repair counts on a clean file"
printf 'v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n' >"$tmp/flat.obj"
check_error "only zero-area faces" "every face has zero area" "$tmp/flat.obj"

[ "$failures" -eq 0 ] || { echo "$failures failure(s)"; exit 1; }
echo "repair CLI: all checks passed"
