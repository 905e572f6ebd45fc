#!/usr/bin/env bash
# The figures of the shipped model (README, bench/RESULTS.md): models/compact.pvn3d on the 200
# held-out frames of scripts/train-compact.sh (`pvn3d synth` seed 3), evaluated by `pvn3d eval` on
# the Vulkan device (single-instance, multi-instance, with ICP) and by the PyTorch reference
# (tools/eval_reference.py, single-instance). Results: build/eval-compact/*.json and *.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
data=${PVN3D_TRAIN_DATA:-build/train-data}
model=${PVN3D_EVAL_MODEL:-models/compact.pvn3d}
out=build/eval-compact
mkdir -p "$out"
[ -x build/pvn3d ] || scripts/build.sh
if [ ! -d "$data/heldout" ]; then
  build/pvn3d synth --out "$data/heldout" --frames 200 --seed 3 --width 160 --height 120 \
    --threads 2
fi
run() {
  local name=$1
  shift
  build/pvn3d eval --model "$model" --dataset "$data/heldout" --out "$out/$name.json" "$@" |
    tee "$out/$name.txt"
}
run single
run multi --multi-instance
run single_icp --icp
/usr/bin/python3 tools/eval_reference.py --model "$model" --dataset "$data/heldout" \
  --json "$out/reference.json" | tee "$out/reference.txt"
