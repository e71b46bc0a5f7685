#!/usr/bin/env bash
# The same sharding with GNU parallel, on one machine or over ssh hosts
# (-S host1,host2 with the repository at the same path on each):
#
#   scripts/parallel-sweep.sh experiments/sweep.toml results/sweep-shards 8
#
# runs 8 shards, at most one per core, then merges them into
# OUTDIR/runs.csv. Rerunning it resumes every unfinished shard.
set -euo pipefail
config=${1:?usage: parallel-sweep.sh CONFIG OUTDIR SHARDS [parallel options]}
outdir=${2:?usage: parallel-sweep.sh CONFIG OUTDIR SHARDS [parallel options]}
shards=${3:?usage: parallel-sweep.sh CONFIG OUTDIR SHARDS [parallel options]}
shift 3
command -v parallel >/dev/null || { echo "parallel-sweep.sh: GNU parallel is missing (apt-get install parallel)" >&2; exit 1; }
cd "$(dirname "$0")/.."
cargo build --release --quiet
seq 1 "$shards" | parallel --halt now,fail=1 "$@" \
  target/release/diagseq experiment "$config" --out "$outdir/shard{}" --jobs 1 --shard "{}/$shards"
target/release/diagseq merge "$outdir"/shard*/runs.csv --out "$outdir/runs.csv"
