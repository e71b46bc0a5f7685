# Sourced by the study scripts (multifault-study.sh, poses-study.sh) after
# they set `out`: builds the release binary and sets
#   bin     the binary
#   dirty   " (with uncommitted changes)" when the code differs from the
#           commit (the study's outputs in $out aside), for SETUP.md
#   files   an empty array for the instance files
# and defines `run_study` (runs a study command on the files, timing it) and
# `setup_head` (SETUP.md's first lines).
cargo build --release --quiet
bin=${CARGO_TARGET_DIR:-target}/release/diagseq
dirty=$(git diff --quiet HEAD -- . ":(exclude)$out" || echo ' (with uncommitted changes)')
mkdir -p "$out/instances"
files=()

# run_study COMMAND CSV: `diagseq COMMAND` on the files, exact with 60 s per
# solve, the CSV and the plots into $out, the table into $out/summary.txt;
# sets `secs`, its wall time.
run_study() {
  local start
  start=$(date +%s)
  "$bin" "$1" "${files[@]}" --method exact --time-limit 60 \
    --csv "$out/$2" --plot "$out/plots" > "$out/summary.txt"
  secs=$(( $(date +%s) - start ))
}

# setup_head TITLE SCRIPT NOTE MACHINE_NOTE: SETUP.md's title, command,
# commit and CPU lines.
setup_head() {
  echo "# $1: setup"
  echo
  echo "- command: \`scripts/$2 $out\` ($secs s$3)"
  echo "- commit: $(git rev-parse --short HEAD)$dirty"
  echo "- CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //') ($(nproc) cores$4)"
}
