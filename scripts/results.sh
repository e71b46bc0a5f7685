#!/usr/bin/env bash
# Runs an experiment config into a results directory and renders it:
# runs.csv, table1.md and sweep.md (diagseq report), plots/ (diagseq plot)
# and SETUP.md (commit, CPU, HiGHS version, the exact command).
#
#   scripts/results.sh experiments/table1.toml results/table1-600s --jobs 2
#   scripts/results.sh experiments/sweep.toml results/sweep --jobs 2
#
# Extra arguments go to `diagseq experiment`. Rerunning resumes an
# interrupted experiment and re-renders everything.
#
#   scripts/results.sh --render results/sweep [more folders...]
#
# only re-renders the tables and plots of folders from their committed
# runs.csv (nothing is run; SETUP.md is kept). The binary is
# ${CARGO_TARGET_DIR:-target}/release/diagseq, built first.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${CARGO_TARGET_DIR:-target}/release/diagseq
render() {
  local out=$1 tmp
  tmp=$(mktemp -d)
  "$bin" report "$out/runs.csv" --table table1 --format md > "$tmp/table1.md"
  "$bin" report "$out/runs.csv" --table sweep --format md > "$tmp/sweep.md"
  mv "$tmp/table1.md" "$tmp/sweep.md" "$out/"
  rmdir "$tmp"
  rm -rf "$out/plots"
  "$bin" plot "$out/runs.csv" --out "$out/plots" 2> /dev/null
}
if [[ ${1:-} == --render ]]; then
  shift
  [[ $# -gt 0 ]] || { echo "usage: results.sh --render OUTDIR..." >&2; exit 2; }
  cargo build --release --quiet
  for out in "$@"; do
    render "$out"
    echo "rendered $out/{table1.md,sweep.md,plots/}" >&2
  done
  exit 0
fi
config=${1:?usage: results.sh CONFIG OUTDIR [experiment options]}
out=${2:?usage: results.sh CONFIG OUTDIR [experiment options]}
shift 2
bash scripts/setup.sh
cargo build --release --quiet
start=$(date -u +%FT%TZ)
"$bin" experiment "$config" --out "$out" "$@"
render "$out"
highs=$(grep -A1 '^name = "highs-sys"' Cargo.lock | sed -n 's/version = "\(.*\)"/\1/p')
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')
cat > "$out/SETUP.md" <<SETUP
# $(basename "$out")

- config: \`$config\`
- command: \`scripts/results.sh $config $out $*\`
  (that is \`diagseq experiment $config --out $out $*\`, then \`diagseq report\` and \`diagseq plot\`)
- commit: $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- crates Cargo.lock || echo ' (with uncommitted changes)')
- started: $start, finished: $(date -u +%FT%TZ)
- machine: $(nproc) cores, ${cpu:-unknown CPU}, $(awk '/MemTotal/ {printf "%.0f GiB", $2/1048576}' /proc/meminfo)
- HiGHS: highs-sys $highs (HiGHS built from source by the crate), one thread per run
- files: runs.csv (one row per run), table1.md and sweep.md (\`diagseq report\`), plots/ (\`diagseq plot\`)
SETUP
echo "wrote $out/{runs.csv,table1.md,sweep.md,plots/,SETUP.md}" >&2
