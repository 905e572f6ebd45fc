#!/usr/bin/python3
"""Trains the PyTorch reference PVN3D on a BOP-format dataset and writes a pvn3d-vk model file.

  /usr/bin/python3 tools/train.py --train data/train --val data/val --config compact \
      --out train_log/compact --model-out models/compact.pvn3d

The recipe of the paper where it fits a CPU (docs/pvn3d-notes.md section 8): focal loss (gamma 2)
on the segmentation weighted 2.0, L1 losses on the keypoint and centre offsets of foreground points,
Adam with a triangular cyclical learning rate (1e-5 .. 1e-3, three cycles over the run),
photometric augmentation. The inputs are preprocessed once into caches under --out (see
pvn3d_ref/train_data.py). Every --val-every iterations the validation frames are run through the
reference network and its own voting (pvn3d_ref/voting.py) and scored with ADD-S AUC; the best
checkpoint (official layout) becomes the model file. Deterministic for a given --seed and thread
count. Keypoints come from `pvn3d object-info`, so build the C++ first (scripts/build.sh).
"""

import argparse
import json
import os
import shlex
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import torch  # noqa: E402

from pvn3d_ref import augment, batched, bop_data, checkpoint, losses, model_file  # noqa: E402
from pvn3d_ref import config as cfg  # noqa: E402
from pvn3d_ref import evaluate, input_scaling, objects as objects_mod, plot, train_data  # noqa: E402
from pvn3d_ref.model import PVN3D  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--train", required=True, action="append",
                   help="BOP dataset root to train on; repeat to train on several (same objects)")
    p.add_argument("--val", required=True, help="BOP dataset root to validate on")
    p.add_argument("--split", default="test", help="split folder of both datasets (test)")
    p.add_argument("--config", default="compact", help="compact, tiny, full or a JSON file")
    p.add_argument("--out", required=True, help="training folder: caches, checkpoints, curves")
    p.add_argument("--model-out", help="model file to write from the best checkpoint")
    p.add_argument("--epochs", type=float, default=8.0)
    p.add_argument("--batch", type=int, default=8)
    p.add_argument("--lr-base", type=float, default=1e-5)
    p.add_argument("--lr-max", type=float, default=1e-3)
    p.add_argument("--cycles", type=int, default=3, help="triangular LR cycles over the run")
    p.add_argument("--lr-mode", choices=["triangular", "triangular2"], default="triangular",
                   help="CyclicLR mode: every cycle to --lr-max (triangular), or each cycle's "
                   "peak half the last one's (triangular2)")
    p.add_argument("--save-every", type=int, default=200,
                   help="iterations between saves of the resumable state (checkpoints/resume.pt)")
    p.add_argument("--resume", action="store_true",
                   help="continue from checkpoints/resume.pt under --out (the same arguments); "
                   "the result equals an uninterrupted run")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--workers", type=int, default=2, help="processes building the caches")
    p.add_argument("--max-train-frames", type=int, default=0)
    p.add_argument("--val-frames", type=int, default=60)
    p.add_argument("--val-every", type=int, default=0,
                   help="iterations between validations (default: 10 per run)")
    p.add_argument("--log-every", type=int, default=20)
    p.add_argument("--no-input-scaling", dest="input_scaling", action="store_false",
                   help="train on the raw input scales (pvn3d_ref/input_scaling.py)")
    p.add_argument("--normals", choices=["full_cloud", "sampled"], default="full_cloud")
    p.add_argument("--pvn3d", default=os.path.join(ROOT, "build", "pvn3d"),
                   help="the pvn3d CLI (for object-info)")
    return p.parse_args(argv)


def log(msg, f=None):
    line = f"[{time.strftime('%H:%M:%S')}] {msg}"
    print(line, flush=True)
    if f is not None:
        f.write(line + "\n")
        f.flush()


def cache(args, name, root, c, spec, objects, seed, max_frames, logf):
    """Loads out/cache_<name>.npz, building it when missing or built from other inputs."""
    path = os.path.join(args.out, f"cache_{name}.npz")
    key = json.dumps({"root": os.path.abspath(root), "split": args.split, "config": c,
                      "input": spec, "objects": objects, "seed": seed, "max": max_frames},
                     sort_keys=True)
    if os.path.exists(path) and os.path.exists(path + ".key"):
        with open(path + ".key", encoding="utf-8") as f:
            if f.read() == key:
                log(f"cache {name}: {path} (reused)", logf)
                return train_data.load_cache(path)
    data = train_data.build_cache(root, args.split, c, spec, objects, seed, path, args.workers,
                                  max_frames, log=lambda m: log(m, logf))
    with open(path + ".key", "w", encoding="utf-8") as f:
        f.write(key)
    return data


def validate(model, data, dataset, objects, vote):
    """(ADD-S AUC, ADD(S) AUC, summary) over the validation cache, reference voting."""
    s = evaluate.evaluate_model(model, data, dataset, objects, vote).summary()
    return s["all"]["adds_auc"], s["all"]["add_s_auc"], s


