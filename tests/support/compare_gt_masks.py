#!/usr/bin/python3
"""The check of `pvn3d eval --gt-masks` on a model whose segmentation is wrong (random weights:
the argmax collapses onto few classes): with the ground-truth masks every instance's class gets
points, so every instance gets a pose: each instance the predicted segmentation left without one
(an infinite ADD-S, eval's rule) gets a finite ADD-S. (Random votes make the poses themselves
meaningless, so matched instances are not compared.)
Usage: compare_gt_masks.py PREDICTED.json GT_MASKS.json (results JSON files of pvn3d eval)."""
import json
import math
import sys


def instances(path):
    j = json.load(open(path))
    by_key = {}
    for i in j["instances_detail"]:
        adds = i["adds"] if i["adds"] is not None else math.inf
        by_key[(i["scene_id"], i["im_id"], i["gt_index"])] = adds
    return j, by_key


predicted, pred = instances(sys.argv[1])
masked, gt = instances(sys.argv[2])
n = predicted["instances"]
print(f"predicted segmentation: {predicted['instances_matched']} of {n} instances have a pose; "
      f"ground-truth masks: {masked['instances_matched']} of {masked['instances']}")
if masked["instances"] != n or set(pred) != set(gt):
    sys.exit("the two evaluations are not of the same instances")
if masked["instances_matched"] != n:
    sys.exit("with the ground-truth masks some instance got no pose")
if predicted["instances_matched"] >= n:
    sys.exit("the predicted segmentation is not wrong here: the check proves nothing")
rescued = [k for k in gt if math.isinf(pred[k])]
if any(math.isinf(gt[k]) for k in rescued):
    sys.exit("an instance without a pose under the predicted segmentation has none with the masks")
print(f"gt masks: every instance has a pose, {len(rescued)} of them only with the masks")
