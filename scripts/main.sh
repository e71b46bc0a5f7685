#!/usr/bin/env bash
# The README's main command: builds diagseq, then reproduces the paper's
# Table 1 on our seeded instances and prints it.
#
#   scripts/main.sh                # MILP limit 30 s per instance (about 2 min of runs on 2 cores)
#   scripts/main.sh --paper-limit  # the paper's 600 s MILP limit (about 30 min on 2 cores)
#
# Results go to results/table1-run/ (runs.csv, table1.md); an interrupted
# run resumes where it stopped.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
limit=30
out=results/table1-run
for a in "$@"; do
  case "$a" in
    --paper-limit) limit=600; out=results/table1-paper-run ;;
    *) echo "main.sh: unknown option $a (only --paper-limit)" >&2; exit 2 ;;
  esac
done
cargo build --release --quiet
./target/release/diagseq experiment experiments/table1.toml --out "$out" --jobs 2 --milp-time-limit "$limit"
./target/release/diagseq report "$out/runs.csv" --table table1 --format md | tee "$out/table1.md"
