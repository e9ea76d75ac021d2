#!/usr/bin/env bash
# Seeds fuzz/corpus/<target> from configs/, ../shared/ and fuzz/seeds/ (copies, never committed)
# and runs one target: fuzz/run.sh <target> [max_total_time_s=600] [extra libFuzzer flags...]
# Stable toolchain: RUSTC_BOOTSTRAP=1 lets cargo-fuzz's -Z flags through (a nightly toolchain,
# where installed, works as well: `cargo +nightly fuzz run ...`); `-s none` (no sanitizer: Rust
# is memory-safe here, panics and aborts are what we look for). cargo-fuzz itself:
# `cargo install cargo-fuzz` (crates.io). rosco_link's input is messages split at 0x1E, frames at
# 0x1F, 0x1D first for the estimates socket (fuzz_targets/rosco_link.rs).
set -euo pipefail
cd "$(dirname "$0")"
root=..
shared=$root/../shared
target=$1
seconds=${2:-600}
shift $(( $# > 1 ? 2 : 1 ))
corpus=corpus/$target
mkdir -p "$corpus"
seed() { for f in "$@"; do [ -f "$f" ] && cp -n "$f" "$corpus/seed_$(echo "$f" | tr '/.' '__')" || true; done; }
case $target in
  case_toml | study_toml) seed "$root"/configs/*.toml ;;
  floris_yaml) seed $(find "$shared"/refs/floris -name '*.yaml') ;;
  lidar_csv) seed "$shared"/data/lidar_example_*.csv ;;
  frd_csv) seed "$shared"/data/*bode*.csv ;;
  tune_toml) seed "$root"/configs/weights_paper.toml ;;
  gains_json | rosco_wire | rosco_link) ;;
  *) echo "unknown target $target" >&2; exit 2 ;;
esac
[ -d "seeds/$target" ] && seed seeds/"$target"/*
export RUSTC_BOOTSTRAP=1
# Its own target dir (fuzz/target): coverage-instrumented builds share nothing with the
# workspace's.
unset CARGO_TARGET_DIR
exec cargo fuzz run -s none "$target" "$corpus" -- \
  -rss_limit_mb=2048 -timeout=10 -max_total_time="$seconds" -print_final_stats=1 "$@"
