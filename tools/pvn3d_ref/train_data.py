"""Training inputs of a BOP dataset, computed once into a cache file so that epochs are fast.

Per frame: the preprocessed inputs (preprocess.py: the C++ rules), the label of every sampled
point (the obj_id of the mask_visib it falls in, 0 elsewhere), the offset targets (point minus
each keypoint and minus the centre, in the camera frame, from the ground-truth pose of the
point's instance; zero on the background) and the point branch's index tensors
(batched.point_structure). Photometric augmentation later changes the colours only, so none of
this has to be recomputed.

Frame i's point sample is drawn from numpy's Generator seeded with (seed, i): the cache is a
function of the dataset, the configuration and the seed, whatever the number of workers.
"""

import multiprocessing
import os
import time

import numpy as np
import torch

from . import batched, bop_data, preprocess

_FRAMES = []
_ORDER = None  # build_cache's `order`, inherited by the forked workers like the frames

# Arrays of one frame, stacked over frames in the cache (name -> dtype on disk).
FRAME_ARRAYS = {"rgb": np.uint8, "cloud": np.float32, "choose": np.int32, "labels": np.uint8,
                "kp_target": np.float32, "ctr_target": np.float32}


def frame_targets(frame, cloud, choose, objects, num_keypoints):
    """labels [N], kp_target [K, 3, N], ctr_target [1, 3, N] for one preprocessed frame."""
    label_img, inst_img = frame.label_image()
    labels = label_img.reshape(-1)[choose]
    inst = inst_img.reshape(-1)[choose]
    xyz = cloud[:3].astype(np.float64)  # [3, N]
    n = len(choose)
    kp_t = np.zeros((num_keypoints, 3, n))
    ctr_t = np.zeros((1, 3, n))
    for g, gt in enumerate(frame.gt):
        sel = inst == g
        if not sel.any():
            continue
        obj = objects[gt["obj_id"] - 1]
        kps = np.asarray(obj["keypoints"]) @ gt["R"].T + gt["t"]  # [K, 3] camera frame
        ctr = np.asarray(obj["center"]) @ gt["R"].T + gt["t"]
        kp_t[:, :, sel] = xyz[None, :, sel] - kps[:, :, None]
        ctr_t[0][:, sel] = xyz[:, sel] - ctr[:, None]
    return labels.astype(np.uint8), kp_t.astype(np.float32), ctr_t.astype(np.float32)


def _one(args):
    """Worker: the cache entry of frame i, or None when it has too few valid points."""
    i, c, input_spec, objects, seed = args
    torch.set_num_threads(1)
    frame = _FRAMES[i]
    rng = np.random.default_rng([seed, i])
    units = 1000.0 / frame.depth_scale
    p = preprocess.preprocess(frame.rgb(), frame.depth_raw(), frame.K, units, input_spec,
                              c["num_points"], rng, _ORDER)
    if not p["usable"]:
        return None
    labels, kp_t, ctr_t = frame_targets(frame, p["cloud"], p["choose"], objects,
                                        c["num_keypoints"])
    entry = {"rgb": frame.rgb(), "cloud": p["cloud"], "choose": p["choose"], "labels": labels,
             "kp_target": kp_t, "ctr_target": ctr_t}
    entry.update(batched.point_structure(torch.from_numpy(p["cloud"][:3]), c))
    entry["frame"] = np.array([frame.scene_id, frame.im_id], dtype=np.int32)
    return entry


def build_cache(root, split, c, input_spec, objects, seed, path, workers=2, max_frames=0,
                log=print, order=None):
    """Computes every frame's entry and saves them stacked in `path` (.npz). Returns the dict.

    `order`: sample every frame with this pixel permutation (preprocess.sample) instead of a
    per-frame random subset."""
    ds = bop_data.Dataset(root, split)
    frames = ds.frames[:max_frames] if max_frames else ds.frames
    global _FRAMES, _ORDER
    _FRAMES, _ORDER = frames, order  # the forked workers inherit both
    jobs = [(i, c, input_spec, objects, seed) for i in range(len(frames))]
    entries, t0 = [], time.time()
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(workers) as pool:
        for k, e in enumerate(pool.imap(_one, jobs, chunksize=4)):
            entries.append(e)
            if (k + 1) % 50 == 0 or k + 1 == len(jobs):
                rate = (k + 1) / (time.time() - t0)
                log(f"cache {os.path.basename(path)}: {k + 1}/{len(jobs)} frames, "
                    f"{rate:.1f}/s, {(len(jobs) - k - 1) / rate:.0f} s left")
    entries = [e for e in entries if e is not None]
    if not entries:
        raise ValueError(f"{root}/{split}: no usable frame")
    data = {k: np.stack([e[k] for e in entries]) for k in entries[0]}
    tmp = path + ".tmp.npz"
    np.savez(tmp, **data)
    os.replace(tmp, path)
    return data


def load_cache(path):
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


def batch(data, rows):
    """Torch tensors of the cache rows `rows` (indices int64, weights float32, images float)."""
    out = {}
    for k, v in data.items():
        if k == "frame":
            continue
        a = torch.from_numpy(v[rows])
        if k == "rgb":
            a = a.permute(0, 3, 1, 2).float()  # stored H x W x 3 (R, G, B)
        elif a.dtype in (torch.int32, torch.uint8, torch.int16):
            a = a.long()
        out[k] = a
    return out
