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

from . import config as cfg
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


# At most this many problems are listed; a checkpoint of another configuration has hundreds.
MAX_LISTED_PROBLEMS = 20


def guess_configuration(state):
    """(name, num_classes) of the named configuration the state fits, or None.

    The class count comes from the segmentation head's last layer (SEG_layer.3: [classes, ...])."""
    seg = state.get("SEG_layer.3.conv.weight")
    if seg is None or seg.dim() < 1:
        return None
    classes = int(seg.shape[0])
    arrays = {k: v.numpy() for k, v in state.items()}
    for name in cfg.NAMED:
        try:
            c = cfg.named(name, classes)
        except ValueError:
            continue
        shape_problems = [p for p in model_file.tensor_problems(c, arrays)
                          if not p.endswith("holds a NaN or infinite value")]
        if not shape_problems:
            return name, classes
    return None


def check_state(c, state, path="checkpoint"):
    """Raises CheckpointError for every missing, unexpected or mis-shaped key for config c: the
    first MAX_LISTED_PROBLEMS of them, and which named configuration the checkpoint fits when it
    fits one (a wrong --config or --classes makes hundreds of lines otherwise)."""
    problems = model_file.tensor_problems(c, {k: v.numpy() for k, v in state.items()})
    if not problems:
        return
    hint = ""
    guess = guess_configuration(state)
    if guess and guess != (c["name"], c["num_classes"]):
        name, classes = guess
        if name != c["name"]:
            hint = f"\n  the checkpoint fits the '{name}' configuration: pass --config {name}"
        else:
            objects = f"{classes - 1} object" + ("" if classes == 2 else "s")
            hint = (f"\n  the checkpoint's heads are for {classes} classes ({objects} and the "
                    f"background), --classes lists {c['num_classes'] - 1} objects: is it the "
                    "classes file of this checkpoint?")
    elif not guess:
        hint = "\n  it fits none of the named configurations (" + ", ".join(cfg.NAMED) + ")"
    listed = problems[:MAX_LISTED_PROBLEMS]
    more = len(problems) - len(listed)
    raise CheckpointError(f"{path} does not fit the '{c['name']}' configuration with "
                          f"{c['num_classes']} classes ({len(problems)} problems):{hint}\n  "
                          + "\n  ".join(listed) + (f"\n  ... and {more} more" if more else ""))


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


# Lines of a classes file that name the background, which the converter adds itself.
BACKGROUND_NAMES = ("background", "__background__", "_background_", "bg")
# Names are printable text without quotes or backslashes (the model file reader refuses others).
MAX_NAME_BYTES = 256


def read_classes(path):
    """Object names, one per line (the official classes.txt; no background line)."""
    with open(path, encoding="utf-8") as f:
        lines = [line.strip() for line in f]
    names = [n for n in lines if n]
    if not names:
        raise CheckpointError(f"{path}: no class names")
    for i, n in enumerate(lines):
        if n.lower() in BACKGROUND_NAMES:
            raise CheckpointError(
                f"{path}: line {i + 1} is '{n}': list the objects only, one a line (the "
                "official classes.txt has no background line; the converter adds it as class 0)")
        bad = [ch for ch in n if ord(ch) < 0x20 or ord(ch) == 0x7F or ch in "\"\\"]
        if bad or len(n.encode("utf-8")) > MAX_NAME_BYTES:
            raise CheckpointError(f"{path}: line {i + 1} {n!r}: names are printable text without "
                                  f"quotes or backslashes, at most {MAX_NAME_BYTES} bytes")
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise CheckpointError(f"{path}: repeated class names {repeated}")
    return names


def parse_symmetric(text, names):
    """--symmetric "13,16" -> ids, validated against the classes (1-based; 0 is the background)."""
    ids = []
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        if not part.isdigit():
            raise CheckpointError(f"--symmetric '{text}': '{part}' is not a class id (1 to "
                                  f"{len(names)}, the line of the class in --classes)")
        ids.append(int(part))
    bad = [i for i in ids if not 1 <= i <= len(names)]
    if bad:
        raise CheckpointError(f"symmetric class ids {bad} are not in 1..{len(names)} (the "
                              f"classes file lists {len(names)} objects; 0 is the background)")
    repeated = sorted({i for i in ids if ids.count(i) > 1})
    if repeated:
        raise CheckpointError(f"--symmetric '{text}': ids {repeated} appear twice")
    return ids


# LineMOD's object ids (its models_info.yml keys, the BOP lm ids) by PVN3D class name.
LINEMOD_IDS = {"ape": 1, "benchvise": 2, "cam": 4, "can": 5, "cat": 6, "driller": 8, "duck": 9,
               "eggbox": 10, "glue": 11, "holepuncher": 12, "iron": 13, "lamp": 14, "phone": 15}


