#!/usr/bin/env bash
# Configures and builds pvn3d-vk into build/ (Release with assertions kept out, -j2 by default).
# Usage: scripts/build.sh [extra cmake -D options]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
jobs=${PVN3D_JOBS:-2}
cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=${PVN3D_BUILD_TYPE:-Release} "$@"
cmake --build "$root/build" -j "$jobs"
