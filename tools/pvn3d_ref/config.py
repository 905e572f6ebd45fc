"""PVN3D network configurations as plain dicts in exactly the JSON of host/network_config.cpp.

A configuration is the dict that `NetworkConfig::to_json()` writes (and `from_json()` reads), so
the `config` entry of a model file means the same thing to Python and C++. `full()` and `tiny()`
repeat the numbers of `NetworkConfig::full()` / `::tiny()`; tools/tests/test_config.py checks them
against the C++ output (tests/tools/config_dump.cpp), so the two cannot drift apart silently.
"""

import copy
import json

_RESNET = {"stem": 64, "widths": [64, 128, 256, 512], "blocks": [3, 4, 6, 3]}
_PSP = {"pool_sizes": [1, 2, 3, 6], "bottleneck": 1024, "up": [256, 64, 64], "embedding": 128}
_FUSION = {"conv2": 256, "conv3": 512, "conv4": 1024}
_HEADS = {"seg": [1024, 512, 128], "kp": [1024, 512, 256], "ctr": [1024, 512, 128]}


def _sa(npoint, *scales):
    return {"npoint": npoint,
            "scales": [{"radius": r, "nsample": n, "mlp": list(m)} for r, n, m in scales]}


def full(num_classes=22):
    """The official sizes (docs/pvn3d-notes.md section 4): 480 x 640, 12288 points, 8 keypoints."""
    c = {
        "name": "full", "height": 480, "width": 640, "num_points": 12288,
        "num_classes": num_classes, "num_keypoints": 8,
        "resnet": copy.deepcopy(_RESNET), "psp": copy.deepcopy(_PSP),
        "pointnet": {
            "input_features": 6,
            "sa": [
                _sa(2048, (0.0175, 16, [16, 16, 32]), (0.025, 32, [32, 32, 64])),
                _sa(1024, (0.025, 16, [64, 64, 128]), (0.05, 32, [64, 96, 128])),
                _sa(512, (0.05, 16, [128, 196, 256]), (0.1, 32, [128, 196, 256])),
                _sa(128, (0.1, 16, [256, 256, 512]), (0.2, 32, [256, 384, 512])),
            ],
            "fp": [[128, 128], [256, 256], [512, 512], [512, 512]],
        },
        "fusion": copy.deepcopy(_FUSION), "heads": copy.deepcopy(_HEADS),
    }
    validate(c)
    return c


def tiny(num_classes=4):
    """The one test configuration: the full structure, a 48 x 64 image, 512 points, narrow layers.

    Its radii suit a cloud about 0.2 m across (the golden scene is built that way).
    """
    c = {
        "name": "tiny", "height": 48, "width": 64, "num_points": 512,
        "num_classes": num_classes, "num_keypoints": 8,
        "resnet": {"stem": 8, "widths": [8, 16, 16, 32], "blocks": [3, 4, 6, 3]},
        "psp": {"pool_sizes": [1, 2, 3, 6], "bottleneck": 64, "up": [32, 16, 16], "embedding": 16},
        "pointnet": {
            "input_features": 6,
            "sa": [
                _sa(128, (0.02, 8, [8, 8, 16]), (0.04, 16, [8, 8, 16])),
                _sa(64, (0.04, 8, [16, 16, 24]), (0.06, 16, [16, 16, 24])),
                _sa(32, (0.06, 8, [24, 24, 32]), (0.1, 16, [24, 32, 32])),
                _sa(16, (0.1, 8, [32, 32, 48]), (0.2, 16, [32, 32, 48])),
            ],
            "fp": [[16, 16], [24, 24], [32, 32], [32, 32]],
        },
        "fusion": {"conv2": 32, "conv3": 64, "conv4": 128},
        "heads": {"seg": [128, 64, 16], "kp": [128, 64, 32], "ctr": [128, 64, 16]},
    }
    validate(c)
    return c


def compact(num_classes=6):
    """The trained default model: the full structure at 120 x 160 with 1024 points and narrow
    layers, small enough to train in about an hour on 2 CPU cores (tools/train.py).

    Radii suit `pvn3d synth` scenes (objects of 0.1-0.25 m seen from 0.5-1.2 m): SA1 samples a
    quarter of the points, about twice the official spacing, so its radii are twice the official.
    """
    c = {
        "name": "compact", "height": 120, "width": 160, "num_points": 1024,
        "num_classes": num_classes, "num_keypoints": 8,
        "resnet": {"stem": 16, "widths": [16, 32, 64, 128], "blocks": [3, 4, 6, 3]},
        "psp": {"pool_sizes": [1, 2, 3, 6], "bottleneck": 128, "up": [64, 32, 16], "embedding": 32},
        "pointnet": {
            "input_features": 6,
            "sa": [
                _sa(256, (0.035, 8, [16, 16, 32]), (0.05, 16, [16, 16, 32])),
                _sa(128, (0.05, 8, [32, 32, 64]), (0.1, 16, [32, 48, 64])),
                _sa(64, (0.1, 8, [64, 64, 128]), (0.2, 16, [64, 64, 128])),
                _sa(16, (0.2, 8, [128, 128, 256]), (0.4, 16, [128, 128, 256])),
            ],
            "fp": [[64, 64], [128, 128], [128, 128], [256, 256]],
        },
        "fusion": {"conv2": 64, "conv3": 128, "conv4": 256},
        "heads": {"seg": [256, 128, 64], "kp": [256, 128, 128], "ctr": [256, 128, 64]},
    }
    validate(c)
    return c


NAMED = {"full": full, "tiny": tiny, "compact": compact}


