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
set -euo pipefail
config=${1:?usage: results.sh CONFIG OUTDIR [experiment options]}
out=${2:?usage: results.sh CONFIG OUTDIR [experiment options]}
shift 2
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo build --release --quiet
bin=target/release/diagseq
start=$(date -u +%FT%TZ)
"$bin" experiment "$config" --out "$out" "$@"
render() {
  "$bin" report "$out/runs.csv" --table table1 --format md > "$out/table1.md"
  "$bin" report "$out/runs.csv" --table sweep --format md > "$out/sweep.md"
  "$bin" plot "$out/runs.csv" --out "$out/plots" 2> /dev/null
}
render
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
