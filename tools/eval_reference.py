#!/usr/bin/python3
"""Evaluates a pvn3d-vk model file with the PyTorch reference on a BOP dataset, the way
`pvn3d eval --model` does on the device, so the two AUCs can be compared.

  /usr/bin/python3 tools/eval_reference.py --model models/compact.pvn3d \
      --dataset build/train-data/heldout [--json out.json]

Inputs are preprocessed by pvn3d_ref/preprocess.py (the C++ rules). The point subset is the
device's: build/tests/pvn3d_sample_order (built with the tests) writes the permutation the C++
preprocessing draws from with EstimatorOptions' default seed; without it (or with --own-sample)
the subset comes from numpy, the same distribution but other pixels. The reference network runs in
float32 and pvn3d_ref/voting.py fits one pose per predicted class (single-instance mode). Scores:
ADD-S, ADD and ADD(S) VOCap AUC per class and pooled (pvn3d_ref/evaluate.py, the rules of
host/eval/evaluator.cpp). The model's class c is the dataset's object id c.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import torch  # noqa: E402

from pvn3d_ref import bop_data, evaluate, model_file, train_data  # noqa: E402
from pvn3d_ref.model import PVN3D, is_unused_key  # noqa: E402


def load_model(path):
    c, tensors, meta = model_file.read(path)
    model = PVN3D(c)
    missing, unexpected = model.load_state_dict(
        {k: torch.from_numpy(v) for k, v in tensors.items()}, strict=False)
    if unexpected or not all(is_unused_key(k) for k in missing):
        raise ValueError(f"{path}: weights do not fit the reference model")
    model.eval()
    return c, model, meta


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--model", required=True)
    p.add_argument("--dataset", required=True)
    p.add_argument("--split", default="test")
    p.add_argument("--max-frames", type=int, default=0)
    p.add_argument("--seed", type=int, default=1, help="point sampling seed")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--json", help="write the summary here")
    p.add_argument("--sample-order-tool",
                   default=os.path.join(ROOT, "build", "tests", "pvn3d_sample_order"))
    p.add_argument("--own-sample", action="store_true",
                   help="draw the point sample from numpy instead of the device's permutation")
    args = p.parse_args(argv)
    torch.set_num_threads(args.threads)
    t0 = time.time()
    c, model, meta = load_model(args.model)
    dataset = bop_data.Dataset(args.dataset, args.split)
    objects = meta["objects"]
    with tempfile.TemporaryDirectory() as tmp:
        order = None
        if not args.own_sample:
            if not os.path.exists(args.sample_order_tool):
                raise SystemExit(f"{args.sample_order_tool}: not built (scripts/build.sh builds "
                                 "it); or pass --own-sample")
            path = os.path.join(tmp, "order.bin")
            subprocess.run([args.sample_order_tool, str(c["height"] * c["width"]), "0", path],
                           check=True)
            order = np.fromfile(path, dtype="<i4").astype(np.int64)
        data = train_data.build_cache(args.dataset, args.split, c, meta["input"], objects,
                                      args.seed, os.path.join(tmp, "frames.npz"),
                                      workers=args.threads, max_frames=args.max_frames,
                                      log=lambda m: print(m, file=sys.stderr, flush=True),
                                      order=order)
    scorer = evaluate.evaluate_model(model, data, dataset, objects, meta["voting"])
    s = scorer.summary()
    names = meta["classes"]
    print(f"reference evaluation of {args.model} on {args.dataset}/{args.split}: "
          f"{len(data['labels'])} frames, {len(scorer.instances)} instances, "
          f"{time.time() - t0:.0f} s")
    print(f"{'class':<12}{'n':>6}{'ADD-S AUC':>11}{'ADD(S) AUC':>12}{'ADD AUC':>9}"
          f"{'ADD-S<2cm':>11}")
    rows = [(names[o] if o < len(names) else str(o), r) for o, r in s["classes"].items()]
    for name, r in rows + [("ALL", s["all"]), ("MEAN", s["mean"])]:
        print(f"{name:<12}{r['instances']:>6}{r['adds_auc']:>11.2f}{r['add_s_auc']:>12.2f}"
              f"{r['add_auc']:>9.2f}{r['adds_below_2cm']:>11.2f}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump({"model": args.model, "dataset": args.dataset, "frames": len(data["labels"]),
                       "summary": {"classes": {names[o]: r for o, r in s["classes"].items()},
                                   "all": s["all"], "mean": s["mean"]}}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
