#!/usr/bin/python3
"""Writes golden data: a model file with calibrated random weights and the reference's inputs,
outputs and intermediates for it, from (configuration, seed) alone.

  /usr/bin/python3 tools/make_golden.py --config tiny --seed 1 --out tests/data/golden_tiny

writes OUT/model.pvn3d (docs/model-format.md; the C++ model reader loads it) and OUT/io.safetensors
(inputs rgb [3, H, W], cloud [9, N], choose [N] i32; outputs seg [num_classes, N], kp [3K, N],
ctr [3, N]; intermediates; metadata: config, seed, tolerance, the float32 error measured against
float64 and the FPS / ball-query decision margins). --config full gives the full-size data the
integrator compares on a GPU (185 MiB; intermediates over --max-intermediate-mb are left out; use
--threads 2: single-threaded, PyTorch runs 1x1 convolutions through Debian's reference BLAS,
about 10x slower than its oneDNN path).
"""

import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from pvn3d_ref import config as cfg  # noqa: E402
from pvn3d_ref import golden, model_file, safetensors_io, scene, sensitivity  # noqa: E402

# Below this an FPS pick or a ball-query membership could flip under a 1-ulp difference in a
# squared distance (~1.2e-7 relative): then the device would diverge without being wrong.
MIN_DECISION_MARGIN = 1e-5


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--config", default="tiny", help="tiny, full, or a configuration JSON file")
    p.add_argument("--num-classes", type=int, help="default: the configuration's (tiny 4, full 22)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--threads", type=int, default=1, help="CPU threads for PyTorch (default 1)")
    p.add_argument("--no-float64", action="store_true",
                   help="skip the float64 run that measures the float32 error")
    p.add_argument("--sensitivity", action="store_true",
                   help="also print how far typical port bugs move the outputs")
    p.add_argument("--max-intermediate-mb", type=float, default=16.0,
                   help="leave out intermediates larger than this (default 16)")
    return p.parse_args(argv)


def describe(stats):
    return " ".join(f"{k}={v:.3g}" for k, v in stats.items())


def main(argv=None):
    args = parse_args(argv)
    golden.setup_determinism(args.threads)
    c = cfg.load(args.config, args.num_classes)
    t0, cpu0 = time.perf_counter(), time.process_time()
    model, inputs, _ = golden.build(c, args.seed)
    t_build, cpu_build = time.perf_counter() - t0, time.process_time() - cpu0
    out, (t_forward, cpu_forward) = golden.run(model, inputs)
    print(f"make_golden: {c['name']} ({c['num_classes']} classes), seed {args.seed}, "
          f"{args.threads} thread(s): build + calibration {t_build:.2f} s ({cpu_build:.2f} s CPU), "
          f"forward {t_forward:.2f} s ({cpu_forward:.2f} s CPU)")

    margins = golden.decision_margins(c, inputs[1], out)
    for m in margins:
        print(f"make_golden: SA{m['level']}: FPS min gap {m['fps_min_gap']:.2g} "
              f"({m['fps_ties']} exact ties), ball-query min margin {m['ball_min_margin']:.2g}")
    report = {"seed": args.seed, "tolerance": golden.TOLERANCE, "decision_margins": margins}
    if not args.no_float64:
        t0 = time.perf_counter()
        report["float32_vs_float64"] = golden.float64_study(model, inputs, out)
        print(f"make_golden: float32 against float64 ({time.perf_counter() - t0:.2f} s):")
        for k in golden.OUTPUTS + ("resnet_feats", "rgb_emb", "point_feat", "fused"):
            print(f"  {k:12s} {describe(report['float32_vs_float64'][k])}")
    if args.sensitivity:
        print("make_golden: how far typical bugs move seg / kp / ctr (worst of the three):")
        for name, s in sensitivity.study(model, inputs, out).items():
            print(f"  {name:40s} {describe(s)}")

    os.makedirs(args.out, exist_ok=True)
    # The scene's three boxes describe the objects; other class counts reuse them cyclically.
    objects = [dict(scene.objects()[i % len(scene.BOXES)], name=f"box_{i + 1}")
               for i in range(c["num_classes"] - 1)]
    classes = ["background"] + [o["name"] for o in objects]
    model_path = os.path.join(args.out, "model.pvn3d")
    command = (f"tools/make_golden.py --config {args.config} --seed {args.seed}"
               + (f" --num-classes {args.num_classes}" if args.num_classes else ""))
    model_file.write(model_path, c, model.inference_state_dict(), classes, objects, "ycb",
                     f"calibrated random weights: {command}")
    tensors, skipped = golden.io_tensors(inputs, out, args.max_intermediate_mb * 2 ** 20)
    io_path = os.path.join(args.out, "io.safetensors")
    meta = {"config": cfg.to_json(c), "command": command, "report": json.dumps(report),
            "intrinsics": json.dumps(scene.intrinsics(c["height"], c["width"]))}
    safetensors_io.save(io_path, tensors, meta)
    for p in (model_path, io_path):
        print(f"make_golden: wrote {p} ({os.path.getsize(p) / 2 ** 20:.2f} MiB)")
    if skipped:
        print(f"make_golden: left out (over {args.max_intermediate_mb} MiB): {', '.join(skipped)}")
    worst = min(min(m["fps_min_gap"] for m in margins), min(m["ball_min_margin"] for m in margins))
    if worst < MIN_DECISION_MARGIN:
        print(f"make_golden: WARNING: a decision margin of {worst:.2g} < {MIN_DECISION_MARGIN}: "
              "a 1-ulp difference in a squared distance could change an index, so compare "
              "indices exactly only against shaders that sum x, y, z in float32 without fused "
              "multiply-add (with many points such near-ties are unavoidable; for tiny, try "
              "another seed)", file=sys.stderr)
        return 3 if c["name"] == "tiny" else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
