#!/usr/bin/env python3
"""The network on our Vulkan runtime next to the PyTorch reference (tools/pvn3d_ref): same
configuration, same calibrated random weights, same input; PyTorch on the CPU with as many threads
as the machine has cores, or on a CUDA GPU as the peer of a GPU run.

  /usr/bin/python3 bench/compare_torch.py --config tiny|full [--frames 3] [--warmup 1]
                                          [--bench build/bench/pvn3d-bench] [--keep DIR]
                                          [--device cpu|cuda] [--precision fp32|fp16]

--device cuda runs the reference on the first CUDA device (a PyTorch built with CUDA; Debian's
python3-torch is CPU-only, so on a GPU machine use a CUDA build of torch), timed with
torch.cuda.synchronize() around each forward pass. --precision fp16 runs the reference under
torch.autocast(float16) on CUDA (bfloat16 has no place here: the peer of our fp16 features is
half storage) and pvn3d-bench with --precision fp16; on the CPU the reference stays fp32.

It makes the golden data with tools/make_golden.py's code (model file + inputs), times the
reference's forward pass, runs `pvn3d-bench --network-only` on the same files, and prints both
times and their ratio, with the BLAS and oneDNN PyTorch uses. Install OpenBLAS
(libopenblas0-pthread, scripts/setup.sh does): without it Debian's torch falls back to the
reference BLAS for the operations oneDNN does not take, an unfairly slow peer."""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tools"))

import torch  # noqa: E402

from pvn3d_ref import config as cfg  # noqa: E402
from pvn3d_ref import golden, model_file, safetensors_io  # noqa: E402


def blas_provider():
    """Which libblas.so.3 the dynamic linker gives PyTorch (Debian's alternatives)."""
    try:
        with open(f"/proc/{os.getpid()}/maps") as f:
            libs = {line.split()[-1] for line in f if "blas" in line.lower() and ".so" in line}
        return ", ".join(sorted(os.path.basename(p) + " (" + os.path.dirname(p) + ")" for p in libs))
    except OSError:
        return "unknown"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", default="tiny")
    p.add_argument("--frames", type=int, default=3)
    p.add_argument("--warmup", type=int, default=1)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--bench", default=os.path.join(ROOT, "build", "bench", "pvn3d-bench"))
    p.add_argument("--keep", help="write the model and inputs here instead of a temporary folder")
    p.add_argument("--device", choices=["cpu", "cuda"], default="cpu",
                   help="where the PyTorch reference runs (cpu)")
    p.add_argument("--precision", choices=["fp32", "fp16"], default="fp32",
                   help="pvn3d-bench --precision, and autocast float16 for the reference on cuda")
    a = p.parse_args()
    if a.device == "cuda" and not torch.cuda.is_available():
        sys.exit("compare_torch: --device cuda: torch.cuda.is_available() is False (this PyTorch "
                 f"{torch.__version__} has no CUDA support or sees no CUDA device; Debian's "
                 "python3-torch is CPU-only)")

    threads = os.cpu_count() or 1
    torch.set_num_threads(threads)
    c = cfg.named(a.config)
    model, inputs, _ = golden.build(c, a.seed)
    model.eval()
    device = torch.device(a.device)
    run_model = model.to(device)
    run_inputs = [t.to(device) for t in inputs]
    autocast = (torch.autocast("cuda", dtype=torch.float16)
                if a.device == "cuda" and a.precision == "fp16" else None)

    def sync():
        if a.device == "cuda":
            torch.cuda.synchronize()

    times = []
    with torch.no_grad():
        for i in range(a.warmup + a.frames):
            sync()
            t0 = time.perf_counter()
            if autocast is None:
                run_model(*run_inputs)
            else:
                with autocast:
                    run_model(*run_inputs)
            sync()
            if i >= a.warmup:
                times.append((time.perf_counter() - t0) * 1000)
    torch_ms = statistics.median(times)
    model = run_model.to("cpu")

    work = a.keep or tempfile.mkdtemp(prefix="pvn3d-compare-")
    os.makedirs(work, exist_ok=True)
    model_path = os.path.join(work, "model.pvn3d")
    io_path = os.path.join(work, "io.safetensors")
    classes = ["background"] + [f"object_{i}" for i in range(1, c["num_classes"])]
    objects = [model_file.make_object(n, [[0.01 * k, 0, 0] for k in range(c["num_keypoints"])],
                                      [[x, y, z] for x in (-.05, .05) for y in (-.05, .05) for z in (-.05, .05)])
               for n in classes[1:]]
    model_file.write(model_path, c, model.inference_state_dict(), classes, objects,
                     source=f"bench/compare_torch.py --config {a.config} --seed {a.seed}")
    rgb, cloud, choose = inputs
    safetensors_io.save(io_path, {"rgb": rgb.numpy(), "cloud": cloud.numpy(),
                                  "choose": choose.numpy().astype("int32")}, {})
    out = subprocess.run([a.bench, "--network-only", "--model", model_path, "--inputs", io_path,
                          "--frames", str(a.frames), "--warmup", str(a.warmup),
                          "--precision", a.precision],
                         check=True, capture_output=True, text=True)
    vk = json.loads(out.stdout.strip().splitlines()[-1])

    print(f"configuration  {a.config} ({c['height']} x {c['width']}, {c['num_points']} points)")
    if a.device == "cuda":
        print(f"PyTorch        {torch.__version__}, {torch.cuda.get_device_name(0)}, CUDA "
              f"{torch.version.cuda}, {'autocast float16' if autocast else 'float32'}")
    else:
        print(f"PyTorch        {torch.__version__}, {threads} threads, oneDNN "
              f"{'on' if torch.backends.mkldnn.is_available() and torch.backends.mkldnn.enabled else 'off'}, "
              f"BLAS {blas_provider()}")
    print(f"  forward      {torch_ms:.1f} ms (median of {a.frames})")
    print(f"pvn3d-vk       {vk['device']} ({vk['driver']}), {vk.get('precision', 'fp32')} features")
    print(f"  network      {vk['network_wall_median_ms']:.1f} ms wall, {vk['network_gpu_median_ms']:.1f} ms "
          f"GPU timestamps (median of {a.frames})")
    print(f"ratio          pvn3d-vk / PyTorch = {vk['network_wall_median_ms'] / torch_ms:.2f}")


if __name__ == "__main__":
    main()
