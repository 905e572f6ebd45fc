#!/usr/bin/env bash
# Builds the libFuzzer targets with clang + ASan + UBSan in build-asan/ (the tree
# scripts/configure-sanitizers.sh sets up, shared with scripts/test-sanitizers.sh) and runs each one for
# PVN3D_FUZZ_SECONDS (default 60) from its committed seed corpus fuzz/corpus/<target>/. A crash,
# a sanitizer report or a timeout fails the script; libFuzzer leaves the input as crash-* /
# timeout-* in build-asan/findings/ for a regression test.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${PVN3D_FUZZ_SECONDS:-60}
build=$("$root/scripts/configure-sanitizers.sh")
targets=$(cd "$root/fuzz/corpus" && ls)
cmake --build "$build" -j "${PVN3D_JOBS:-2}" --target $(for t in $targets; do echo "fuzz_$t"; done)
mkdir -p "$build/findings"
for t in $targets; do
  work="$build/corpus-$t"
  rm -rf "$work" && mkdir -p "$work"
  echo "fuzz: $t for ${seconds}s from fuzz/corpus/$t"
  (cd "$build/findings" && "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 "$work" "$root/fuzz/corpus/$t" 2>&1 | tail -n 12)
done
