#!/usr/bin/env bash
# The README's test command: installs the build prerequisites if missing,
# then runs every test of the workspace (release profile: the same build as
# the main command, so HiGHS is compiled once).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo test --release --workspace "$@"
