#!/bin/bash
# The mended incumbent (issue #15): the ten seed-1 100x200 instances solved by exact
# for 60 s with two binaries side by side, one per core (same conditions for both),
# then the values, bounds and gaps compared (exact-mended.py).
#   results/bench/exact-mended.sh BASE_BINARY NEW_BINARY [DIR]
# DIR (default /tmp/exact-mended) gets the instances and the JSON results.
set -euo pipefail
base=${1:?usage: exact-mended.sh BASE_BINARY NEW_BINARY [DIR]}
new=${2:?usage: exact-mended.sh BASE_BINARY NEW_BINARY [DIR]}
dir=${3:-/tmp/exact-mended}
mkdir -p "$dir"
"$new" generate -n 100 -k 200 -s 1 -c 10 -o "$dir" > /dev/null
for i in $(seq 1 10); do
  "$base" solve "$dir/diag100x200_$i.json" -m exact -t 60 --json > "$dir/base_$i.json" &
  "$new" solve "$dir/diag100x200_$i.json" -m exact -t 60 --json > "$dir/new_$i.json" &
  wait
done
python3 "$(dirname "$0")/exact-mended.py" "$dir"
