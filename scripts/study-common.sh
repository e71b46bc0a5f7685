# Sourced by the study scripts (multifault-study.sh, poses-study.sh) after
# they set `out`: builds the release binary and sets
#   bin     the binary
#   dirty   " (with uncommitted changes)" when the code differs from the
#           commit (the study's outputs in $out aside), for SETUP.md
#   files   an empty array for the instance files
# and defines `machine_line`, SETUP.md's CPU line.
cargo build --release --quiet
bin=${CARGO_TARGET_DIR:-target}/release/diagseq
dirty=$(git diff --quiet HEAD -- . ":(exclude)$out" || echo ' (with uncommitted changes)')
mkdir -p "$out/instances"
files=()

machine_line() {
  echo "- CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //') ($(nproc) cores$1)"
}
