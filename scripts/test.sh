#!/usr/bin/env bash
# The README's test command: installs the build prerequisites if missing,
# then runs every test of the workspace (release profile: the same build as
# the main command, so HiGHS is compiled once).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# The property tests draw the same cases on every run (proptest's seed fixed
# here), so that a run is repeatable; PROPTEST_RNG_SEED=<u64> draws others.
export PROPTEST_RNG_SEED="${PROPTEST_RNG_SEED:-1}"
cargo test --release --workspace "$@"
