#!/bin/bash
# Wall and CPU (task-clock = user+sys), means of perf stat -r R, and the first
# parameterization's seconds (--stats param_seconds, last run) of two nmenc builds on one
# mesh, in the order A B B A:
#   time_builds.sh MESH R "nmenc options" NMENC_A NMENC_B
m=$1 r=$2 opts=$3 A=$4 B=$5
out=/tmp/perf15_time.$$
run() {
  perf stat -r "$r" -e task-clock "$1" "$m" -o $out.nmsh -f --stats $out.json $opts 2> $out.err >/dev/null
  local cpu wall p
  cpu=$(awk '/task-clock/{gsub(",","",$1); printf "%.2f", $1/1000}' $out.err)
  wall=$(awk '/seconds time elapsed/{print $1}' $out.err)
  p=$(python3 -c "import json; print('%.2f' % json.load(open('$out.json'))['param_seconds'])")
  echo "$(basename "$m") [$opts] $1: cpu $cpu wall $wall param $p bytes $(stat -c %s $out.nmsh)"
}
run "$A"; run "$B"; run "$B"; run "$A"
rm -f $out.*
