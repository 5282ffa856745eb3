#!/bin/bash
# CPU seconds (user+sys, perf stat -r 3) of two nmenc builds in the order A B B A: REF NEW MESH [nmenc options]
ref=$1 new=$2 m=$3; shift 3
run() { local b=$1; shift; perf stat -r 3 -x, -e task-clock "$b" "$m" -o /tmp/perf14_cpu.nmsh -f "$@" 2>&1 >/dev/null | awk -F, '/task-clock/{printf "%.2f", $1/1000}'; }
a1=$(run "$ref" "$@"); b1=$(run "$new" "$@"); b2=$(run "$new" "$@"); a2=$(run "$ref" "$@")
echo "$(basename "$m") [$*]: ref $a1 $a2  new $b1 $b2  (CPU s, mean of 3 each)"
