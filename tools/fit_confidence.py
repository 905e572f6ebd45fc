#!/usr/bin/python3
"""Fits the pose confidence's logistic model (host/estimator/pose_confidence.h) to evaluated poses.

    /usr/bin/python3 tools/fit_confidence.py RESULTS.json [RESULTS.json ...]

Each RESULTS.json is what `pvn3d eval --model M --out RESULTS.json` writes: its "poses" hold every
prediction's ADD-S (null: it matched no ground truth) and the evidence behind it. A pose is right
when its ADD-S is below 2 cm (the label), and every other pose, including those of frames without
objects, is not. Prints the weights and bias as C++ for host/estimator/pose_confidence.cpp, then
the share of right poses kept and of wrong ones (ADD-S > 5 cm or none) dropped at a few thresholds
on the fitting data itself (the held-out figures come from `pvn3d eval` on other seeds).
"""

import json
import sys

import numpy as np

# The order of ConfidenceFeature in host/estimator/pose_confidence.h.
FEATURES = ["votes", "surface", "visible_share", "points_explained", "log_support",
            "log_support_squared", "fit_relative", "log_points"]
RIGHT, WRONG = 0.02, 0.05  # metres
L2 = 1e-2  # a little ridge: votes is nearly constant (1) on the shipped model's poses


def load(paths):
    X, adds = [], []
    for path in paths:
        with open(path) as f:
            poses = json.load(f)["poses"]
        for p in poses:
            e = p["evidence"]
            missing = [k for k in FEATURES if e.get(k) is None]
            if missing:
                sys.exit(f"{path}: a pose lacks the evidence {', '.join(missing)} "
                         "(a model file without surface samples, or another predictor)")
            X.append([e[k] for k in FEATURES])
            adds.append(np.inf if p["adds"] is None else p["adds"])
    return np.array(X, dtype=np.float64), np.array(adds)


def fit(X, y, iterations=100):
    """Newton's method on the L2-regularised logistic loss (the bias is not regularised)."""
    A = np.hstack([X, np.ones((len(X), 1))])
    w = np.zeros(A.shape[1])
    reg = np.full(A.shape[1], L2)
    reg[-1] = 0
    for _ in range(iterations):
        p = 1 / (1 + np.exp(-A @ w))
        g = A.T @ (p - y) + reg * w
        H = (A.T * (p * (1 - p))) @ A + np.diag(reg)
        step = np.linalg.solve(H, g)
        w -= step
        if np.abs(step).max() < 1e-10:
            break
    return w[:-1], w[-1]


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    X, adds = load(sys.argv[1:])
    y = (adds < RIGHT).astype(np.float64)
    if y.sum() == 0 or y.sum() == len(y):
        sys.exit("need both right and wrong poses to fit")
    w, b = fit(X, y)
    print(f"// {len(y)} poses ({int(y.sum())} right) from {' '.join(sys.argv[1:])}")
    print("const std::array<double, kConfidenceFeatureCount> kConfidenceWeights = {")
    print("    " + ", ".join(f"{v:.4f}" for v in w) + "};")
    print(f"const double kConfidenceBias = {b:.4f};")
    score = 1 / (1 + np.exp(-(X @ w + b)))
    right, wrong = score[adds < RIGHT], score[adds > WRONG]
    for t in (0.1, 0.2, 0.3, 0.4, 0.5):
        print(f"threshold {t:.1f}: right kept {100 * (right >= t).mean():.1f} %, "
              f"wrong dropped {100 * (wrong < t).mean():.1f} %")


if __name__ == "__main__":
    main()
