"""The model file's `objects` for a BOP dataset, from `pvn3d object-info` (the C++ tool).

Keypoints (8 FPS points over the mesh vertices), corners, centre, radius and diameter come from
the one implementation the C++ side uses, so training targets and the model file cannot disagree
with what `pvn3d object-info` prints. Class c of the model is the dataset's obj_id c.
"""

import json
import os
import subprocess

from . import model_file


def object_names(root, ids):
    """Names from `pvn3d synth`'s dataset_info.json, else obj_NNNNNN."""
    names = {i: f"obj_{i:06d}" for i in ids}
    info = os.path.join(root, "dataset_info.json")
    if os.path.exists(info):
        with open(info, encoding="utf-8") as f:
            for o in json.load(f).get("objects", []):
                if o.get("obj_id") in names:
                    names[o["obj_id"]] = o["name"]
    return names


def dataset_objects(dataset, pvn3d, num_keypoints=8):
    """[objects entry for obj_id 1..max]; the ids must be 1..K without gaps."""
    ids = sorted(dataset.models_info)
    if ids != list(range(1, len(ids) + 1)):
        raise ValueError(f"{dataset.root}: object ids {ids} are not 1..{len(ids)}")
    names = object_names(dataset.root, ids)
    symmetric = set(dataset.symmetric_ids())
    out = []
    for i in ids:
        cmd = [pvn3d, "object-info", dataset.model_path(i), "--name", names[i],
               "--keypoints", str(num_keypoints)] + (["--symmetric"] if i in symmetric else [])
        o = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
        out.append(model_file.make_object(o["name"], o["keypoints"], o["corners"], o["radius"],
                                          o["diameter"], o["symmetric"], o.get("surface")))
    return out
