#!/usr/bin/env bash
# Reproduces models/compact.pvn3d: the synthetic datasets (training: seed 1, plus seed 11 with up
# to 3 copies of a class and seed 12 with clutter and empty tables; validation seed 2; held-out
# test seed 3) and tools/train.py on them. About 2.5 hours on 2 idle CPU cores; deterministic for
# the same thread count. Data and training logs go under build/ (PVN3D_TRAIN_DATA,
# PVN3D_TRAIN_OUT); extra arguments go to tools/train.py (--resume continues an interrupted run).
set -euo pipefail
cd "$(dirname "$0")/.."
data=${PVN3D_TRAIN_DATA:-build/train-data}
out=${PVN3D_TRAIN_OUT:-build/train-compact}
[ -x build/pvn3d ] || scripts/build.sh
synth() {
  local name=$1 frames=$2 seed=$3
  shift 3
  build/pvn3d synth --out "$data/$name" --frames "$frames" --seed "$seed" --width 160 \
    --height 120 --threads 2 --overwrite "$@"
}
synth train 6000 1
synth train-multi 1500 11 --copies 3 --max-objects 4 --max-distractors 2
synth train-clutter 500 12 --min-objects 0 --max-objects 3 --min-distractors 1 --max-distractors 5
synth val 60 2
synth heldout 200 3
/usr/bin/python3 tools/train.py --train "$data/train" --train "$data/train-multi" \
  --train "$data/train-clutter" --val "$data/val" --config compact --epochs 9 --batch 8 \
  --lr-mode triangular2 --val-frames 60 --val-every 1000 --seed 1 --threads 2 \
  --out "$out" --model-out "${PVN3D_TRAIN_MODEL:-models/compact.pvn3d}" "$@"
