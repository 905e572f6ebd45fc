#!/usr/bin/env bash
# Builds everything with clang, AddressSanitizer + UndefinedBehaviorSanitizer into build-asan/
# (scripts/configure-sanitizers.sh; the fuzz targets come with it for scripts/fuzz.sh) and runs the
# unit and conformance tests there (the slow label is left to the normal build: under ASan it
# would take minutes for no extra coverage). Suppressions: tests/lsan.supp, each one justified.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$("$root/scripts/configure-sanitizers.sh")
cmake --build "$build" -j "${PVN3D_JOBS:-2}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
export LSAN_OPTIONS=suppressions=$root/tests/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir "$build" -j "${PVN3D_JOBS:-2}" --output-on-failure -L "unit|conformance" "$@"