def save_resume(path, model, opt, sched, loop):
    """Everything an interrupted run needs to go on exactly as if it had not stopped: the unfolded
    training weights, the optimiser and scheduler, the loop counters and every generator."""
    # CyclicLR's state holds a weak reference to its scale function, which cannot be pickled; the
    # rebuilt scheduler has its own, so only the counters and learning rates are kept.
    sched_state = {k: v for k, v in sched.state_dict().items()
                   if k not in ("_scale_fn_ref", "_scale_fn_custom")}
    state = {"model": model.state_dict(), "opt": opt.state_dict(), "sched": sched_state,
             "torch_rng": torch.get_rng_state(), "g": loop["g"].get_state(),
             "np_rng": loop["rng"].bit_generator.state,
             **{k: loop[k] for k in ("it", "order", "best", "best_it", "history", "elapsed")}}
    torch.save(state, path + ".tmp")
    os.replace(path + ".tmp", path)


def load_resume(path, model, opt, sched, loop):
    state = torch.load(path, weights_only=False)  # our own file, written by save_resume
    model.load_state_dict(state["model"])
    opt.load_state_dict(state["opt"])
    sched.load_state_dict(state["sched"])
    torch.set_rng_state(state["torch_rng"])
    loop["g"].set_state(state["g"])
    loop["rng"].bit_generator.state = state["np_rng"]
    for k in ("it", "order", "best", "best_it", "history", "elapsed"):
        loop[k] = state[k]


def training_cache(args, c, spec, objects, logf):
    """The training frames of every --train root, concatenated (one cache file per root)."""
    parts = []
    for k, root in enumerate(args.train):
        name = "train" if k == 0 else f"train{k}"
        parts.append(cache(args, name, root, c, spec, objects, args.seed + 2000 * k,
                           args.max_train_frames, logf))
    if len(parts) == 1:
        return parts[0]
    return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}


def save_checkpoint(path, model, scaling, opt, epoch, it, best):
    """The official checkpoint layout; the weights folded for raw inputs (input_scaling.py)."""
    state = {"epoch": epoch, "it": it, "best_prec": best,
             "model_state": input_scaling.folded_state_dict(model, scaling),
             "optimizer_state": opt.state_dict()}
    torch.save(state, path + ".tmp")
    os.replace(path + ".tmp", path)


