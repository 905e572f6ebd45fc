"""The pvn3d-vk model file (docs/model-format.md): safetensors with the weights under their
official keys and the metadata that interprets them. Written by the converter and make_golden.py;
read back here for tests (the C++ reader in host/ is the one applications use).
"""

import functools
import json
import math

import numpy as np

from . import config as cfg
from . import safetensors_io

FORMAT = "pvn3d-vk-model"
FORMAT_VERSION = "1"
METADATA_KEYS = ("format", "format_version", "config", "classes", "objects", "input", "voting",
                 "source")

# Per-dataset conventions of the official code (docs/pvn3d-notes.md 5.4).
PRESETS = {
    "ycb": {"input": {"channel_order": "rgb", "fill_depth_holes": True, "normals": "full_cloud",
                      "min_points": 400},
            "voting": {"bandwidth": 0.08, "use_center_filter": True, "refine_mask": True}},
    "linemod": {"input": {"channel_order": "bgr", "fill_depth_holes": False, "normals": "sampled",
                          "min_points": 400},
                "voting": {"bandwidth": 0.08, "use_center_filter": False, "refine_mask": False}},
}


@functools.lru_cache(maxsize=8)
def _expected_shapes(config_json):
    import torch  # the model defines the keys; torch is only needed here
    from .model import PVN3D
    with torch.no_grad():
        m = PVN3D(cfg.from_json(config_json))
    return tuple((k, tuple(v.shape)) for k, v in m.inference_state_dict().items())


def expected_shapes(c):
    """Official key -> shape of every tensor a model file of configuration `c` holds, in order."""
    return dict(_expected_shapes(cfg.to_json(c)))


def tensor_problems(c, tensors):
    """Every missing, unexpected, mis-shaped or non-finite tensor, one line each."""
    want = expected_shapes(c)
    problems = []
    for key, shape in want.items():
        if key not in tensors:
            problems.append(f"missing {key} {list(shape)}")
        elif tuple(tensors[key].shape) != shape:
            problems.append(f"shape of {key} is {list(tensors[key].shape)}, expected {list(shape)}")
        elif not np.all(np.isfinite(np.asarray(tensors[key], dtype=np.float64))):
            problems.append(f"{key} holds a NaN or infinite value")
    problems += [f"unexpected {k} {list(tensors[k].shape)}" for k in tensors if k not in want]
    return problems


def _points(rows, n, what):
    a = np.asarray(rows, dtype=np.float64)
    if a.shape != (n, 3) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be {n} finite [x, y, z] rows, got shape {list(a.shape)}")
    return a


MAX_OBJECT_SIZE = 10.0  # metres (host/model_file.h kMaxObjectSize)


def object_problems(c, classes, objects):
    problems = []
    if (not isinstance(classes, list) or len(classes) != c["num_classes"]
            or not all(isinstance(n, str) and n for n in classes)):
        problems.append(f"classes must be {c['num_classes']} names (background first)")
    if not isinstance(objects, list) or len(objects) != c["num_classes"] - 1:
        problems.append(f"objects must list {c['num_classes'] - 1} objects")
        return problems
    for i, o in enumerate(objects):
        what = f"object {i + 1} ({o.get('name', '?') if isinstance(o, dict) else '?'})"
        try:
            if not isinstance(o, dict):
                raise ValueError("is not an object")
            _points(o["keypoints"], c["num_keypoints"], "keypoints")
            corners = _points(o["corners"], 8, "corners")
            center = _points([o["center"]], 1, "center")[0]
            if not np.allclose(center, corners.mean(axis=0), atol=1e-6):
                raise ValueError("center is not the mean of the corners")
            for k in ("radius", "diameter"):
                v = o[k]
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                        or v <= 0:
                    raise ValueError(f"{k} must be a positive number")
            # The C++ reader's limits (host/model_file.h): objects of at most 10 m radius, their
            # keypoints and corners within twice the diameter of the centre.
            if o["radius"] > MAX_OBJECT_SIZE or o["diameter"] > 2 * MAX_OBJECT_SIZE:
                raise ValueError(f"radius {o['radius']} m / diameter {o['diameter']} m: larger "
                                 f"than a {MAX_OBJECT_SIZE:g} m object (millimetres given as "
                                 "metres?)")
            far = max(float(np.linalg.norm(np.asarray(p) - center))
                      for p in list(o["keypoints"]) + list(o["corners"]))
            if far > 2 * o["diameter"]:
                raise ValueError(f"a keypoint or corner lies {far:.4g} m from the centre, more "
                                 f"than twice the diameter {o['diameter']:.4g} m")
            if not isinstance(o["symmetric"], bool):
                raise ValueError("symmetric must be true or false")
            if "surface" in o:
                _check_surface(o["surface"], center, o["diameter"])
            if isinstance(classes, list) and i + 1 < len(classes) and o["name"] != classes[i + 1]:
                raise ValueError(f"name differs from classes[{i + 1}]")
        except KeyError as e:
            problems.append(f"{what}: missing field {e}")
        except ValueError as e:
            problems.append(f"{what}: {e}")
    return problems


