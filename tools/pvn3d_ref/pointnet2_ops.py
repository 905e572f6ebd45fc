"""PointNet++ point operations in plain PyTorch, making the same choices as our shaders.

The official PVN3D runs these as CUDA kernels (pvn3d/_ext-src/src/; docs/pvn3d-notes.md 4.3). Every
decision here (which point FPS picks, which neighbours a ball holds, which 3 points interpolate) is
computed in float32 with the kernels' arithmetic order, whatever dtype the network runs in, so a
float64 run of the reference makes exactly the same choices as the float32 one and as the device.

Layout: one frame, channel-major like the C++ side: xyz is [3, N] (row 0 = x), features [C, N],
index tensors int64 here (int32 in files and on the device).
"""

import torch

# Points with x^2 + y^2 + z^2 <= this are never picked by FPS (the official kernel's test: depth
# holes back-project to the origin). The kernel compares the float32 sum with a double 1e-3.
FPS_SKIP_MAG2 = 1e-3
FPS_INIT_DIST = 1e10
THREE_NN_EPS = 1e-8


def _sq_dist(xyz, p):
    """Squared distances from every column of xyz [3, N] to each column of p [3, M]: [M, N].

    float32, summed x, then y, then z, as the CUDA kernels do (no fused multiply-add on the CPU).
    """
    xyz, p = xyz.float(), p.float()
    dx = xyz[0][None, :] - p[0][:, None]
    dy = xyz[1][None, :] - p[1][:, None]
    dz = xyz[2][None, :] - p[2][:, None]
    return dx * dx + dy * dy + dz * dz


def furthest_point_sample(xyz, npoint):
    """Indices [npoint] of farthest point sampling over xyz [3, N].

    The first pick is index 0 (even if it would be skipped); each later pick maximises the distance
    to the picked set among points with |p|^2 > 1e-3 (distances start at 1e10). Ties go to the
    LOWEST index: our documented choice, the same on every device (the official kernel's reduction
    order picks differently only among exactly equal distances). When no point is usable the pick is
    index 0, the official kernel's initial `besti`.
    """
    xyz = xyz.float()
    n = xyz.shape[1]
    mag = xyz[0] * xyz[0] + xyz[1] * xyz[1] + xyz[2] * xyz[2]
    usable = mag.double() > FPS_SKIP_MAG2  # not float32(1e-3), which lies above 1e-3
    dist = torch.full((n,), FPS_INIT_DIST, dtype=torch.float32)
    unusable_score = torch.tensor(-1.0)
    idx = torch.zeros(npoint, dtype=torch.int64)
    old = 0
    for j in range(1, npoint):
        d = _sq_dist(xyz, xyz[:, old:old + 1])[0]
        dist = torch.minimum(dist, d)
        score = torch.where(usable, dist, unusable_score)
        # argmax returns the first maximal index; with no usable point every score is -1 -> 0.
        old = int(torch.argmax(score))
        idx[j] = old
    return idx


def ball_query(radius, nsample, xyz, centres, chunk=256):
    """Indices [M, nsample] of the first nsample points (index order) with d^2 < r^2 per centre.

    r^2 is computed in float32 from the float32 radius and the test is strict. Missing slots repeat
    the first hit; a centre with no hit at all gets index 0 in every slot (the official kernel's
    zero-initialised output). A centre that is one of the points always hits itself.
    """
    r = torch.tensor(radius, dtype=torch.float32)
    r2 = r * r
    n = xyz.shape[1]
    positions = torch.arange(n, dtype=torch.int64)
    out = []
    for start in range(0, centres.shape[1], chunk):
        d2 = _sq_dist(xyz, centres[:, start:start + chunk])
        key = torch.where(d2 < r2, positions[None, :], torch.tensor(n))
        k = min(nsample, n)
        first = torch.topk(key, k, dim=1, largest=False, sorted=True).values
        if k < nsample:
            first = torch.cat([first, torch.full((first.shape[0], nsample - k), n)], dim=1)
        head = first[:, :1]
        first = torch.where(first == n, head, first)
        out.append(torch.where(first == n, torch.zeros_like(first), first))
    return torch.cat(out, dim=0)


def group(xyz, centres, features, idx):
    """[xyz[idx] - centre, features[idx]]: [3 + C, M, nsample] (the offset is not divided by r)."""
    grouped_xyz = xyz[:, idx] - centres[:, :, None].to(xyz.dtype)
    if features is None:
        return grouped_xyz
    return torch.cat([grouped_xyz, features[:, idx]], dim=0)


def three_nn(unknown, known, chunk=1024):
    """The 3 nearest known points [3, M] of every unknown point [3, N]: (d2 [N, 3], idx [N, 3]).

    float32 squared distances; the kernel's strict-< insertion puts the smallest first and, among
    equal distances, the lower index first; three "first minimum" passes give the same order.
    With fewer than 3 known points the missing ones are index 0 at an infinite distance (the
    kernel's 1e40 stored as float), so they get weight 0.
    """
    m = known.shape[1]
    dists, idxs = [], []
    for start in range(0, unknown.shape[1], chunk):
        d2 = _sq_dist(known, unknown[:, start:start + chunk])  # [n, M]
        rows = torch.arange(d2.shape[0])
        dist = torch.full((d2.shape[0], 3), float("inf"))
        idx = torch.zeros((d2.shape[0], 3), dtype=torch.int64)
        for j in range(min(3, m)):
            i = torch.argmin(d2, dim=1)  # the first minimal index
            dist[:, j] = d2[rows, i]
            idx[:, j] = i
            d2[rows, i] = float("inf")
        dists.append(dist)
        idxs.append(idx)
    return torch.cat(dists), torch.cat(idxs)


def three_nn_weights(d2):
    """w_i = (1 / (sqrt(d2_i) + 1e-8)) / sum: the official FP weights, computed in float32."""
    recip = 1.0 / (torch.sqrt(d2.float()) + THREE_NN_EPS)
    return recip / recip.sum(dim=1, keepdim=True)


def three_interpolate(features, idx, weight):
    """sum_i weight[:, i] * features[:, idx[:, i]]: features [C, M] -> [C, N]."""
    w = weight.to(features.dtype)
    return (features[:, idx[:, 0]] * w[:, 0] + features[:, idx[:, 1]] * w[:, 1]
            + features[:, idx[:, 2]] * w[:, 2])
