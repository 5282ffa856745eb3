#!/bin/bash
# nmparam (the parameterization alone) of two builds on one mesh, in the order A B B A:
# perf stat -r R means of wall and CPU (task-clock), and the --json simplify / smooth
# seconds of the last run.
#   param_times.sh MESH R "nmparam options" NMPARAM_A NMPARAM_B
m=$1 r=$2 opts=$3 A=$4 B=$5
out=/tmp/perf15_ptime.$$
run() {
  perf stat -r "$r" -e task-clock "$1" "$m" --json $opts 2> $out.err > $out.json
  local cpu wall
  cpu=$(awk '/task-clock/{gsub(",","",$1); printf "%.2f", $1/1000}' $out.err)
  wall=$(awk '/seconds time elapsed/{print $1}' $out.err)
  echo "$(basename "$m") [$opts] $1: cpu $cpu wall $wall $(python3 -c "import json; d=json.loads(open('$out.json').read().strip().split(chr(10))[-1]); print('simplify %.3f smooth %.3f index %.3f base %d' % (d['simplify_seconds'], d['smooth_seconds'], d['index_seconds'], d['base_vertices']))")"
}
run "$A"; run "$B"; run "$B"; run "$A"
rm -f $out.*
