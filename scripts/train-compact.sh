#!/usr/bin/env bash
# Reproduces models/compact.pvn3d: three synthetic datasets (training seed 1, validation seed 2,
# held-out test seed 3) and tools/train.py on them. About an hour on 2 CPU cores; deterministic for
# the same thread count. Data and training logs go under build/ (PVN3D_TRAIN_DATA, PVN3D_TRAIN_OUT).
set -euo pipefail
cd "$(dirname "$0")/.."
data=${PVN3D_TRAIN_DATA:-build/train-data}
out=${PVN3D_TRAIN_OUT:-build/train-compact}
[ -x build/pvn3d ] || scripts/build.sh
synth() {
  build/pvn3d synth --out "$data/$1" --frames "$2" --seed "$3" --width 160 --height 120 \
    --threads 2 --overwrite
}
synth train 3000 1
synth val 60 2
synth heldout 200 3
/usr/bin/python3 tools/train.py --train "$data/train" --val "$data/val" --config compact \
  --epochs 8 --batch 8 --val-frames 40 --val-every 375 --seed 1 --threads 2 \
  --out "$out" --model-out "${PVN3D_TRAIN_MODEL:-models/compact.pvn3d}" "$@"
