"""A batched forward of the reference PVN3D over precomputed point-structure indices.

Training runs the same modules as model.PVN3D.forward, with two differences that only make it
fast: frames are stacked in a batch, and the decisions that depend on the coordinates alone (FPS
picks, ball-query neighbours, 3-NN indices and weights) are computed once per frame by
`point_structure` and stored with the frame, because photometric augmentation never moves a
point. For one frame in eval mode the result equals PVN3D.forward (tools/tests/test_train.py).
"""

import numpy as np
import torch

from . import pointnet2_ops as ops


def point_structure(xyz, c):
    """The index tensors of one frame's point branch, from xyz [3, N] (float32 tensor).

    Returns a dict of numpy arrays: fps{i} [npoint_i] (indices into level i's points),
    ball{i}_{s} [npoint_i, nsample] per SA level and scale, nn{i} [n_i, 3] and w{i} [n_i, 3] per
    FP level (level 0 is the input cloud, level i + 1 the centres of SA i).
    """
    out, levels = {}, [xyz.float()]
    for i, level in enumerate(c["pointnet"]["sa"]):
        cur = levels[-1]
        fps = ops.furthest_point_sample(cur, level["npoint"])
        centres = cur[:, fps]
        out[f"fps{i}"] = fps.numpy().astype(np.int32)
        for s, scale in enumerate(level["scales"]):
            ball = ops.ball_query(scale["radius"], scale["nsample"], cur, centres)
            out[f"ball{i}_{s}"] = ball.numpy().astype(np.int32)
        levels.append(centres)
    for i in range(len(c["pointnet"]["fp"])):
        d2, idx = ops.three_nn(levels[i], levels[i + 1])
        out[f"nn{i}"] = idx.numpy().astype(np.int32)
        out[f"w{i}"] = ops.three_nn_weights(d2).numpy().astype(np.float32)
    return out


def _gather(t, idx):
    """t [B, C, n], idx [B, ...] (int64) -> [B, C, ...]: t[b, :, idx[b, ...]]."""
    b, ch = t.shape[:2]
    flat = idx.reshape(b, 1, -1).expand(-1, ch, -1)
    return torch.gather(t, 2, flat).reshape(b, ch, *idx.shape[1:])


def point_branch(pn_module, cloud, idx):
    """Pointnet2MSG over a batch: cloud [B, 9, N], idx the stacked point_structure tensors."""
    xyz, feats = [cloud[:, :3]], [cloud[:, 3:]]
    for i, sa in enumerate(pn_module.SA_modules):
        centres = _gather(xyz[i], idx[f"fps{i}"])  # [B, 3, npoint]
        outs = []
        for s, mlp in enumerate(sa.mlps):
            ball = idx[f"ball{i}_{s}"]  # [B, npoint, nsample]
            grouped_xyz = _gather(xyz[i], ball) - centres[:, :, :, None]
            grouped = torch.cat([grouped_xyz, _gather(feats[i], ball)], dim=1)
            outs.append(mlp(grouped).amax(dim=3))
        xyz.append(centres)
        feats.append(torch.cat(outs, dim=1))
    for i in range(len(pn_module.FP_modules) - 1, -1, -1):
        nn_idx, w = idx[f"nn{i}"], idx[f"w{i}"].to(cloud.dtype)  # [B, n_i, 3]
        known = feats[i + 1]
        interpolated = (_gather(known, nn_idx[:, :, 0]) * w[:, None, :, 0]
                        + _gather(known, nn_idx[:, :, 1]) * w[:, None, :, 1]
                        + _gather(known, nn_idx[:, :, 2]) * w[:, None, :, 2])
        x = torch.cat([interpolated, feats[i]], dim=1)
        feats[i] = pn_module.FP_modules[i].mlp(x[:, :, :, None])[:, :, :, 0]
    return feats[0]


def forward(model, rgb, cloud, choose, idx):
    """rgb [B, 3, H, W], cloud [B, 9, N], choose [B, N] (int64), idx (int64 / float tensors)
    -> seg [B, classes, N] logits, kp [B, 3K, N], ctr [B, 3, N] (as PVN3D.forward, batched)."""
    emb_map, _ = model.cnn(rgb)
    emb = _gather(emb_map.flatten(2), choose)
    point_feat = point_branch(model.pointnet2, cloud, idx)
    fused = model.rgbd_feat(emb, point_feat)
    return model.SEG_layer(fused), model.KpOF_layer(fused), model.CtrOf_layer(fused)
