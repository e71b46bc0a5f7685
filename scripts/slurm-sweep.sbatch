#!/usr/bin/env bash
# A Slurm job array that runs an experiment config in N shards, one per
# array task, single-threaded each; join them afterwards with merge.
#
#   sbatch --array=1-16 scripts/slurm-sweep.sbatch experiments/sweep.toml results/sweep-shards
#   # when all tasks are done:
#   target/release/diagseq merge results/sweep-shards/*/runs.csv --out results/sweep/runs.csv
#
# Build once on the login node first (cargo build --release). A shard that
# is rerun (after a time-out or a preemption) resumes where it stopped.
#SBATCH --job-name=diagseq
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
#SBATCH --time=02:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
config=${1:?usage: sbatch --array=1-N slurm-sweep.sbatch CONFIG OUTDIR}
outdir=${2:?usage: sbatch --array=1-N slurm-sweep.sbatch CONFIG OUTDIR}
n=${SLURM_ARRAY_TASK_COUNT:?run as a job array (sbatch --array=1-N)}
i=${SLURM_ARRAY_TASK_ID:?run as a job array}
# Array ids may start at 0 or 1: shards are numbered 1..N.
min=${SLURM_ARRAY_TASK_MIN:-1}
shard=$((i - min + 1))
cd "${SLURM_SUBMIT_DIR:-.}"
exec target/release/diagseq experiment "$config" --out "$outdir/shard$shard" --jobs 1 --shard "$shard/$n"
