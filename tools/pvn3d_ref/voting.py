"""PVN3D's post-processing (docs/pvn3d-notes.md section 6): from the heads to one pose per class.

The official rules (pvn3d/lib/utils/pvn3d_eval_utils.py cal_frame_poses with use_ctr and
use_ctr_clus_flter; meanshift_pytorch.py), which host/pose/post_processor.h implements on the
device:
  labels = argmax of the logits; per class, Gaussian mean-shift (bandwidth 0.08 m) of the centre
  votes, every vote a seed, until the largest shift is below 1e-3 bandwidth or after 300
  iterations; the mode is the seed of the ORIGINAL vote with the most votes within the bandwidth.
  YCB mask refinement: a foreground point moves to the class of the nearest class centre when its
  centre vote lies within 0.8 x that object's radius. Per class again: centre mean-shift on the
  refined mask, its inliers (votes within the bandwidth of the mode's original vote; vote 0 if
  none) keep their keypoint votes, one mean-shift per keypoint, then Kabsch over the K keypoints
  plus the centre (the mean of the corners).
The arithmetic is float64 (the device's float32 modes differ by micrometres).
"""

import numpy as np
import torch

BANDWIDTH = 0.08
MAX_ITERATIONS = 300


def _dist(a, b):
    """Euclidean distances [n, m] between the rows of a [n, 3] and b [m, 3] (no matmul trick)."""
    return (a[:, None, :] - b[None, :, :]).pow(2).sum(-1).sqrt()


def mean_shift(votes, bandwidth=BANDWIDTH, max_iterations=MAX_ITERATIONS, seeds="all"):
    """MeanShiftTorch.fit: (mode [3], inlier mask [n]) of votes [n, 3] (float64 tensor).

    seeds="densest" moves only the seed that becomes the mode (the densest original vote), the
    device's kDensest schedule: each seed moves against the fixed votes, so its path is the same;
    only the stopping rule differs (that seed's shift, not every seed's), by micrometres.
    """
    a = votes
    d = _dist(a, a)
    best = int(torch.argmax((d < bandwidth).sum(dim=1)))
    c = a.clone() if seeds == "all" else a[best:best + 1].clone()
    it = 0
    while True:
        it += 1
        w = torch.exp(-0.5 * (_dist(c, a) / bandwidth) ** 2)
        new_c = (w @ a) / w.sum(dim=1, keepdim=True)
        shift = (new_c - c).norm(dim=1).max()
        c = new_c
        if shift < bandwidth * 1e-3 or it > max_iterations:
            break
    return c[best if seeds == "all" else 0], d[best] < bandwidth


def fit_rigid(model, camera):
    """best_fit_transform: R [3, 3], t [3] with camera ~ R model + t (least squares, no reflection)."""
    ca, cb = model.mean(axis=0), camera.mean(axis=0)
    h = (model - ca).T @ (camera - cb)
    u, _, vt = np.linalg.svd(h)
    r = vt.T @ u.T
    if np.linalg.det(r) < 0:
        vt[2, :] *= -1
        r = vt.T @ u.T
    return r, cb - r @ ca


def frame_poses(xyz, seg, kp, ctr, objects, voting, seeds="all"):
    """One frame's poses: [(class_id, R, t)] ordered by class.

    xyz [3, N]; seg [C, N] logits; kp [3K, N] (channel k * 3 + c); ctr [3, N]: numpy or torch.
    objects: the model file's entries for classes 1..; voting: its `voting` metadata;
    seeds: mean_shift's schedule."""
    t = lambda x: torch.as_tensor(np.asarray(x), dtype=torch.float64)  # noqa: E731
    pcld = t(xyz).T  # [N, 3]
    labels = torch.as_tensor(np.asarray(seg)).argmax(dim=0)
    n = pcld.shape[0]
    pred_ctr = pcld - t(ctr).T
    pred_kp = pcld[None] - t(kp).T.reshape(n, -1, 3).permute(1, 0, 2)  # [K, N, 3]
    bw = float(voting["bandwidth"])
    classes = [int(c) for c in torch.unique(labels) if c > 0]
    if not classes:
        return []
    if voting.get("refine_mask", True):
        centres = torch.stack([mean_shift(pred_ctr[labels == c], bw, seeds=seeds)[0]
                               for c in classes])
        d = _dist(pred_ctr, centres)
        min_d, nearest = d.min(dim=1)
        closest = torch.tensor(classes)[nearest]
        refined = labels.clone()
        for c in classes:
            radius = float(objects[c - 1]["radius"])
            move = (labels > 0) & (closest == c) & (min_d < 0.8 * radius)
            refined[move] = c
        labels = refined
    poses = []
    for c in classes:
        member = labels == c
        if int(member.sum()) < 1:
            continue
        centre, inliers = mean_shift(pred_ctr[member], bw, seeds=seeds)
        if voting.get("use_center_filter", True):
            if int(inliers.sum()) < 1:
                inliers[0] = True
            kp_votes = pred_kp[:, member][:, inliers]
        else:
            kp_votes = pred_kp[:, member]
        modes = [mean_shift(kp_votes[k], bw, seeds=seeds)[0] for k in range(kp_votes.shape[0])]
        obj = objects[c - 1]
        model = np.concatenate([np.asarray(obj["keypoints"]), [obj["center"]]])
        camera = torch.stack(modes + [centre]).numpy()
        r, tr = fit_rigid(model, camera)
        poses.append((c, r, tr))
    return poses