def named(name, num_classes=None):
    """`full`, `tiny` or `compact`, optionally with another class count (LineMOD models have 2)."""
    if name not in NAMED:
        raise ValueError(f"unknown configuration '{name}' (known: {', '.join(NAMED)})")
    return NAMED[name]() if num_classes is None else NAMED[name](num_classes)


def sa_out_channels(sa):
    """Output width of one SA level: the scales' last MLP widths, concatenated."""
    return sum(s["mlp"][-1] for s in sa["scales"])


def fp_in_channels(c, i):
    """Input width of FP_modules[i]: [interpolated, skip] (FP[3] runs first, FP[0] last)."""
    pn = c["pointnet"]
    interpolated = pn["fp"][i + 1][-1] if i + 1 < len(pn["fp"]) else sa_out_channels(pn["sa"][-1])
    skip = pn["input_features"] if i == 0 else sa_out_channels(pn["sa"][i - 1])
    return interpolated + skip


def point_feature_channels(c):
    return c["pointnet"]["fp"][0][-1]


def fused_channels(c):
    """DenseFusion output width: [feat_1 = rgb + point, feat_2 = 2 x conv2, global = conv4]."""
    feat1 = c["psp"]["embedding"] + point_feature_channels(c)
    return feat1 + 2 * c["fusion"]["conv2"] + c["fusion"]["conv4"]


def _positive_list(value, field, length=None):
    if not isinstance(value, list) or not value:
        raise ValueError(f"network config: {field} must be a non-empty list")
    if length is not None and len(value) != length:
        raise ValueError(f"network config: {field} must have {length} entries")
    for i, v in enumerate(value):
        if not isinstance(v, int) or isinstance(v, bool) or v <= 0:
            raise ValueError(f"network config: {field}[{i}] = {v!r} is not a positive width")


def _positive_int(c, key, field):
    v = c.get(key) if isinstance(c, dict) else None
    if not isinstance(v, int) or isinstance(v, bool) or v <= 0:
        raise ValueError(f"network config: {field} = {v!r} must be a positive integer")
    return v


def validate(c):
    """The checks of NetworkConfig::validate(), with errors that name the field."""
    if not isinstance(c, dict):
        raise ValueError("network config: not an object")
    if not isinstance(c.get("name"), str) or not c["name"]:
        raise ValueError("network config: name is missing or empty")
    h, w = _positive_int(c, "height", "height"), _positive_int(c, "width", "width")
    if h % 8 or w % 8:
        raise ValueError(f"network config: image {h} x {w} must be multiples of 8 "
                         "(the RGB branch has output stride 8)")
    if _positive_int(c, "num_classes", "num_classes") < 2:
        raise ValueError("network config: num_classes must count the background and an object")
    _positive_int(c, "num_keypoints", "num_keypoints")
    n = _positive_int(c, "num_points", "num_points")
    r = c.get("resnet", {})
    _positive_int(r, "stem", "resnet.stem")
    _positive_list(r.get("widths"), "resnet.widths", 4)
    _positive_list(r.get("blocks"), "resnet.blocks", 4)
    p = c.get("psp", {})
    _positive_list(p.get("pool_sizes"), "psp.pool_sizes")
    _positive_int(p, "bottleneck", "psp.bottleneck")
    _positive_list(p.get("up"), "psp.up", 3)
    _positive_int(p, "embedding", "psp.embedding")
    pn = c.get("pointnet", {})
    if not isinstance(pn.get("input_features"), int) or pn["input_features"] < 0:
        raise ValueError("network config: pointnet.input_features must be a non-negative integer")
    sa, fp = pn.get("sa"), pn.get("fp")
    if not isinstance(sa, list) or len(sa) != 4:
        raise ValueError("network config: pointnet.sa must have 4 levels")
    if not isinstance(fp, list) or len(fp) != 4:
        raise ValueError("network config: pointnet.fp must have 4 levels")
    prev = n
    for i, level in enumerate(sa):
        f = f"pointnet.sa[{i}]"
        npoint = _positive_int(level, "npoint", f + ".npoint")
        if npoint > prev:
            raise ValueError(f"network config: {f}.npoint = {npoint} must be in 1..{prev}")
        prev = npoint
        if not isinstance(level.get("scales"), list) or not level["scales"]:
            raise ValueError(f"network config: {f}.scales is empty")
        for s, scale in enumerate(level["scales"]):
            fs = f"{f}.scales[{s}]"
            radius = scale.get("radius")
            if not isinstance(radius, (int, float)) or isinstance(radius, bool) or radius <= 0:
                raise ValueError(f"network config: {fs}.radius must be positive")
            _positive_int(scale, "nsample", fs + ".nsample")
            _positive_list(scale.get("mlp"), fs + ".mlp")
    for i, widths in enumerate(fp):
        _positive_list(widths, f"pointnet.fp[{i}]")
    for k in ("conv2", "conv3", "conv4"):
        _positive_int(c.get("fusion", {}), k, "fusion." + k)
    for k in ("seg", "kp", "ctr"):
        _positive_list(c.get("heads", {}).get(k), "heads." + k)


def to_json(c):
    """The configuration as JSON text (what a model file's `config` metadata holds)."""
    validate(c)
    return json.dumps(c, separators=(",", ":"))


def from_json(text):
    """Reads and validates a configuration written by to_json() or NetworkConfig::to_json()."""
    c = json.loads(text) if isinstance(text, str) else copy.deepcopy(text)
    validate(c)
    return c


def load(spec, num_classes=None):
    """A named configuration (`full`, `tiny`, `compact`) or the path of a JSON file holding one."""
    if spec in NAMED:
        return named(spec, num_classes)
    with open(spec, encoding="utf-8") as f:
        c = from_json(f.read())
    if num_classes is not None:
        c["num_classes"] = num_classes
        validate(c)
    return c
