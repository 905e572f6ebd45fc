#!/usr/bin/env bash
# The pose-confidence, multi-instance and look-alike confusion figures of bench/RESULTS.md ("Poses an app
# can trust") with the shipped model on fresh synthetic frames, 160 x 120, seeds no training or
# fitting script uses: 102 (held-out, 150 frames), 106 (2-4 classes, up to 3 copies each, 100
# frames), 107-109 (frames without objects: flat walls, empty tables, clutter). The confidence
# weights were fitted (tools/fit_confidence.py) on seeds 101 and 103-105. Outputs under
# build/quality (PVN3D_QUALITY_OUT); the tables of each run are in its .log.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${PVN3D_QUALITY_OUT:-build/quality}
model=${PVN3D_MODEL:-models/compact.pvn3d}
mkdir -p "$out"
synth() {
  local name=$1
  shift
  build/pvn3d synth --out "$out/data/$name" --width 160 --height 120 --threads 2 --overwrite "$@" \
    > /dev/null 2>&1
}
synth heldout --frames 150 --seed 102
synth copies --frames 100 --seed 106 --copies 3 --min-objects 2 --max-objects 4
synth walls --frames 34 --seed 107 --min-objects 0 --max-objects 0 --min-elevation 89 \
  --max-elevation 89
synth table --frames 33 --seed 108 --min-objects 0 --max-objects 0
synth clutter --frames 33 --seed 109 --min-objects 0 --max-objects 0 --min-distractors 2 \
  --max-distractors 6
run() {
  local name=$1 data=$2
  shift 2
  build/pvn3d eval --dataset "$out/data/$data" --model "$model" --no-bop19 \
    --out "$out/$name.json" "$@" > "$out/$name.log" 2>&1
  echo "== $name ($data $*)"
  grep -E '^(ALL|MEAN) ' "$out/$name.log" || true
  sed -n '/^confusions/,/^confidence/p' "$out/$name.log" | grep -E 'clamp.*clamp' || true
  sed -n '/^confidence/,/^eval: wrote/p' "$out/$name.log" | grep -E '^  ALL' || true
}
run heldout heldout --plot "$out/plots"
# The same frames with fp16 features (EstimatorOptions::precision): ADD-S AUC within 0.5 of fp32.
run heldout-fp16 heldout --precision fp16
# The same frames voting within the ground-truth masks (the paper's "with ground truth
# segmentation"), and both runs' accuracy by occlusion.
run heldout-gt-masks heldout --gt-masks --plot "$out/plots-gt-masks"
for name in heldout heldout-gt-masks; do
  echo "== $name: by occlusion"
  sed -n '/^by occlusion/,/^eval: wrote/p' "$out/$name.log" | grep -E '^  [0-9]' || true
done
for s in walls table clutter; do run "$s" "$s"; done
run heldout-multi heldout --multi-instance
run copies copies
run copies-multi copies --multi-instance
