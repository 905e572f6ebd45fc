#!/usr/bin/python3
"""Adds each object's surface samples ("surface": area, points, outward normals; docs/model-format.md)
to a model file whose objects lack them, leaving the weights and every other field as they are.

    /usr/bin/python3 tools/add_surface_samples.py MODEL MODELS_DIR [--pvn3d build/pvn3d]

MODELS_DIR holds the BOP meshes obj_000001.ply, ... in millimetres, one per class (what
`pvn3d synth` writes under models/). The samples come from `pvn3d object-info --surface-points`,
so they are the ones a model trained today would carry.
"""

import argparse
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pvn3d_ref import model_file, safetensors_io  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("model")
    ap.add_argument("models_dir")
    ap.add_argument("--pvn3d", default="build/pvn3d")
    ap.add_argument("--surface-points", type=int, default=512)
    a = ap.parse_args()
    model_file.read(a.model)  # refuses a malformed file before anything is written
    tensors, meta = safetensors_io.load(a.model)
    objects = json.loads(meta["objects"])
    for i, o in enumerate(objects):
        mesh = os.path.join(a.models_dir, f"obj_{i + 1:06d}.ply")
        out = subprocess.run([a.pvn3d, "object-info", mesh, "--units", "mm", "--surface-points",
                              str(a.surface_points)], check=True, capture_output=True, text=True)
        info = json.loads(out.stdout)
        for k in ("keypoints", "corners"):  # the mesh must be the one the model was made for
            if max(abs(x - y) for p, q in zip(info[k], o[k]) for x, y in zip(p, q)) > 1e-6:
                sys.exit(f"{mesh}: its {k} differ from the model's {o['name']}; wrong mesh?")
        o["surface"] = info["surface"]
    meta["objects"] = json.dumps(objects)
    safetensors_io.save(a.model, tensors, meta)
    model_file.read(a.model)


if __name__ == "__main__":
    main()
