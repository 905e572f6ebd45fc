#!/usr/bin/env bash
# Configures build-asan/: everything (library, CLI, bench, tests and the libFuzzer targets) built
# once with clang, AddressSanitizer + UndefinedBehaviorSanitizer and libFuzzer's coverage
# instrumentation. scripts/test-sanitizers.sh and scripts/fuzz.sh share this one tree, so CI
# compiles the library under the sanitizers once, not twice (docs/developing.md, "CI").
# Line tables only for debug information: enough for the sanitizers' symbolised stacks, and the
# compile is markedly lighter than with full -g. Prints the tree's path.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-asan"
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" \
  -DPVN3D_SANITIZE=address,undefined -DPVN3D_BUILD_FUZZERS=ON "$@" >/dev/null
echo "$build"
