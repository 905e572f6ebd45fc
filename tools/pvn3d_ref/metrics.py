"""Pose metrics of host/eval (docs/pvn3d-notes.md section 7): ADD, ADD-S and the VOCap AUC,
exactly as the C++ evaluator computes them, so a reference evaluation can be compared with
`pvn3d eval`."""

import math

import numpy as np
import torch


def add(points, r_gt, t_gt, r, t):
    """mean_i |(R p_i + t) - (R^ p_i + t^)| over model points [M, 3] (metres)."""
    return float(np.linalg.norm(points @ r_gt.T + t_gt - (points @ r.T + t), axis=1).mean())


def adds(points, r_gt, t_gt, r, t, chunk=2048):
    """mean over ground-truth-posed points of the distance to the nearest estimate-posed point."""
    g = torch.from_numpy(points @ r_gt.T + t_gt)
    e = torch.from_numpy(points @ r.T + t)
    best = []
    for s in range(0, len(g), chunk):
        d2 = (g[s:s + chunk, None, :] - e[None, :, :]).pow(2).sum(-1)
        best.append(d2.min(dim=1).values.sqrt())
    return float(torch.cat(best).mean())


def vocap_auc(distances, max_distance=0.1):
    """The YCB-Video toolbox's VOCap area over [0, 0.1] m x 100 (host/eval/auc.cpp,
    docs/pvn3d-notes.md 7.2): distances > max_distance are infinite; accuracy k / n in float32;
    right-endpoint steps."""
    d = np.sort(np.array([x if x <= max_distance else math.inf for x in distances], dtype=float))
    n = len(d)
    m = int(np.isfinite(d).sum())
    if m == 0:
        return 0.0
    acc = (np.arange(1, m + 1, dtype=np.float32) / np.float32(n)).astype(np.float64)
    mrec = np.concatenate([[0.0], d[:m], [0.1]])
    mpre = np.concatenate([[0.0], acc, [acc[-1]]])
    for i in range(1, m):
        mpre[i] = max(mpre[i], mpre[i - 1])
    i = np.flatnonzero(mrec[1:] != mrec[:-1]) + 1
    return float(np.sum((mrec[i] - mrec[i - 1]) * mpre[i]) * 10.0 * 100.0)
