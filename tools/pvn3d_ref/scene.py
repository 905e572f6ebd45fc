"""A deterministic synthetic RGB-D frame for golden files: a table, a wall and three boxes.

The frame is ray-cast (not sampled at random in space), so the inputs relate the way real ones do:
every point is the back-projection of its `choose` pixel, its colour is that pixel's colour, its
normal is its surface's normal facing the camera, and the points are in raster order
(docs/pvn3d-notes.md 3.5).
The camera is fx = fy = 2 W, so the view is 0.25 m wide at 0.5 m whatever the image size: a
cloud about 0.2-0.3 m across, which the tiny configuration's radii (0.02-0.2 m) are sized for.
Textures are functions of the surface position, so every resolution sees the same scene.
"""

import numpy as np

# (centre [m], half sizes [m], yaw [rad], base colour 0-255); camera frame: x right, y down, z ahead.
BOXES = (
    ((-0.05, 0.02, 0.50), (0.025, 0.03, 0.02), 0.5, (200, 40, 40)),
    ((0.04, 0.03, 0.52), (0.03, 0.02, 0.025), -0.3, (40, 180, 60)),
    ((0.00, -0.03, 0.56), (0.02, 0.025, 0.02), 1.1, (50, 70, 210)),
)
TABLE = (np.array([0.0, -0.8, -0.6]), np.array([0.0, 0.06, 0.58]))  # normal, a point on it
WALL_Z = 0.62
HOLE_FRACTION = 0.08  # depth pixels dropped at random, as a sensor loses some
# Relative depth noise (1 sigma; 0.5 mm at 0.5 m). Besides realism it breaks the pixel grid's
# exact symmetries, which would otherwise make exact distance ties for FPS and ball query.
DEPTH_NOISE = 1e-3


def _rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def intrinsics(height, width):
    return {"fx": 2.0 * width, "fy": 2.0 * width, "cx": (width - 1) / 2, "cy": (height - 1) / 2}


def _texture(p, base, freq):
    """A colour pattern of the surface position (0-255, integers, like an 8-bit image)."""
    wave = np.sin(freq * p[..., 0]) * np.cos(freq * 0.7 * p[..., 1] + 1.3 * p[..., 2] * freq)
    rgb = np.asarray(base, dtype=np.float64)[None] + 45.0 * wave[:, None] * np.array([[1, -0.5, 0.7]])
    return np.clip(np.round(rgb), 0, 255)


def _ray_box(dirs, centre, half, yaw):
    """Entry distance t (inf if missed) and the outward face normal (camera frame) per ray."""
    r = _rot_y(yaw)
    o = r.T @ (-np.asarray(centre))  # the camera origin in the box frame
    d = dirs @ r  # rows: r^T dir
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-np.asarray(half) - o) / d
        t2 = (np.asarray(half) - o) / d
    tmin, tmax = np.minimum(t1, t2), np.maximum(t1, t2)
    t_in, axis = tmin.max(axis=1), tmin.argmax(axis=1)
    hit = (t_in <= tmax.min(axis=1)) & (t_in > 0)
    normal = np.zeros_like(dirs)
    normal[np.arange(len(dirs)), axis] = -np.sign(d[np.arange(len(dirs)), axis])
    return np.where(hit, t_in, np.inf), normal @ r.T


def render(height, width):
    """Per pixel (row-major): depth-ray distance t, point, normal, colour, valid mask."""
    k = intrinsics(height, width)
    v, u = np.mgrid[0:height, 0:width]
    dirs = np.stack([(u - k["cx"]) / k["fx"], (v - k["cy"]) / k["fy"], np.ones_like(u, float)], -1)
    dirs = dirs.reshape(-1, 3)
    n_t, p_t = TABLE
    t_table = np.where(dirs @ n_t < 0, (n_t @ p_t) / (dirs @ n_t), np.inf)
    t_table = np.where(t_table > 0, t_table, np.inf)
    t_wall = WALL_Z / dirs[:, 2]
    best_t = np.minimum(t_table, t_wall)
    normal = np.where((t_table < t_wall)[:, None], n_t / np.linalg.norm(n_t), [[0.0, 0.0, -1.0]])
    label = np.zeros(len(dirs), dtype=np.int64)
    for i, (c, h, yaw, _) in enumerate(BOXES):
        t, nb = _ray_box(dirs, c, h, yaw)
        closer = t < best_t
        best_t = np.where(closer, t, best_t)
        normal = np.where(closer[:, None], nb, normal)
        label = np.where(closer, i + 1, label)
    points = dirs * best_t[:, None]
    colour = _texture(points, (150, 130, 110), 120.0)
    colour = np.where((points[:, 2] >= WALL_Z - 1e-9)[:, None], _texture(points, (90, 90, 100), 60.0),
                      colour)
    for i, (c, h, yaw, base) in enumerate(BOXES):
        local = (points - np.asarray(c)) @ _rot_y(yaw)
        colour = np.where((label == i + 1)[:, None], _texture(local, base, 250.0), colour)
    return points, normal, colour, label


def frame(height, width, num_points, seed):
    """(rgb [3, H, W], cloud [9, N], choose [N], labels [N]) as float32 / int64 numpy arrays.

    N points are drawn from the valid pixels as the official code does (docs/pvn3d-notes.md 3.5):
    a random subset kept in ascending pixel order when there are more, the indices wrapped when
    there are fewer.
    """
    rng = np.random.RandomState(seed)
    points, normal, colour, label = render(height, width)
    points = points * (1.0 + DEPTH_NOISE * rng.standard_normal(len(points)))[:, None]
    valid = np.flatnonzero(rng.uniform(size=len(points)) >= HOLE_FRACTION)
    if len(valid) > num_points:
        keep = np.zeros(len(valid), dtype=bool)
        keep[:num_points] = True
        rng.shuffle(keep)
        choose = valid[keep]
    else:
        choose = np.resize(valid, num_points)  # 0, 1, ..., M-1, 0, 1, ...
    rgb = colour.reshape(height, width, 3).transpose(2, 0, 1)
    cloud = np.concatenate([points[choose], colour[choose], normal[choose]], axis=1).T
    return (rgb.astype(np.float32), np.ascontiguousarray(cloud, dtype=np.float32),
            choose.astype(np.int64), label[choose])


def objects():
    """Metadata for the three boxes as model-file objects (keypoints: 8 surface points)."""
    from .model_file import make_object
    out = []
    rng = np.random.RandomState(7)
    for i, (_, h, _, _) in enumerate(BOXES):
        h = np.asarray(h)
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
        kps = rng.uniform(-1, 1, size=(8, 3)) * h
        face = rng.randint(0, 3, size=8)
        kps[np.arange(8), face] = np.sign(kps[np.arange(8), face]) * h[face]
        out.append(make_object(f"box_{i + 1}", kps, corners, symmetric=(i == 2)))
    return out
