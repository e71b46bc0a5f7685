#!/usr/bin/env bash
# Regenerates paper/README.md from paper/README.template.md and results/:
# every {{name}} line of the template is replaced by the file it names
# (tables rendered by `diagseq report` from the committed runs.csv files,
# the benchmark outputs), so the write-up's numbers are the results'.
#
#   scripts/paper.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=${CARGO_TARGET_DIR:-target}/release/diagseq
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
table() { "$bin" report "$1" --table "$2" --format md; }
table results/table1-600s/runs.csv table1 > "$tmp/table1"
table results/table1-30s/runs.csv table1 > "$tmp/table1-30s"
table results/sweep/runs.csv sweep > "$tmp/sweep"
table results/milp10-ls/runs.csv table1 > "$tmp/milp10-ls"
table results/heuristics/runs.csv sweep > "$tmp/heuristics"
cp results/heuristics/bound-gaps.md "$tmp/heuristics-bound"
{ echo '```'; sed -n '/^medians/,$p' results/multifault/summary.txt; echo '```'; } > "$tmp/multifault"
{ echo '```'; sed -n '/^medians/,$p' results/poses/summary.txt; echo '```'; } > "$tmp/poses"
cp results/bench/exact.txt "$tmp/bench-exact"
cp results/bench/ls.txt "$tmp/bench-ls"
cp results/uncertain/bench.txt "$tmp/uncertain-bench"
cp results/uncertain/tradeoff.md "$tmp/uncertain-tradeoff"
out=paper/README.md
: > "$out.tmp"
while IFS= read -r line; do
  if [[ $line =~ ^\{\{([a-z0-9-]+)\}\}$ ]]; then
    f="$tmp/${BASH_REMATCH[1]}"
    [[ -f $f ]] || { echo "paper.sh: the template names {{${BASH_REMATCH[1]}}}, which is not generated" >&2; exit 1; }
    cat "$f" >> "$out.tmp"
  else
    printf '%s\n' "$line" >> "$out.tmp"
  fi
done < paper/README.template.md
mv "$out.tmp" "$out"
echo "wrote $out" >&2
