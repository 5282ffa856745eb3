#!/bin/bash
# CPU seconds (task-clock = user+sys, perf stat -r 3) of several nmenc builds on one mesh,
# in the order B1 B2 ... Bn Bn ... B2 B1 (each build twice, symmetric in time):
#   cpu_chain.sh MESH "nmenc options" BUILD1 BUILD2 ...
m=$1 opts=$2; shift 2
run() { perf stat -r 3 -x, -e task-clock "$1" "$m" -o /tmp/perf14_chain.nmsh -f $opts 2>&1 >/dev/null | awk -F, '/task-clock/{printf "%.2f", $1/1000}'; }
declare -A first second
for b in "$@"; do first[$b]=$(run "$b"); done
for ((i=$#; i>=1; i--)); do b=${!i}; second[$b]=$(run "$b"); done
for b in "$@"; do echo "$(basename "$m") [$opts] $b: ${first[$b]} ${second[$b]}"; done