def main(argv=None):
    args = parse_args(argv)
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    torch.use_deterministic_algorithms(True)
    os.makedirs(os.path.join(args.out, "checkpoints"), exist_ok=True)
    logf = open(os.path.join(args.out, "train.log"), "a", encoding="utf-8")
    command = "/usr/bin/python3 tools/train.py " + " ".join(shlex.quote(a) for a in
                                                             (argv or sys.argv[1:]))
    log(f"start: {command}", logf)
    t_start = time.time()

    train_ds = bop_data.Dataset(args.train[0], args.split)
    val_ds = bop_data.Dataset(args.val, args.split)
    objects = objects_mod.dataset_objects(train_ds, args.pvn3d)
    for root in args.train[1:]:
        if objects_mod.dataset_objects(bop_data.Dataset(root, args.split), args.pvn3d) != objects:
            raise SystemExit(f"{root}: its objects differ from those of {args.train[0]}")
    names = ["background"] + [o["name"] for o in objects]
    c = cfg.load(args.config, num_classes=len(names))
    spec = {**model_file.PRESETS["ycb"]["input"], "fill_depth_holes": False,
            "normals": args.normals}
    vote = model_file.PRESETS["ycb"]["voting"]
    log(f"config {c['name']}: {c['height']}x{c['width']}, {c['num_points']} points, classes "
        f"{names}; input {spec}", logf)
    train = training_cache(args, c, spec, objects, logf)
    val = cache(args, "val", args.val, c, spec, objects, args.seed + 1000, args.val_frames, logf)
    log(f"caches ready in {time.time() - t_start:.0f} s: {len(train['labels'])} training, "
        f"{len(val['labels'])} validation frames", logf)

    model = PVN3D(c)
    scaling = input_scaling.install(model, c) if args.input_scaling else {}
    model.train()
    opt = torch.optim.Adam(model.parameters(), lr=args.lr_max, weight_decay=0)
    n_frames = len(train["labels"])
    per_epoch = n_frames // args.batch
    total = max(1, int(round(args.epochs * per_epoch)))
    step = max(1, total // (2 * args.cycles))
    sched = torch.optim.lr_scheduler.CyclicLR(opt, base_lr=args.lr_base, max_lr=args.lr_max,
                                              step_size_up=step, mode=args.lr_mode,
                                              cycle_momentum=False)
    val_every = args.val_every or max(1, total // 10)
    # The loop's state: what save_resume keeps ("elapsed": training seconds before this process).
    loop = {"rng": np.random.default_rng(args.seed), "g": torch.Generator().manual_seed(args.seed),
            "history": {"loss": [], "val": [], "config": c["name"], "command": command},
            "best": -1.0, "best_it": 0, "it": 0, "order": np.zeros(0, dtype=np.int64),
            "elapsed": 0.0}
    ckpt_dir = os.path.join(args.out, "checkpoints")
    resume_path = os.path.join(ckpt_dir, "resume.pt")
    if args.resume and os.path.exists(resume_path):
        load_resume(resume_path, model, opt, sched, loop)
        log(f"resumed from {resume_path} at iteration {loop['it']}", logf)
    elif args.resume:
        log(f"--resume: no {resume_path} yet, starting at iteration 0", logf)
    rng, g, history = loop["rng"], loop["g"], loop["history"]
    it, order, best, best_it = loop["it"], loop["order"], loop["best"], loop["best_it"]
    it0, t0, t_val, elapsed0 = it, time.time(), 0.0, loop["elapsed"]
    log(f"training: {total} iterations of {args.batch} ({args.epochs} epochs of {per_epoch}), "
        f"LR {args.lr_base:g}..{args.lr_max:g} {args.lr_mode}, half cycle {step} iterations", logf)

    def checkpoint_loop():
        loop.update(it=it, order=order, best=best, best_it=best_it,
                    elapsed=elapsed0 + time.time() - t0)
        save_resume(resume_path, model, opt, sched, loop)

    while it < total:
        if len(order) < args.batch:
            order = np.concatenate([order, rng.permutation(n_frames)])
        rows, order = np.sort(order[:args.batch]), order[args.batch:]
        b = train_data.batch(train, rows)
        rgb = augment.augment(b["rgb"], g)
        cloud = augment.recolour(b["cloud"], rgb, b["choose"])
        seg, kp, ctr = batched.forward(model, rgb, cloud, b["choose"], b)
        loss, parts = losses.pvn3d_loss(seg, kp, ctr, b["labels"], b["kp_target"],
                                        b["ctr_target"])
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        it += 1
        history["loss"].append([it, float(loss), float(parts["seg"]), float(parts["kp"]),
                                float(parts["ctr"])])
        if it % args.log_every == 0 or it == total:
            recent = np.asarray(history["loss"][-args.log_every:])[:, 1:].mean(axis=0)
            rate = (time.time() - t0 - t_val) / (it - it0)  # seconds per training iteration
            log(f"it {it}/{total} ep {it / per_epoch:.2f} loss {recent[0]:.4f} (seg "
                f"{recent[1]:.4f} kp {recent[2]:.4f} ctr {recent[3]:.4f}) lr "
                f"{sched.get_last_lr()[0]:.2e} {rate:.2f} s/it ETA "
                f"{time.strftime('%H:%M:%S', time.gmtime(rate * (total - it)))} (+ validation)",
                logf)
        if it % val_every == 0 or it == total:
            tv = time.time()
            auc, auc_s, summary = validate(model, val, val_ds, objects, vote)
            history["val"].append([it, auc, auc_s])
            per = " ".join(f"{names[o]} {r['adds_auc']:.1f}"
                           for o, r in summary["classes"].items())
            t_val += time.time() - tv
            log(f"validation at it {it}: ADD-S AUC {auc:.2f}, ADD(S) AUC {auc_s:.2f} ({per}) "
                f"in {time.time() - tv:.0f} s", logf)
            epoch = int(it // per_epoch)
            state = (model, scaling, opt, epoch, it, auc)
            save_checkpoint(os.path.join(ckpt_dir, "pvn3d.pth.tar"), *state)
            if auc > best:
                best, best_it = auc, it
                save_checkpoint(os.path.join(ckpt_dir, "pvn3d_best.pth.tar"), *state)
            with open(os.path.join(args.out, "history.json"), "w", encoding="utf-8") as f:
                json.dump(history, f)
            plot.training_curves(history, os.path.join(args.out, "curves.png"),
                                 f"PVN3D {c['name']}: {n_frames} frames, batch {args.batch}")
        if it % args.save_every == 0 or it % val_every == 0 or it == total:
            checkpoint_loop()
    train_s = elapsed0 + time.time() - t0
    log(f"done: {total} iterations in {train_s:.0f} s of training (this process: "
        f"{time.time() - t_start:.0f} s); best validation ADD-S AUC {best:.2f} at iteration "
        f"{best_it}", logf)
    if args.model_out:
        best_path = os.path.join(ckpt_dir, "pvn3d_best.pth.tar")
        state, _ = checkpoint.load_model_state(best_path)
        checkpoint.check_state(c, state, best_path)
        source = (f"trained by {command} (seed {args.seed}); best of {total} iterations at "
                  f"{best_it}, validation ADD-S AUC {best:.2f} on {len(val['labels'])} frames")
        model_file.write(args.model_out, c, state, names, objects, "ycb", source, spec)
        log(f"wrote {args.model_out}", logf)
    return 0


if __name__ == "__main__":
    sys.exit(main())