def read_models_info(path):
    """Object id -> diameter in metres from LineMOD's models_info.yml or a BOP models_info.json
    (both in millimetres: {id: {diameter: ..., min_x: ...}})."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise CheckpointError(f"{path}: {e}") from None
    try:
        if path.endswith(".json"):
            import json
            info = json.loads(text)
        else:
            import yaml  # python3-yaml (a dependency of python3-torch)
            info = yaml.safe_load(text)
    except Exception as e:  # yaml and json raise many types; each means "not a models_info"
        raise CheckpointError(f"{path}: not a models_info file ({type(e).__name__}: {e})") from None
    if not isinstance(info, dict):
        raise CheckpointError(f"{path}: not a models_info file (expected id: {{diameter: ...}})")
    out = {}
    for key, entry in info.items():
        try:
            obj_id = int(key)
            d = float(entry["diameter"])
        except (TypeError, ValueError, KeyError):
            raise CheckpointError(f"{path}: entry {key!r} has no numeric diameter") from None
        if not np.isfinite(d) or d <= 0:
            raise CheckpointError(f"{path}: entry {key!r} has diameter {d}")
        out[obj_id] = d / 1000.0  # millimetres
    return out


def diameters_from_models_info(path, names, object_ids=None):
    """One diameter (metres) per class from models_info: object_ids[i] is class i's id there
    (default: LineMOD's ids for LineMOD names, else 1, 2, ... in class order). Returns
    (diameters, note)."""
    info = read_models_info(path)
    if object_ids is None:
        if all(n in LINEMOD_IDS for n in names):
            object_ids, how = [LINEMOD_IDS[n] for n in names], "LineMOD's ids of the class names"
        else:
            object_ids, how = list(range(1, len(names) + 1)), "ids 1.. in class order"
    else:
        how = "--object-ids"
        if len(object_ids) != len(names):
            raise CheckpointError(f"--object-ids lists {len(object_ids)} ids for {len(names)} "
                                  "objects")
    missing = [(n, i) for n, i in zip(names, object_ids) if i not in info]
    if missing:
        raise CheckpointError(f"{path}: no entry for " + ", ".join(f"{n} (id {i})"
                                                                     for n, i in missing))
    diameters = [info[i] for i in object_ids]
    note = (f"diameters from {path} (millimetres, {how}): " +
            ", ".join(f"{n} {d:.4f} m" for n, d in zip(names, diameters)))
    return np.asarray(diameters), note


# Radii above this (metres) look like millimetres: PVN3D's objects are a few cm across.
RADIUS_LOOKS_LIKE_MM = 1.0


def read_objects(names, keypoints_dir, num_keypoints, keypoints_file="farthest.txt",
                 radius_file=None, diameter_file=None, symmetric=(), diameters=None):
    """The model file's `objects` and the notes about them: keypoints_dir/{name}/{farthest,
    corners}.txt per class, radius and diameter files with one value per object (default: from
    the corner box, with a note saying so), or `diameters` (metres) already read, symmetric
    class ids (1-based, background = 0, as the official ycb_sym_cls_ids)."""
    bad = [i for i in symmetric if not 1 <= i <= len(names)]
    if bad:
        raise CheckpointError(f"symmetric class ids {bad} are not in 1..{len(names)}")
    notes = []
    radii = _read_scalars(radius_file, len(names), "radius") if radius_file else None
    if diameters is None and diameter_file:
        diameters = _read_scalars(diameter_file, len(names), "diameter")
    objects = []
    for i, name in enumerate(names):
        d = os.path.join(keypoints_dir, name)
        kps = _read_points(os.path.join(d, keypoints_file), num_keypoints)
        corners = _read_points(os.path.join(d, "corners.txt"), 8)
        objects.append(model_file.make_object(
            name, kps, corners, None if radii is None else radii[i],
            None if diameters is None else diameters[i], (i + 1) in symmetric))
    if radii is None:
        notes.append("no --radius: each radius is half the diagonal of corners.txt's box "
                     "(PVN3D's gen_obj_info.py rule; the official YCB radius.txt differs): " +
                     ", ".join(f"{o['name']} {o['radius']:.4f} m" for o in objects))
    if diameters is None:
        notes.append("no --diameters or --models-info: each diameter is the diagonal of "
                     "corners.txt's box (an upper bound of the true diameter; ADD < 0.1 d "
                     "uses it): " + ", ".join(f"{o['name']} {o['diameter']:.4f} m"
                                              for o in objects))
    for kind in ("radius", "diameter"):
        large = [o["name"] for o in objects if o[kind] > RADIUS_LOOKS_LIKE_MM * (
            1 if kind == "radius" else 2)]
        if large:
            notes.append(f"warning: {kind} of {', '.join(large)} is over "
                         f"{RADIUS_LOOKS_LIKE_MM * (1 if kind == 'radius' else 2):g} m: "
                         "millimetres given as metres? (the values must be metres)")
    if symmetric:
        notes.append("symmetric: " + ", ".join(f"{i} {names[i - 1]}" for i in sorted(symmetric)))
    return objects, notes


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()
