"""PVN3D's input preprocessing (docs/pvn3d-notes.md section 3) with the C++ preprocessing's rules.

host/preprocess/preprocessor.cpp and the CPU references in kernels/ (image_ops, sample_points,
knn_normals) define what the device computes; this module applies the same rules so a network
trained on its output sees at inference what it saw in training:
  depth   raw * float32(1 / units_per_metre), 0 where raw <= 1e-6 (no hole filling: the compact
          model's metadata says fill_depth_holes = false)
  points  x = (u - cx) * z * float32(1 / fx), y likewise, z; float32; u = column, v = row
  sample  M valid pixels (z > 0) in raster order; M > N: a uniform random N-subset kept in raster
          order; 0 < M <= N: every valid pixel, then again from the first ('wrap'); M < min_points:
          unusable. The C++ draws its subset from its own permutation (the same distribution,
          not the same pixels).
  normals PCA of the 50 nearest neighbours (exact, float32 squared distances) among every valid
          pixel ("full_cloud") or among the sampled points with their repeats ("sampled"); double
          covariance over k; the eigenvector of the smallest eigenvalue, flipped so n . p <= 0;
          zero with fewer than 3 neighbours or a zero covariance
  cloud   [x, y, z, colour 0-255 in the model's channel order, nx, ny, nz] per point, [9, N]
"""

import numpy as np
import torch

KNN = 50


def depth_to_metres(raw, units_per_metre):
    inv = np.float32(1.0) / np.float32(units_per_metre)
    raw = np.asarray(raw).astype(np.float32)
    return np.where(raw > np.float32(1e-6), raw * inv, np.float32(0)).astype(np.float32)


def intrinsics(K):
    """fx, fy, cx, cy as the float32 values the C++ camera tensor holds."""
    return (np.float32(K[0][0]), np.float32(K[1][1]), np.float32(K[0][2]), np.float32(K[1][2]))


def backproject(z, K):
    """Point image [3, H * W] (float32, zeros where z == 0) from metres z [H, W]."""
    fx, fy, cx, cy = intrinsics(K)
    h, w = z.shape
    u = np.tile(np.arange(w, dtype=np.float32), h)
    v = np.repeat(np.arange(h, dtype=np.float32), w)
    z = z.reshape(-1)
    valid = z > 0
    x = np.where(valid, (u - cx) * z * (np.float32(1) / fx), np.float32(0))
    y = np.where(valid, (v - cy) * z * (np.float32(1) / fy), np.float32(0))
    return np.stack([x, y, np.where(valid, z, np.float32(0))]).astype(np.float32)


def sample(valid, n, rng, order=None):
    """`choose`: n flat pixel indices out of the ascending valid ones (docs/pvn3d-notes.md 3.5).

    With `order` (kernels::random_sample_order's permutation of the image's pixels, as the C++
    preprocessing uses), the kept ranks are the first n entries of `order` below M: the device's
    very sample; otherwise a uniform n-subset drawn from `rng`."""
    m = len(valid)
    if m > n:
        if order is not None:
            return valid[np.sort(order[order < m][:n])]
        return valid[np.sort(rng.choice(m, n, replace=False))]
    return valid[np.arange(n) % m]


def _pca_normals(nb, qp):
    """Normals [q, 3] from neighbours nb [q, k, 3] (float64) of query points qp [q, 3]."""
    centred = nb - nb.mean(axis=1, keepdims=True)
    cov = np.einsum("qki,qkj->qij", centred, centred) / nb.shape[1]
    ok = np.trace(cov, axis1=1, axis2=2) > 0
    _, vecs = np.linalg.eigh(np.where(ok[:, None, None], cov, np.eye(3)))
    n = vecs[:, :, 0]  # eigenvalues ascending
    n = np.where((np.sum(n * qp, axis=1) > 0)[:, None], -n, n)
    n[~ok] = 0
    return n


def _sq_dists(cand, q):
    """float32 |c - q|^2 [len(q), len(c)], summed x then y then z: cand [3, M], q [3, Q]."""
    d2 = (cand[0][None] - q[0][:, None]) ** 2
    d2 += (cand[1][None] - q[1][:, None]) ** 2
    d2 += (cand[2][None] - q[2][:, None]) ** 2
    return d2


def _brute_knn(p, queries, neighbours, k, chunk=128):
    """Neighbour pixel indices [Q, k] by brute force over `neighbours` (chunks that fit the CPU
    caches: one 512-query chunk over 17k candidates is several times slower than four of 128)."""
    nbr = torch.from_numpy(np.asarray(neighbours, dtype=np.int64))
    cand = p[:, nbr]
    out = []
    for s in range(0, len(queries), chunk):
        q = p[:, torch.from_numpy(np.asarray(queries[s:s + chunk], dtype=np.int64))]
        out.append(nbr[torch.topk(_sq_dists(cand, q), k, dim=1, largest=False).indices])
    return torch.cat(out).numpy()


