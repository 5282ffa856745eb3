#!/bin/bash
# The simplification of two nmparam builds (no smoothing, so only the simplification and
# the map it carries): base mesh, per-vertex base face (patches PLY) and the --json
# statistics (the distortion and stretch figures read every barycentric) must be identical.
#   same_simplification.sh NMPARAM_A NMPARAM_B "nmparam options" MESH...
A=$1 B=$2 opts=$3; shift 3
d=$(mktemp -d /tmp/perf15_same.XXXX)
same=0 all=0
for m in "$@"; do
  for t in A B; do
    x=${!t}
    $x "$m" --smooth-iterations 0 $opts --base-out $d/$t.obj --patches-out $d/$t.ply --json 2>/dev/null |
      python3 -c "import json,sys; d=json.load(sys.stdin); [d.pop(k) for k in list(d) if 'second' in k or 'rss' in k]; print(json.dumps(d, sort_keys=True))" > $d/$t.json
  done
  all=$((all+1))
  if cmp -s $d/A.obj $d/B.obj && cmp -s $d/A.ply $d/B.ply && cmp -s $d/A.json $d/B.json && [ -s $d/A.json ]; then
    same=$((same+1)); echo "$(basename "$m"): same ($(grep -c '^f' $d/A.obj) base faces)"
  else
    echo "$(basename "$m"): DIFFERENT"
  fi
done
echo "$same of $all identical"
rm -rf $d
