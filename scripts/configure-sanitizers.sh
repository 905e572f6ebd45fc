#!/usr/bin/env bash
# Configures build-asan/: the library, CLI, tests and the libFuzzer targets, built
# once with clang, AddressSanitizer + UndefinedBehaviorSanitizer and libFuzzer's coverage
# instrumentation. scripts/test-sanitizers.sh and scripts/fuzz.sh share this one tree, so CI
# compiles the library under the sanitizers once, not twice (docs/developing.md, "CI").
# What keeps the stage inside its CI budget (docs/developing.md, "CI"): -O1 and line tables only
# (the sanitizers' symbolised stacks need no more, and the tests' time is lavapipe's, which is not
# instrumented), and no bench tools (not a product surface; the normal build tests them). Prints
# the tree's path.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-asan"
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" \
  -DPVN3D_SANITIZE=address,undefined -DPVN3D_BUILD_FUZZERS=ON -DPVN3D_BUILD_BENCH=OFF "$@" >/dev/null
echo "$build"
