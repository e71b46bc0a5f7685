#!/usr/bin/env bash
# Measures how `solve` keeps its time and memory limits, for the README's
# "Limits, Ctrl-C and progress" section; writes results/bench/limits.txt.
# Whole-process wall times (/usr/bin/time's %e), one run after another;
# needs GNU time and python3 besides the binary.
#
#   results/bench/limits.sh [DIAGSEQ]     (default: target/release/diagseq)
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${1:-${CARGO_TARGET_DIR:-target}/release/diagseq}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
out=results/bench/limits.txt
gen() { "$bin" generate -n "$1" -k "$2" -s 1 -o "$tmp" "${@:3}" > /dev/null; }
# wall time, status, value and bound of one solve
run() {
  local f=$1; shift
  /usr/bin/time -f %e -o "$tmp/wall" "$bin" solve "$f" -q --json "$@" > "$tmp/out.json"
  python3 -c "import json,sys; r=json.load(open('$tmp/out.json')); h=r.get('hypotheses'); print((f'{h} hypotheses  ' if h else '')+f\"wall {open('$tmp/wall').read().strip()} s  solve {r['time_s']:.3f} s  status {r['status']}  value {r['value']:.4f}  bound {r.get('lower_bound') if r.get('lower_bound') is None else round(r['lower_bound'],4)}\")"
}
{
echo "# results/bench/limits.sh at $(git rev-parse --short HEAD), $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores"
gen 60 4096
echo "## ls, 60x4096 (seed 1), -t 5, three runs"
for i in 1 2 3; do run "$tmp/diag60x4096_1.json" -m ls -t 5; done
gen 15 30
echo "## scenario MILP, 15x30 (seed 1), -t 3, eight runs"
for i in 1 2 3 4 5 6 7 8; do run "$tmp/diag15x30_1.json" -m milp -t 3; done
gen 60 2000
echo "## 60x2000 (seed 1), -t 2"
for m in exact ls best milp; do echo "-m $m"; run "$tmp/diag60x2000_1.json" -m $m -t 2; done
gen 60 20000
echo "## best, 60x20000 (seed 1), -t 2 and -t 0.5"
run "$tmp/diag60x20000_1.json" -m best -t 2
run "$tmp/diag60x20000_1.json" -m best -t 0.5
gen 30 61 --max-faults 3
echo "## ls, 30x61 (seed 1) with --max-faults 3 (37,881 hypotheses), -t 2, three runs"
for i in 1 2 3; do run "$tmp/diag30x61_1.json" -m ls -t 2; done
"$bin" generate -n 40 -k 80 -s 9 --fail-density 0.1 -o "$tmp" > /dev/null
echo "## exact, sparse 40x80 (seed 9, density 0.1), --memory-limit 64 -t 60: evicting, then --no-evict"
run "$tmp/diag40x80_1.json" -m exact --memory-limit 64 -t 60
run "$tmp/diag40x80_1.json" -m exact --memory-limit 64 -t 60 --no-evict
echo "## Ctrl-C: scenario MILP, 15x30 (seed 1), no limit, SIGINT at 0.5-6 s after the start; seconds from SIGINT to exit, exit code"
for at in 0.5 1 1.5 2 2.5 3 4 5 6; do
  "$bin" solve "$tmp/diag15x30_1.json" -m milp -q --json > "$tmp/int.json" 2> /dev/null &
  pid=$!
  sleep "$at"
  t0=$(date +%s.%N); kill -INT "$pid"; rc=0; wait "$pid" || rc=$?; t1=$(date +%s.%N)
  python3 -c "import json; r=json.load(open('$tmp/int.json')); print(f'at $at s: {$t1-$t0:.2f} s, exit $rc, status {r[\"status\"]}, highs_left_behind {r[\"stats\"].get(\"highs_left_behind\")}')"
done
} | tee "$out"
