#!/usr/bin/env bash
# Uncertain outcomes (SPEC 7.5): median exact times and the heuristics' gap
# to the optimum on generated instances (20 % don't-care entries, c = 100 s),
# 10 instances per size. Usage: scripts/uncertain-bench.sh [BIN] [DIR]
set -euo pipefail
BIN=${1:-target/release/diagseq}
DIR=${2:-$(mktemp -d)}
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
for size in 8x10 12x16 16x20; do
  n=${size%x*}; k=${size#*x}
  "$BIN" generate -n "$n" -k "$k" -s 1 -c 10 --uncertain 0.2 -o "$DIR/$size" >/dev/null
  : > "$DIR/$size.tsv"
  for f in "$DIR/$size"/*.json; do
    ex=$("$BIN" solve -m exact -t 120 --json -q "$f")
    for m in epc ls fixed-stop fixed-full; do
      h=$("$BIN" solve -m "$m" --json -q "$f")
      python3 -c 'import json,sys; e=json.loads(sys.argv[1]); h=json.loads(sys.argv[2]); print(sys.argv[3], e["status"], e["time_s"], h["time_s"], (h["value"]-e["value"])/e["value"])' "$ex" "$h" "$m" >> "$DIR/$size.tsv"
    done
  done
  echo "$size exact median time_s: $(awk '$1=="epc" {print $3}' "$DIR/$size.tsv" | median) (statuses: $(awk '$1=="epc" {print $2}' "$DIR/$size.tsv" | sort | uniq -c | tr -s ' ' | tr '\n' ' '))"
  for m in epc ls fixed-stop fixed-full; do
    echo "$size $m median gap: $(awk -v m=$m '$1==m {print $5}' "$DIR/$size.tsv" | median), median time_s: $(awk -v m=$m '$1==m {print $4}' "$DIR/$size.tsv" | median)"
  done
done
"$BIN" generate -n 25 -k 40 -s 1 -c 10 --uncertain 0.2 -o "$DIR/25x40" >/dev/null
for f in "$DIR/25x40"/*.json; do "$BIN" solve -m ls --json -q "$f" | python3 -c 'import json,sys; print(json.load(sys.stdin)["time_s"])'; done > "$DIR/25x40.txt"
echo "25x40 epc+ls median time_s: $(median < "$DIR/25x40.txt")"
