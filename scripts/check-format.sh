#!/usr/bin/env bash
# Fails when a C++ file of ours differs from what clang-format (.clang-format) would write.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
files=$(git ls-files '*.cpp' '*.h' | grep -v '^build')
if [ -z "$files" ]; then exit 0; fi
if ! clang-format --dry-run --Werror $files; then
  echo "check-format: run 'clang-format -i' on the files above" >&2
  exit 1
fi
