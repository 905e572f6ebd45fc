#!/usr/bin/env python3
"""Exports a pvn3d-vk model file to the official PVN3D layout: a .pth.tar checkpoint
({"epoch", "it", "best_prec", "model_state", "optimizer_state"}, docs/pvn3d-notes.md 5.1) whose
model_state the official code loads, plus the object files the converter reads
(classes.txt, radius.txt, {class}/farthest.txt and {class}/corners.txt).

  /usr/bin/python3 tools/export_checkpoint.py --model M.pvn3d --out DIR

It is convert_checkpoint.py's inverse: converting DIR back gives the same weights. The official
model_state also holds tensors inference never reads (fc, final_seg, classifier, every
BatchNorm's num_batches_tracked); they keep the reference's fresh initial values."""

import argparse
import os
import sys

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pvn3d_ref import model_file  # noqa: E402
from pvn3d_ref.model import PVN3D  # noqa: E402


def export(model_path, out_dir):
    c, tensors, meta = model_file.read(model_path)
    net = PVN3D(c)
    state = net.state_dict()
    for key, value in tensors.items():
        if key not in state:
            raise ValueError(f"{model_path}: {key} is not a key of the reference model")
        state[key] = torch.from_numpy(np.array(value, dtype=np.float32))
    net.load_state_dict(state, strict=True)
    os.makedirs(out_dir, exist_ok=True)
    checkpoint = {"epoch": 0, "it": 0, "best_prec": 0.0, "model_state": net.state_dict(),
                  "optimizer_state": None}
    torch.save(checkpoint, os.path.join(out_dir, "checkpoint.pth.tar"))
    names = meta["classes"][1:]
    with open(os.path.join(out_dir, "classes.txt"), "w") as f:
        f.write("\n".join(names) + "\n")
    np.savetxt(os.path.join(out_dir, "radius.txt"), [o["radius"] for o in meta["objects"]])
    np.savetxt(os.path.join(out_dir, "diameters.txt"), [o["diameter"] for o in meta["objects"]])
    for o in meta["objects"]:
        d = os.path.join(out_dir, "kps", o["name"])
        os.makedirs(d, exist_ok=True)
        np.savetxt(os.path.join(d, "farthest.txt"), np.array(o["keypoints"]))
        np.savetxt(os.path.join(d, "corners.txt"), np.array(o["corners"]))
    symmetric = [str(i + 1) for i, o in enumerate(meta["objects"]) if o["symmetric"]]
    return c, symmetric, meta


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", required=True, help="a pvn3d-vk model file")
    p.add_argument("--out", required=True, help="folder for checkpoint.pth.tar and the object files")
    a = p.parse_args()
    try:
        c, symmetric, _ = export(a.model, a.out)
    except (OSError, ValueError) as e:
        sys.exit(f"export_checkpoint: {e}")
    print(f"wrote {a.out}/checkpoint.pth.tar ({c['name']}), classes.txt, radius.txt, diameters.txt, "
          f"kps/; symmetric ids: {','.join(symmetric) or 'none'}")


if __name__ == "__main__":
    main()
