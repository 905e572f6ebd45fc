"""The training curves as one PNG: the loss per iteration and the validation ADD-S AUC."""

import matplotlib

matplotlib.use("Agg")  # no display on the training machines
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _smooth(values, window):
    if len(values) < window:
        return np.asarray(values, dtype=float)
    k = np.ones(window) / window
    return np.convolve(values, k, mode="valid")


def training_curves(history, path, title=""):
    """history: {"loss": [[it, total, seg, kp, ctr], ...], "val": [[it, adds_auc, add_s_auc]]}."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.6), dpi=90)
    loss = np.asarray(history["loss"], dtype=float)
    if len(loss):
        w = max(1, len(loss) // 50)
        for col, name in ((1, "total"), (2, "seg (focal)"), (3, "keypoints"), (4, "centre")):
            a.plot(loss[w - 1:, 0] if w > 1 else loss[:, 0], _smooth(loss[:, col], w), label=name,
                   lw=1.2 if col == 1 else 0.8)
        a.set_yscale("log")
    a.set_xlabel("iteration")
    a.set_ylabel("training loss (moving mean)")
    a.grid(alpha=0.3)
    a.legend(fontsize=8)
    val = np.asarray(history["val"], dtype=float)
    if len(val):
        b.plot(val[:, 0], val[:, 1], "o-", label="ADD-S AUC", ms=3)
        b.plot(val[:, 0], val[:, 2], "s--", label="ADD(S) AUC", ms=3)
    b.set_xlabel("iteration")
    b.set_ylabel("validation AUC (0-100)")
    b.set_ylim(0, 100)
    b.grid(alpha=0.3)
    b.legend(fontsize=8, loc="lower right")
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
