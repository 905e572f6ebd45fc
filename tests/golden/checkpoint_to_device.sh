#!/usr/bin/env bash
# A checkpoint in the official layout, converted and run on the device, gives the reference's
# outputs: the tiny golden model is exported to an official .pth.tar plus object files
# (tools/export_checkpoint.py), converted back by tools/convert_checkpoint.py exactly as a user
# converts an official checkpoint, and the network built from the converted file must match the
# reference outputs in tests/data/golden_tiny/io.safetensors.
# Usage: checkpoint_to_device.sh SOURCE_DIR WORK_DIR TEST_BINARY
set -euo pipefail
src=$1 work=$2/checkpoint_to_device binary=$3
rm -rf "$work" && mkdir -p "$work"
/usr/bin/python3 "$src/tools/export_checkpoint.py" --model "$src/tests/data/golden_tiny/model.pvn3d" \
  --out "$work/official"
/usr/bin/python3 "$src/tools/convert_checkpoint.py" --checkpoint "$work/official/checkpoint.pth.tar" \
  --config tiny --classes "$work/official/classes.txt" --keypoints-dir "$work/official/kps" \
  --radius "$work/official/radius.txt" --diameters "$work/official/diameters.txt" \
  --symmetric 3 --dataset ycb --out "$work/converted.pvn3d"
PVN3D_GOLDEN_MODEL="$work/converted.pvn3d" PVN3D_GOLDEN_IO="$src/tests/data/golden_tiny/io.safetensors" \
  PVN3D_GOLDEN_TAG=converted_checkpoint_ exec "$binary"
