#!/bin/bash
# The rate controller's cost and results on the corpus, for one nmenc build:
#   bench/rate-control-compare.sh BINDIR OUTDIR [DECODER_DIR] > OUTDIR.txt
# One line per mesh and goal (-q 60, --target-psnr 70): mesh goal wall W cpu C rssKB M bytes
# PSNR trials. CPU is user+sys (/usr/bin/time); PSNR is nmdist's (200k samples) on the decoded
# file. Run it for two builds and compare CPU: wall time on a shared machine is not comparable.
set -u
B=$1; O=$2; D=${3:-$1}; mkdir -p "$O"
for m in /work/shared/corpus/robustness/{cow,bones,elephant-with-holes,rotor_small}.off \
         /work/shared/corpus/robustness/sphereWithHole.stl /work/shared/corpus/*.{obj,ply,off}; do
  n=$(basename "${m%.*}")
  for g in q60 p70; do
    if [ $g = q60 ]; then a="-q 60"; else a="--target-psnr 70"; fi
    /usr/bin/time -o "$O/$n.$g.time" -f "%e %U %S %M" nice "$B/nmenc" "$m" -o "$O/$n.$g.nmsh" -f $a -v 2>"$O/$n.$g.log"
    s=$(awk '{printf "wall %s cpu %.2f rssKB %s", $1, $2+$3, $4}' "$O/$n.$g.time")
    if [ -f "$O/$n.$g.nmsh" ]; then
      nice "$D/nmdec" "$O/$n.$g.nmsh" -o "$O/$n.$g.ply" -f --quiet
      p=$(nice "$D/nmdist" "$m" "$O/$n.$g.ply" --samples 200000 --json --quiet | grep -o '"psnr": [0-9.]*' | cut -d' ' -f2)
      rm -f "$O/$n.$g.ply"
      echo "$n $g $s $(stat -c %s "$O/$n.$g.nmsh") $p $(grep -c 'rate: trial' "$O/$n.$g.log")"
    else echo "$n $g FAIL"; fi
  done
done
