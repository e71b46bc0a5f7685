#!/bin/sh
# The state-graph MILP on the ten generated 10x10 instances with up to two
# poses per task (generator seed 1), one thread, the local-search MIP start
# included: per instance the status, value and the run's time (`time_s`),
# then the median. Usage: results/bench/milp-sg-poses.sh [BINARY]
# (`diagseq bench --method milp-sg --sizes 10x10 --poses 2 --repeat 1`
# measures the same once bench has --poses.)
set -e
bin=${1:-target/release/diagseq}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$bin" generate -n 10 -k 10 -s 1 -c 10 --poses 2 -o "$dir" >/dev/null
for i in 1 2 3 4 5 6 7 8 9 10; do
    "$bin" solve "$dir/diag10x10p2_$i.json" -m milp-sg --json
done | python3 -c '
import json, statistics, sys
dec = json.JSONDecoder()
text, pos, times = sys.stdin.read(), 0, []
while pos < len(text.rstrip()):
    while text[pos].isspace():
        pos += 1
    o, pos = dec.raw_decode(text, pos)
    times.append(o["time_s"] * 1000)
    print("%-16s %-8s %.9f %9.3f ms  columns %d  nodes %d" % (o["instance"], o["status"],
          o["value"], times[-1], o["stats"]["columns"], o["stats"]["nodes"]))
print("median %.3f ms, min %.3f, max %.3f over %d instances"
      % (statistics.median(times), min(times), max(times), len(times)))
'
