#!/usr/bin/env bash
# Builds pvn3d-vk and runs every test (labels unit, conformance, slow) with the Khronos validation
# layer on. Run scripts/setup.sh first on a fresh machine.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/build.sh"
ctest --test-dir "$root/build" -j "${PVN3D_JOBS:-2}" --output-on-failure "$@"
