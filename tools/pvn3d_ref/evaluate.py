"""Scoring poses against a BOP dataset's ground truth as host/eval/evaluator.cpp does.

Per frame and object id, predictions by descending score each take the unmatched ground-truth
instance with the smallest ADD(S); a ground-truth instance left without one counts as +infinity.
Rows: every class with ground truth, ALL (instances pooled) and MEAN (of the class rows).
"""

import math

import numpy as np
import torch

from . import batched, metrics, train_data, voting


class Scorer:
    def __init__(self, dataset, symmetric_ids=None):
        self.dataset = dataset
        self.symmetric = set(dataset.symmetric_ids() if symmetric_ids is None else symmetric_ids)
        self._points = {}
        self.instances = []  # dicts: scene_id, im_id, obj_id, add, adds, add_s

    def points(self, obj_id):
        if obj_id not in self._points:
            self._points[obj_id] = self.dataset.model_points(obj_id)
        return self._points[obj_id]

    def add_frame(self, frame, poses):
        """poses: [(obj_id, R, t, score)] predicted for `frame` (a bop_data.Frame)."""
        by_obj = {}
        for g, gt in enumerate(frame.gt):
            by_obj.setdefault(gt["obj_id"], []).append(g)
        for obj, gts in sorted(by_obj.items()):
            pts = self.points(obj)
            sym = obj in self.symmetric
            rows = [{"scene_id": frame.scene_id, "im_id": frame.im_id, "obj_id": obj,
                     "add": math.inf, "adds": math.inf, "add_s": math.inf} for _ in gts]
            preds = sorted([p for p in poses if p[0] == obj], key=lambda p: -p[3])
            for _, r, t, _ in preds:
                best, best_d = None, None
                for k, g in enumerate(gts):
                    if rows[k]["add"] != math.inf:
                        continue  # already matched
                    gt = frame.gt[g]
                    a = metrics.add(pts, gt["R"], gt["t"], r, t)
                    s = metrics.adds(pts, gt["R"], gt["t"], r, t)
                    d = {"add": a, "adds": s, "add_s": s if sym else a}
                    if best_d is None or d["add_s"] < best_d["add_s"]:
                        best, best_d = k, d
                if best is not None:
                    rows[best].update(best_d)
            self.instances.extend(rows)

    def summary(self):
        """{"classes": {obj_id: row}, "all": row, "mean": row}; row: n, add_auc, adds_auc,
        add_s_auc, adds_below_2cm."""
        def row(items):
            return {"instances": len(items),
                    "add_auc": metrics.vocap_auc([i["add"] for i in items]),
                    "adds_auc": metrics.vocap_auc([i["adds"] for i in items]),
                    "add_s_auc": metrics.vocap_auc([i["add_s"] for i in items]),
                    "adds_below_2cm": 100.0 * sum(i["adds"] < 0.02 for i in items)
                    / max(1, len(items))}
        ids = sorted({i["obj_id"] for i in self.instances})
        classes = {o: row([i for i in self.instances if i["obj_id"] == o]) for o in ids}
        mean = {k: sum(c[k] for c in classes.values()) / max(1, len(classes))
                for k in ("add_auc", "adds_auc", "add_s_auc", "adds_below_2cm")}
        mean["instances"] = len(self.instances)
        return {"classes": classes, "all": row(self.instances), "mean": mean}


def evaluate_model(model, data, dataset, objects, vote, batch=8, progress=None):
    """Scorer over the frames of a train_data cache `data` of `dataset`: the reference network
    (eval mode, no gradients), then its own single-instance voting (densest-seed mean-shift, the
    device's schedule on CPUs). Leaves the model in the mode it found it in."""
    frames = {(f.scene_id, f.im_id): f for f in dataset.frames}
    scorer = Scorer(dataset)
    was_training = model.training
    model.eval()
    with torch.no_grad():
        for s in range(0, len(data["labels"]), batch):
            rows = np.arange(s, min(s + batch, len(data["labels"])))
            b = train_data.batch(data, rows)
            seg, kp, ctr = batched.forward(model, b["rgb"], b["cloud"], b["choose"], b)
            for j, r in enumerate(rows):
                poses = voting.frame_poses(b["cloud"][j, :3], seg[j], kp[j], ctr[j], objects,
                                           vote, seeds="densest")
                frame = frames[tuple(int(x) for x in data["frame"][r])]
                scorer.add_frame(frame, [(c, rr, t, 1.0) for c, rr, t in poses])
            if progress:
                progress(rows[-1] + 1, len(data["labels"]))
    model.train(was_training)
    return scorer
