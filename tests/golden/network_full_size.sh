#!/usr/bin/env bash
# The full official configuration (480 x 640, 12288 points, 22 classes) on the device against the
# PyTorch reference, same calibrated random weights and input. The data (185 MiB) is made once per
# build folder by tools/make_golden.py; it depends only on the configuration and the seed.
# Usage: network_full_size.sh SOURCE_DIR WORK_DIR TEST_BINARY
set -euo pipefail
src=$1 work=$2 binary=$3
data="$work/golden_full_seed1"
if [ ! -f "$data/io.safetensors" ] || [ ! -f "$data/model.pvn3d" ]; then
  rm -rf "$data"
  /usr/bin/python3 "$src/tools/make_golden.py" --config full --seed 1 --threads 2 --no-float64 \
    --out "$data"
fi
PVN3D_GOLDEN_MODEL="$data/model.pvn3d" PVN3D_GOLDEN_IO="$data/io.safetensors" \
  PVN3D_GOLDEN_TAG=network_full_ exec "$binary"
