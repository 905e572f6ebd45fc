"""Official PVN3D checkpoints (`*.pth.tar`) and object files -> model file parts.

The checkpoint layout is described in docs/pvn3d-notes.md section 5.1.

A checkpoint is `torch.save` of {"epoch", "it", "best_prec", "model_state", "optimizer_state"}.
It is loaded with torch.load(weights_only=True), so a file cannot run code while we read it (with
a fallback of the same strictness for torch 1.13, which cannot parse floats that way: safe_load).
"""

import hashlib
import os

import numpy as np
import torch

from . import model_file, safe_load
from .model import is_unused_key


class CheckpointError(ValueError):
    """A checkpoint or object file that cannot be converted; the message lists every problem."""


def load_model_state(path):
    """The float tensors of the checkpoint's model_state, as official keys -> float32 tensors.

    Strips a leading "module." (DataParallel), drops num_batches_tracked and the never-used fc,
    final_seg and classifier (whatever their shapes). Returns (state, notes) where notes says
    what was dropped or renamed.
    """
    try:
        ckpt, note = safe_load.load(path)
    except OSError as e:
        raise CheckpointError(f"{path}: {e}") from None
    except Exception as e:  # pickle errors come in many types; all mean "cannot read safely"
        raise CheckpointError(f"{path}: refused: it holds more than tensors and plain data, or is "
                              f"not a checkpoint ({type(e).__name__}: {e})") from None
    notes = [note] if note else []
    if isinstance(ckpt, dict) and "model_state" in ckpt:
        state = ckpt["model_state"]
    elif isinstance(ckpt, dict) and ckpt and all(torch.is_tensor(v) for v in ckpt.values()):
        state = ckpt
        notes.append("the file is a bare state_dict (no 'model_state' entry)")
    else:
        keys = sorted(map(str, ckpt)) if isinstance(ckpt, dict) else type(ckpt).__name__
        raise CheckpointError(f"{path}: no 'model_state' in the checkpoint (found {keys})")
    if not isinstance(state, dict):
        raise CheckpointError(f"{path}: model_state is a {type(state).__name__}, not a dict")
    out, problems, dropped, stripped = {}, [], [], 0
    for key, value in state.items():
        name = str(key)
        if name.startswith("module."):
            name, stripped = name[len("module."):], stripped + 1
        if is_unused_key(name):
            dropped.append(name)
            continue
        if not torch.is_tensor(value) or not value.is_floating_point():
            what = value.dtype if torch.is_tensor(value) else type(value).__name__
            problems.append(f"{name} is {what}, not a float tensor")
            continue
        if name in out:
            problems.append(f"{name} appears twice (with and without 'module.')")
        out[name] = value.detach().to(torch.float32).contiguous()
    if problems:
        raise CheckpointError(f"{path}:\n  " + "\n  ".join(problems))
    if stripped:
        notes.append(f"stripped 'module.' from {stripped} keys")
    if dropped:
        notes.append(f"dropped {len(dropped)} unused tensors (fc, final_seg, classifier, "
                     "num_batches_tracked)")
    return out, notes


def check_state(c, state, path="checkpoint"):
    """Raises CheckpointError listing every missing, unexpected or mis-shaped key for config c."""
    problems = model_file.tensor_problems(c, {k: v.numpy() for k, v in state.items()})
    if problems:
        raise CheckpointError(f"{path} does not fit the '{c['name']}' configuration with "
                              f"{c['num_classes']} classes ({len(problems)} problems):\n  "
                              + "\n  ".join(problems))


def _read_points(path, rows=None):
    try:
        a = np.loadtxt(path, dtype=np.float64, ndmin=2)
    except (OSError, ValueError) as e:
        raise CheckpointError(f"{path}: {e}") from None
    if a.shape[1:] != (3,) or (rows is not None and a.shape[0] != rows):
        want = f"{rows} x 3" if rows is not None else "N x 3"
        raise CheckpointError(f"{path}: {a.shape[0]} x {a.shape[1]} numbers, expected {want}")
    if not np.all(np.isfinite(a)):
        raise CheckpointError(f"{path}: holds a NaN or infinite number")
    return a


def _read_scalars(path, count, what):
    try:
        a = np.loadtxt(path, dtype=np.float64, ndmin=1).reshape(-1)
    except (OSError, ValueError) as e:
        raise CheckpointError(f"{path}: {e}") from None
    if a.size != count:
        raise CheckpointError(f"{path}: {a.size} {what} values for {count} objects")
    if not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise CheckpointError(f"{path}: every {what} must be a positive finite number (metres)")
    return a


def read_classes(path):
    """Object names, one per line (the official classes.txt; no background line)."""
    with open(path, encoding="utf-8") as f:
        names = [line.strip() for line in f if line.strip()]
    if not names:
        raise CheckpointError(f"{path}: no class names")
    if len(set(names)) != len(names):
        raise CheckpointError(f"{path}: repeated class names")
    return names


def read_objects(names, keypoints_dir, num_keypoints, keypoints_file="farthest.txt",
                 radius_file=None, diameter_file=None, symmetric=()):
    """The model file's `objects`: keypoints_dir/{name}/{farthest,corners}.txt per class, radius
    and diameter files with one value per object (default: from the corner box), symmetric class
    ids (1-based, background = 0, as the official ycb_sym_cls_ids)."""
    bad = [i for i in symmetric if not 1 <= i <= len(names)]
    if bad:
        raise CheckpointError(f"symmetric class ids {bad} are not in 1..{len(names)}")
    radii = _read_scalars(radius_file, len(names), "radius") if radius_file else None
    diameters = _read_scalars(diameter_file, len(names), "diameter") if diameter_file else None
    objects = []
    for i, name in enumerate(names):
        d = os.path.join(keypoints_dir, name)
        kps = _read_points(os.path.join(d, keypoints_file), num_keypoints)
        corners = _read_points(os.path.join(d, "corners.txt"), 8)
        objects.append(model_file.make_object(
            name, kps, corners, None if radii is None else radii[i],
            None if diameters is None else diameters[i], (i + 1) in symmetric))
    return objects


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()
