"""Reading a BOP-format dataset (what `pvn3d synth` writes and host/eval/bop_dataset.cpp reads).

Only what training and the reference evaluation need: the frames of a split with their camera,
ground-truth poses and visible masks, and the object models. Units are converted at the edge, as
the C++ reader does: poses and model points in metres; depth stays raw (with its per-frame
depth_scale in mm per unit) so the preprocessing can apply the C++ depth rule itself.
"""

import json
import os

import numpy as np
from PIL import Image


def _read_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def read_png(path):
    """An image as a numpy array: H x W x 3 uint8 for colour, H x W (int) for 16-bit depth/masks."""
    with Image.open(path) as im:
        if im.mode in ("I", "I;16", "I;16B", "I;16L"):
            return np.asarray(im, dtype=np.int64)
        if im.mode in ("L", "1"):
            return np.asarray(im.convert("L"))
        return np.asarray(im.convert("RGB"))


def read_ply_vertices(path):
    """Vertex positions [V, 3] (float64, the file's units) of an ascii or binary little-endian PLY.

    Other elements (faces) are ignored; they follow the vertices, so reading stops there."""
    types = {"char": "i1", "uchar": "u1", "int8": "i1", "uint8": "u1", "short": "<i2",
             "ushort": "<u2", "int16": "<i2", "uint16": "<u2", "int": "<i4", "uint": "<u4",
             "int32": "<i4", "uint32": "<u4", "float": "<f4", "float32": "<f4",
             "double": "<f8", "float64": "<f8"}
    with open(path, "rb") as f:
        if f.readline().strip() != b"ply":
            raise ValueError(f"{path}: not a PLY file")
        fmt, count, props, element = None, 0, [], None
        while True:
            line = f.readline()
            if not line:
                raise ValueError(f"{path}: no end_header")
            words = line.decode("ascii", "replace").split()
            if not words:
                continue
            if words[0] == "format":
                fmt = words[1]
            elif words[0] == "element":
                element = words[1]
                if element == "vertex":
                    count = int(words[2])
            elif words[0] == "property" and element == "vertex":
                if words[1] == "list":
                    raise ValueError(f"{path}: list properties on vertices are not supported")
                props.append((words[2], types[words[1]]))
            elif words[0] == "end_header":
                break
        names = [p[0] for p in props]
        if fmt == "ascii":
            rows = [f.readline().split() for _ in range(count)]
            a = np.asarray(rows, dtype=np.float64)
            return a[:, [names.index(k) for k in ("x", "y", "z")]]
        if fmt != "binary_little_endian":
            raise ValueError(f"{path}: PLY format {fmt} is not supported")
        data = np.frombuffer(f.read(count * np.dtype(props).itemsize), dtype=np.dtype(props))
        return np.stack([data[k].astype(np.float64) for k in ("x", "y", "z")], axis=1)


class Frame:
    """One image of a scene: paths, K [3, 3], depth_scale (mm per raw unit), ground truth."""

    def __init__(self, scene_dir, im_id, camera, gt, gt_info):
        self.scene_dir, self.im_id = scene_dir, im_id
        self.scene_id = int(os.path.basename(scene_dir))
        self.K = np.asarray(camera["cam_K"], dtype=np.float64).reshape(3, 3)
        self.depth_scale = float(camera.get("depth_scale", 1.0))
        # Ground truth: obj_id, R [3, 3], t [3] metres, visib_fract (1 when unknown).
        self.gt = []
        for g, entry in enumerate(gt):
            info = gt_info[g] if gt_info is not None else {}
            self.gt.append({"obj_id": int(entry["obj_id"]),
                            "R": np.asarray(entry["cam_R_m2c"], dtype=np.float64).reshape(3, 3),
                            "t": np.asarray(entry["cam_t_m2c"], dtype=np.float64) / 1000.0,
                            "visib_fract": float(info.get("visib_fract", 1.0))})

    def _image(self, folder, exts=(".png", ".jpg")):
        for ext in exts:
            p = os.path.join(self.scene_dir, folder, f"{self.im_id:06d}{ext}")
            if os.path.exists(p):
                return p
        raise FileNotFoundError(os.path.join(self.scene_dir, folder, f"{self.im_id:06d}.png"))

    def rgb(self):
        return read_png(self._image("rgb"))

    def depth_raw(self):
        return read_png(self._image("depth", (".png",)))

    def label_image(self):
        """H x W int: the obj_id of the instance visible at each pixel (mask_visib), 0 elsewhere.

        Instance g's mask is mask_visib/{im:06d}_{g:06d}.png; visible masks do not overlap. A
        frame without instances (an empty table, clutter only) is background everywhere."""
        labels, inst = None, None
        if not self.gt:
            shape = self.depth_raw().shape
            return np.zeros(shape, dtype=np.int64), np.full(shape, -1, dtype=np.int64)
        for g, entry in enumerate(self.gt):
            m = read_png(os.path.join(self.scene_dir, "mask_visib",
                                      f"{self.im_id:06d}_{g:06d}.png")) > 0
            if labels is None:
                labels = np.zeros(m.shape, dtype=np.int64)
                inst = np.full(m.shape, -1, dtype=np.int64)
            labels[m] = entry["obj_id"]
            inst[m] = g
        return labels, inst


class Dataset:
    """A BOP dataset root: models/ (or models_eval/) and split/<scene>/ folders."""

    def __init__(self, root, split="test"):
        self.root, self.split = root, split
        split_dir = os.path.join(root, split)
        if not os.path.isdir(split_dir):
            raise FileNotFoundError(f"{split_dir}: no such split folder")
        self.frames = []
        for scene in sorted(os.listdir(split_dir)):
            d = os.path.join(split_dir, scene)
            if not os.path.isdir(d):
                continue
            cams = _read_json(os.path.join(d, "scene_camera.json"))
            gts = _read_json(os.path.join(d, "scene_gt.json"))
            info_path = os.path.join(d, "scene_gt_info.json")
            infos = _read_json(info_path) if os.path.exists(info_path) else {}
            for key in sorted(gts, key=int):
                self.frames.append(Frame(d, int(key), cams[key], gts[key], infos.get(key)))
        models = os.path.join(root, "models_eval")
        self.models_dir = models if os.path.isdir(models) else os.path.join(root, "models")
        self.models_info = {int(k): v for k, v in
                            _read_json(os.path.join(self.models_dir, "models_info.json")).items()}

    def model_path(self, obj_id):
        return os.path.join(self.models_dir, f"obj_{obj_id:06d}.ply")

    def model_points(self, obj_id):
        """The model's vertices in metres (the points ADD and ADD-S average over)."""
        return read_ply_vertices(self.model_path(obj_id)) / 1000.0

    def symmetric_ids(self):
        """Objects with symmetries in models_info.json (`pvn3d eval --symmetric models_info`)."""
        return sorted(i for i, v in self.models_info.items()
                      if v.get("symmetries_continuous") or v.get("symmetries_discrete"))

    def diameter(self, obj_id):
        return float(self.models_info[obj_id]["diameter"]) / 1000.0
