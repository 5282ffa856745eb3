#!/bin/bash
# Byte identity of two nmenc builds: REF NEW OUTDIR, then meshes. Each mesh at defaults and at
# --levels 4 --step 1e-4, both also at --threads 1. Prints one line per run, "DIFF" on a mismatch.
ref=$1 new=$2 out=$3; shift 3
mkdir -p "$out"
status=0
for m in "$@"; do
  b=$(basename "$m")
  i=0
  for opts in "" "--levels 4 --step 1e-4" "--threads 1" "--levels 4 --step 1e-4 --threads 1"; do
    i=$((i+1))
    "$ref" "$m" -o "$out/$b.$i.ref.nmsh" -f $opts >/dev/null 2>&1
    "$new" "$m" -o "$out/$b.$i.new.nmsh" -f $opts >/dev/null 2>&1
    if cmp -s "$out/$b.$i.ref.nmsh" "$out/$b.$i.new.nmsh"; then r=same; else r=DIFF; status=1; fi
    echo "$b [$opts]: $r $(stat -c %s "$out/$b.$i.ref.nmsh") $(stat -c %s "$out/$b.$i.new.nmsh")"
  done
done
exit $status