MAX_SURFACE_POINTS = 4096  # host/model_file.h kMaxSurfacePointsInFile


def _check_surface(sf, center, diameter):
    """The C++ reader's rules for an object's optional `surface` entry."""
    if not isinstance(sf, dict):
        raise ValueError("surface must be an object")
    pts = np.asarray(sf["points"], dtype=np.float64)
    nrm = np.asarray(sf["normals"], dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1:] != (3,) or nrm.shape != pts.shape:
        raise ValueError("surface points and normals must be lists of the same number of "
                         "[x, y, z] rows")
    if len(pts) > MAX_SURFACE_POINTS:
        raise ValueError(f"surface holds {len(pts)} points, more than {MAX_SURFACE_POINTS}")
    if not (np.all(np.isfinite(pts)) and np.all(np.isfinite(nrm))):
        raise ValueError("surface points and normals must be finite")
    if len(pts) and np.abs(np.linalg.norm(nrm, axis=1) - 1).max() > 1e-3:
        raise ValueError("surface normals must have length 1")
    if len(pts) and np.linalg.norm(pts - center, axis=1).max() > 2 * diameter:
        raise ValueError("a surface point lies more than twice the diameter from the centre")
    area = sf["area"]
    if isinstance(area, bool) or not isinstance(area, (int, float)) or not \
            0 < area <= 1000 * diameter ** 2:
        raise ValueError("surface.area must be positive and at most 1000 x diameter^2")


def make_object(name, keypoints, corners, radius=None, diameter=None, symmetric=False,
                surface=None):
    """An `objects` entry. radius and diameter default to the corner box's half diagonal and
    diagonal (how gen_obj_info.py defines the radius; docs/pvn3d-notes.md 6.5). `surface`:
    {"area", "points", "normals"} as `pvn3d object-info` prints it, or None."""
    corners = _points(corners, 8, f"{name}: corners")
    diagonal = float(np.linalg.norm(corners.max(axis=0) - corners.min(axis=0)))
    o = {"name": name, "keypoints": np.asarray(keypoints, dtype=np.float64).tolist(),
         "corners": corners.tolist(), "center": corners.mean(axis=0).tolist(),
         "radius": float(diagonal / 2 if radius is None else radius),
         "diameter": float(diagonal if diameter is None else diameter),
         "symmetric": bool(symmetric)}
    if surface is not None:
        o["surface"] = {"area": float(surface["area"]),
                        "points": np.asarray(surface["points"], dtype=np.float64).tolist(),
                        "normals": np.asarray(surface["normals"], dtype=np.float64).tolist()}
    return o


def write(path, c, tensors, classes, objects, dataset="ycb", source="", input_overrides=None,
          voting=None):
    """Writes a model file; refuses (ValueError listing every problem) tensors or objects that do
    not fit `c`. tensors: official key -> array (float32 on disk, in the official key order).
    voting: the dataset preset's unless given."""
    arrays = {k: np.asarray(v.detach().cpu().numpy() if hasattr(v, "detach") else v)
              for k, v in tensors.items()}
    problems = tensor_problems(c, arrays) + object_problems(c, classes, objects)
    if problems:
        raise ValueError("model does not fit the configuration:\n  " + "\n  ".join(problems))
    preset = PRESETS[dataset]
    metadata = {
        "format": FORMAT, "format_version": FORMAT_VERSION, "config": cfg.to_json(c),
        "classes": json.dumps(classes), "objects": json.dumps(objects),
        "input": json.dumps({**preset["input"], **(input_overrides or {})}),
        "voting": json.dumps(voting or preset["voting"]), "source": source,
    }
    ordered = {k: arrays[k].astype(np.float32) for k in expected_shapes(c)}
    safetensors_io.save(path, ordered, metadata)


def read(path):
    """(config, tensors, metadata with the JSON fields parsed); ValueError on any problem."""
    tensors, meta = safetensors_io.load(path)
    missing = [k for k in METADATA_KEYS if k not in meta]
    if missing:
        raise ValueError(f"{path}: missing metadata {', '.join(missing)}")
    if meta["format"] != FORMAT or meta["format_version"] != FORMAT_VERSION:
        raise ValueError(f"{path}: not a {FORMAT} version {FORMAT_VERSION} file")
    parsed = dict(meta)
    for k in ("config", "classes", "objects", "input", "voting"):
        try:
            parsed[k] = json.loads(meta[k])
        except json.JSONDecodeError as e:
            raise ValueError(f"{path}: metadata {k} is not JSON ({e})") from None
    c = cfg.from_json(parsed["config"])
    bad = [k for k, v in tensors.items() if v.dtype != np.float32]
    problems = [f"{k} is not F32" for k in bad] + tensor_problems(c, tensors)
    problems += object_problems(c, parsed["classes"], parsed["objects"])
    if problems:
        raise ValueError(f"{path}:\n  " + "\n  ".join(problems))
    return c, tensors, parsed