def _window_knn(points, queries, shape, k, fx, fy, radius=8):
    """The k nearest valid pixels of each query among the (2r+1)^2 window around it, and
    whether that is provably the exact answer over the whole image.

    A point within distance d of q (depth z, |x| and |y|) projects at most
    f d (z + |x|) / (z (z - d)) pixels away (pinhole geometry), so when that bound for the k-th
    distance stays below the window radius (less a pixel of margin), no pixel outside the
    window can be nearer: the same neighbours as a brute force, far cheaper."""
    h, w = shape
    qv, qu = np.divmod(np.asarray(queries, dtype=np.int64), w)
    off = np.arange(-radius, radius + 1)
    dv, du = [a.reshape(-1) for a in np.meshgrid(off, off, indexing="ij")]
    v, u = qv[:, None] + dv[None], qu[:, None] + du[None]
    inside = (v >= 0) & (v < h) & (u >= 0) & (u < w)
    pix = np.where(inside, v * w + u, 0)
    cand = points[:, pix]  # [3, Q, W]
    q = points[:, queries][:, :, None]
    d2 = ((cand[0] - q[0]) ** 2 + (cand[1] - q[1]) ** 2 + (cand[2] - q[2]) ** 2).astype(np.float32)
    d2[~inside | (cand[2] <= 0)] = np.inf
    part = np.argpartition(d2, k - 1, axis=1)[:, :k]
    dk = np.sqrt(np.take_along_axis(d2, part, axis=1).max(axis=1).astype(np.float64))
    z, x, y = [points[i, queries].astype(np.float64) for i in (2, 0, 1)]
    with np.errstate(divide="ignore", invalid="ignore"):
        reach = np.maximum(fx * (z + np.abs(x)), fy * (z + np.abs(y))) * dk / (z * (z - dk))
    exact = np.isfinite(dk) & (z > dk) & (reach < radius - 1)
    return np.take_along_axis(pix, part, axis=1), exact


def knn_normals(points, queries, neighbours, k=KNN, shape=None, K=None):
    """Normals [3, Q] (float32) of the query pixels, from their k nearest among `neighbours`.

    points [3, P] point image; queries, neighbours: pixel indices (neighbours may repeat).
    With the image shape and K, `neighbours` must be every valid pixel (the full cloud): each
    query is answered from a pixel window when that provably gives the exact neighbours, and by
    brute force otherwise."""
    queries = np.asarray(queries, dtype=np.int64)
    out = np.zeros((3, len(queries)), dtype=np.float32)
    k = min(k, len(neighbours))
    valid_q = points[2, queries] > 0
    if k < 3 or not valid_q.any():
        return out
    p = torch.from_numpy(points)
    idx = np.zeros((len(queries), k), dtype=np.int64)
    pending = np.flatnonzero(valid_q)
    if shape is not None:
        fx, fy, _, _ = intrinsics(K)
        win, exact = _window_knn(points, queries[pending], shape, k, float(fx), float(fy))
        idx[pending[exact]] = win[exact]
        pending = pending[~exact]
    if len(pending):
        idx[pending] = _brute_knn(p, queries[pending], neighbours, k)
    nb = points[:, idx].astype(np.float64).transpose(1, 2, 0)  # [Q, k, 3]
    n = _pca_normals(nb, points[:, queries].astype(np.float64).T)
    n[~valid_q] = 0
    return n.T.astype(np.float32)


def preprocess(rgb_hwc, depth_raw, K, units_per_metre, input_spec, num_points, rng, order=None):
    """One frame -> dict(rgb [3, H, W] f32, cloud [9, N] f32, choose [N] i64, points [3, HW],
    valid_points M, usable); rgb_hwc is H x W x 3 uint8 in R, G, B order."""
    z = depth_to_metres(depth_raw, units_per_metre)
    points = backproject(z, K)
    valid = np.flatnonzero(points[2] > 0)
    out = {"valid_points": len(valid), "usable": len(valid) >= input_spec["min_points"]}
    image = np.asarray(rgb_hwc, dtype=np.float32).reshape(-1, 3)
    if input_spec["channel_order"] == "bgr":
        image = image[:, ::-1]
    h, w = z.shape
    out["rgb"] = np.ascontiguousarray(image.T.reshape(3, h, w))
    out["points"] = points
    if len(valid) == 0:
        out["usable"] = False
        return out
    choose = sample(valid, num_points, rng, order)
    if input_spec["normals"] == "sampled":
        normals = knn_normals(points, choose, choose)
    else:
        normals = knn_normals(points, choose, valid, shape=z.shape, K=K)
    colour = out["rgb"].reshape(3, -1)[:, choose]
    out["cloud"] = np.concatenate([points[:, choose], colour, normals]).astype(np.float32)
    out["choose"] = choose.astype(np.int64)
    return out
