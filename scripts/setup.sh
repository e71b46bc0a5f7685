#!/usr/bin/env bash
# Installs the system packages diagseq needs to build HiGHS (via highs-sys):
# cmake and libclang (for bindgen). g++ is expected with the Rust toolchain's gcc.
# Installs them with apt-get when they are missing and apt-get is available;
# otherwise stops with a one-line message saying what to install.
set -euo pipefail

# Some sandboxes have a regular file at /dev/null, which keeps what is written
# to it (build scripts send their feature probes' errors there). Cargo's rustc
# probe reads its stdin from /dev/null and then fails ("failed to run `rustc`
# to learn about target-specific information"). Empty such a file; a real
# /dev/null is left alone. It is done on exit, after this script's own
# `>/dev/null` redirections (which would fill such a file again), so the
# cargo command that follows (test.sh, main.sh) meets it empty. .ci/run does
# the same before each cargo command.
trap 'if [ -f /dev/null ] && [ ! -c /dev/null ]; then : > /dev/null; fi' EXIT

need=()
command -v cmake >/dev/null 2>&1 || need+=(cmake)
command -v g++ >/dev/null 2>&1 || need+=(g++)
if ! ls /usr/lib/llvm-*/lib/libclang.so* /usr/lib/llvm-*/lib/libclang-[0-9]*.so* /usr/lib/*/libclang-[0-9]*.so* >/dev/null 2>&1 \
   && [ -z "${LIBCLANG_PATH:-}" ]; then
  need+=(libclang-dev)
fi
if ! command -v cargo >/dev/null 2>&1; then
  echo "diagseq setup: cargo not found: install the Rust toolchain (https://rustup.rs)" >&2
  exit 1
fi
if [ ${#need[@]} -eq 0 ]; then
  exit 0
fi
if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = "0" ]; then
  echo "diagseq setup: installing ${need[*]} with apt-get" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >/dev/null
  apt-get install -y -qq "${need[@]}" >/dev/null
elif command -v apt-get >/dev/null 2>&1 && command -v sudo >/dev/null 2>&1; then
  echo "diagseq setup: installing ${need[*]} with sudo apt-get" >&2
  sudo DEBIAN_FRONTEND=noninteractive apt-get update -qq >/dev/null
  sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
else
  echo "diagseq setup: missing ${need[*]}: install them (Debian: apt-get install ${need[*]}) and rerun" >&2
  exit 1
fi
