#!/usr/bin/env bash
# paper/milp.md's 20 s table: the scenario and state-graph MILPs (local-search
# MIP start, the default) and the exact optimum on the seed-1 5x5 instances
# and the first two 10x10 ones; writes results/milp-models/quick-20s.md.
#   results/milp-models/quick-20s.sh [DIAGSEQ]   (default target/release/diagseq; needs python3)
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${1:-${CARGO_TARGET_DIR:-target}/release/diagseq}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" generate -n 5 -k 5 -s 1 -c 5 -o "$tmp" > /dev/null
"$bin" generate -n 10 -k 10 -s 1 -c 2 -o "$tmp" > /dev/null
j() { "$bin" solve "$1" -q --json "${@:2}"; }
{
echo "<!-- results/milp-models/quick-20s.sh at $(git rev-parse --short HEAD), $(date -u '+%Y-%m-%d %H:%M UTC') -->"
echo "| instance | scenario: value | bound | status | time (s) | state graph: value | time (s) | exact optimum |"
echo "|---|---|---|---|---|---|---|---|"
for f in "$tmp"/diag5x5_{1..5}.json "$tmp"/diag10x10_{1,2}.json; do
  j "$f" -m milp -t 20 > "$tmp/s.json"
  j "$f" -m milp-sg -t 20 > "$tmp/g.json"
  j "$f" -m exact > "$tmp/e.json"
  python3 - "$f" "$tmp" <<'PY'
import json, os, sys
f, tmp = sys.argv[1], sys.argv[2]
s, g, e = (json.load(open(os.path.join(tmp, n))) for n in ("s.json", "g.json", "e.json"))
name = os.path.basename(f)[:-5]
print(f"| {name} | {s['value']:.5f} | {s['lower_bound']:.5f} | {s['status']} | {s['time_s']:.3f} "
      f"| {g['value']:.5f} | {g['time_s']:.3f} | {e['value']:.5f} |")
PY
done
} > results/milp-models/quick-20s.md
cat results/milp-models/quick-20s.md
