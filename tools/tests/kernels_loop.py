"""The official CUDA kernels' semantics written as plain sequential loops over numpy float32
scalars (each operation rounds to float32), independent of the vectorised reference code."""

import numpy as np

f32 = np.float32


def fps(xyz, npoint):
    """xyz [3, N] -> npoint indices (strict > keeps the lowest index among equal distances)."""
    n = xyz.shape[1]
    pts = [tuple(f32(v) for v in xyz[:, k]) for k in range(n)]
    temp = [f32(1e10)] * n
    idx, old = [0], 0
    for _ in range(1, npoint):
        best, besti = f32(-1), 0
        x1, y1, z1 = pts[old]
        for k in range(n):
            x2, y2, z2 = pts[k]
            mag = x2 * x2 + y2 * y2 + z2 * z2
            if float(mag) <= 1e-3:
                continue
            d = (x2 - x1) * (x2 - x1) + (y2 - y1) * (y2 - y1) + (z2 - z1) * (z2 - z1)
            temp[k] = min(d, temp[k])
            if temp[k] > best:
                best, besti = temp[k], k
        old = besti
        idx.append(old)
    return idx


def ball_query(radius, nsample, xyz, centres):
    r2 = f32(radius) * f32(radius)
    out = []
    for j in range(centres.shape[1]):
        cx, cy, cz = (f32(v) for v in centres[:, j])
        row, cnt = [0] * nsample, 0
        for k in range(xyz.shape[1]):
            if cnt == nsample:
                break
            x, y, z = (f32(v) for v in xyz[:, k])
            d2 = (cx - x) * (cx - x) + (cy - y) * (cy - y) + (cz - z) * (cz - z)
            if d2 < r2:
                if cnt == 0:
                    row = [k] * nsample
                row[cnt] = k
                cnt += 1
        out.append(row)
    return out


def three_nn(unknown, known):
    out_d, out_i = [], []
    for j in range(unknown.shape[1]):
        ux, uy, uz = (f32(v) for v in unknown[:, j])
        best = [np.inf, np.inf, np.inf]
        besti = [0, 0, 0]
        for k in range(known.shape[1]):
            x, y, z = (f32(v) for v in known[:, k])
            d = (ux - x) * (ux - x) + (uy - y) * (uy - y) + (uz - z) * (uz - z)
            if d < best[0]:
                best, besti = [d, best[0], best[1]], [k, besti[0], besti[1]]
            elif d < best[1]:
                best, besti = [best[0], d, best[1]], [besti[0], k, besti[1]]
            elif d < best[2]:
                best[2], besti[2] = d, k
        out_d.append(best)
        out_i.append(besti)
    return np.array(out_d, dtype=np.float32), out_i
