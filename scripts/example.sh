#!/usr/bin/env bash
# The main job on the bundled example: builds pvn3d-vk, then estimates the poses of the objects in
# the committed frame tests/data/frame_tiny (64 x 48, made by `pvn3d synth`) and writes
# build/example/poses.json and build/example/overlay.png.
#
# Until a trained model ships (models/), the model is a tiny random-weight one made here: the
# poses mean nothing, but every stage is real (preprocessing, network, voting, fitting).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/build.sh" >/dev/null
out="$root/build/example"
mkdir -p "$out"
frame="$root/tests/data/frame_tiny"
"$root/build/pvn3d" devices
"$root/build/pvn3d" make-random-model --config tiny --classes 6 --out "$out/tiny_random.pvn3d"
"$root/build/pvn3d" estimate --model "$out/tiny_random.pvn3d" --rgb "$frame/rgb.png" \
  --depth "$frame/depth.png" --camera "$frame/camera.json" \
  --out "$out/poses.json" --overlay "$out/overlay.png"
