#!/usr/bin/env bash
# Dumps, for the uncertain heuristics, every generated instance's value,
# status and tree (`solve --json`, timing fields dropped), 10 instances at
# 12x16, 16x20 and 25x40 (`generate -s 1 -c 10 --uncertain 0.2`), one line
# per (instance, method). Two binaries' dumps must be byte-identical when a
# change is meant to be a pure speed-up.
# Usage: scripts/uncertain-same-trees.sh BIN [DIR] > dump.txt
set -euo pipefail
BIN=${1:?usage: $0 BIN [DIR]}
DIR=${2:-$(mktemp -d)}
for size in 12x16 16x20 25x40; do
  n=${size%x*}; k=${size#*x}
  "$BIN" generate -n "$n" -k "$k" -s 1 -c 10 --uncertain 0.2 -o "$DIR/$size" >/dev/null
  for i in $(seq 1 10); do
    f="$DIR/$size/diag${size}_$i.json"
    for m in epc ls ls-dup ls-regen fixed-stop fixed-full; do
      "$BIN" solve -m "$m" --json -q "$f" | python3 -c '
import json, sys
d = json.load(sys.stdin)
moves = d.get("stats", {}).get("moves")
print(sys.argv[1], sys.argv[2], repr(d["value"]), d["status"], moves,
      json.dumps(d.get("tree"), sort_keys=True), d.get("sequence"))' "$size/$i" "$m"
    done
  done
done
