"""PVN3D's training losses (docs/pvn3d-notes.md 8.1; official pvn3d/lib/loss.py).

total = 2.0 x focal(seg) + 1.0 x L1(keypoint offsets) + 1.0 x L1(centre offset).
The official code sums the offset terms over the batch (its batch was fixed at 24); here they are
averaged over the batch so that the weights mean the same at any batch size.
"""

import torch.nn.functional as F

SEG_WEIGHT, KP_WEIGHT, CTR_WEIGHT = 2.0, 1.0, 1.0
GAMMA = 2.0


def focal_loss(logits, labels, gamma=GAMMA):
    """Mean over points of -(1 - p_t)^gamma log p_t, p_t = softmax(logits)[label] (no alpha).

    logits [B, C, N], labels [B, N] int64."""
    logp = F.log_softmax(logits, dim=1).gather(1, labels[:, None]).squeeze(1)
    return (-(1.0 - logp.exp()) ** gamma * logp).mean()


def offset_l1_loss(pred, target, labels):
    """Per frame and target: sum over foreground points and xyz of |pred - target|, divided by
    (foreground points + 1e-3); summed over the targets, averaged over the batch.

    pred, target [B, T, 3, N] (T = keypoints, or 1 for the centre), labels [B, N]."""
    w = (labels > 0).to(pred.dtype)[:, None, None, :]
    per = ((pred - target).abs() * w).sum(dim=(2, 3)) / (w.sum(dim=(2, 3)) + 1e-3)  # [B, T]
    return per.sum(dim=1).mean()


def pvn3d_loss(seg, kp, ctr, labels, kp_target, ctr_target):
    """seg [B, C, N], kp [B, 3K, N] (channel k * 3 + c), ctr [B, 3, N]; targets [B, K, 3, N] and
    [B, 1, 3, N] (point - keypoint, camera frame). Returns (total, dict of the three terms)."""
    b, _, n = kp.shape
    l_seg = focal_loss(seg, labels)
    l_kp = offset_l1_loss(kp.view(b, -1, 3, n), kp_target, labels)
    l_ctr = offset_l1_loss(ctr.view(b, 1, 3, n), ctr_target, labels)
    total = SEG_WEIGHT * l_seg + KP_WEIGHT * l_kp + CTR_WEIGHT * l_ctr
    return total, {"seg": l_seg.detach(), "kp": l_kp.detach(), "ctr": l_ctr.detach()}
