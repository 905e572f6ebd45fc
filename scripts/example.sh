#!/usr/bin/env bash
# The main job on the bundled example: builds pvn3d-vk, then estimates the poses of the five
# objects in the shipped held-out scene (models/sample_scene: one 160 x 120 frame, `pvn3d synth`
# seed 4) with the shipped trained model (models/compact.pvn3d), prints them and writes
# build/example/poses.json and build/example/overlay.png (boxes and axes over the image), then
# scores the scene against its ground truth with `pvn3d eval`.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/build.sh" >/dev/null
out="$root/build/example"
mkdir -p "$out"
scene="$root/models/sample_scene"
frame="$scene/test/000000"
"$root/build/pvn3d" devices
"$root/build/pvn3d" estimate --model "$root/models/compact.pvn3d" --rgb "$frame/rgb/000000.png" \
  --depth "$frame/depth/000000.png" --camera "$scene/camera.json" \
  --out "$out/poses.json" --overlay "$out/overlay.png"
"$root/build/pvn3d" eval --model "$root/models/compact.pvn3d" --dataset "$scene" \
  --out "$out/sample_scene_eval.json"
