"""PVN3D inference in PyTorch: the reference the Vulkan device is checked against.

`PVN3D(config)` has exactly the official module tree (cnn.model.*, pointnet2.*, rgbd_feat.*,
SEG_layer, KpOF_layer, CtrOf_layer), so `load_state_dict(official_model_state, strict=True)`
works and `state_dict()` yields the official keys (docs/pvn3d-notes.md 5.3).

One frame, no batch dimension at the interface, the C++ layouts:
  rgb    [3, H, W] float, 0-255, not normalised, in the checkpoint's channel order
  cloud  [9, N] float, channel-major: x, y, z (m), colour 0-255, nx, ny, nz
  choose [N] int, flat pixel indices v * W + u
Outputs: seg [num_classes, N] logits, kp [3K, N] offsets (channel k * 3 + c; the voted keypoint
is point - offset), ctr [3, N].
"""

import torch.nn as nn

from . import config as cfg
from .densefusion import DenseFusion, Head
from .pointnet2 import Pointnet2MSG
from .resnet_psp import ModifiedResnet

# Keys the official model holds but never reads at inference (docs/pvn3d-notes.md 4.1); a model
# file omits them.
UNUSED_PREFIXES = ("cnn.model.feats.fc.", "cnn.model.final_seg.", "cnn.model.classifier.")


def is_unused_key(key):
    return key.startswith(UNUSED_PREFIXES) or key.endswith(".num_batches_tracked")


class PVN3D(nn.Module):
    def __init__(self, c):
        super().__init__()
        cfg.validate(c)
        self.config = c
        fused = cfg.fused_channels(c)
        self.cnn = ModifiedResnet(c)
        self.pointnet2 = Pointnet2MSG(c)
        self.rgbd_feat = DenseFusion(c)
        h = c["heads"]
        self.SEG_layer = Head(fused, h["seg"], c["num_classes"])
        self.KpOF_layer = Head(fused, h["kp"], 3 * c["num_keypoints"])
        self.CtrOf_layer = Head(fused, h["ctr"], 3)

    def check_inputs(self, rgb, cloud, choose):
        c = self.config
        want = {"rgb": (3, c["height"], c["width"]), "cloud": (9, c["num_points"]),
                "choose": (c["num_points"],)}
        for name, t in (("rgb", rgb), ("cloud", cloud), ("choose", choose)):
            if tuple(t.shape) != want[name]:
                raise ValueError(f"{name} is {list(t.shape)}, expected {list(want[name])}")
        if choose.min() < 0 or choose.max() >= c["height"] * c["width"]:
            raise ValueError("choose holds a pixel index outside the image")

    def forward(self, rgb, cloud, choose, trace=None):
        """Returns {"seg", "kp", "ctr"}; with trace=True also the intermediates golden files keep.

        The network runs in the parameters' dtype (float32, or float64 to measure the float32
        error); point decisions are float32 either way (pointnet2_ops).
        """
        self.check_inputs(rgb, cloud, choose)
        dtype = next(self.parameters()).dtype
        rgb, cloud = rgb.to(dtype), cloud.to(dtype)
        t = {} if trace else None
        emb_map, rgb_trace = self.cnn(rgb[None])  # [1, E, H, W]
        emb = emb_map.flatten(2)[:, :, choose.long()]  # gather at choose: [1, E, N]
        point_feat = self.pointnet2(cloud, t)[None]  # [1, P, N]
        fused = self.rgbd_feat(emb, point_feat)
        out = {"seg": self.SEG_layer(fused)[0], "kp": self.KpOF_layer(fused)[0],
               "ctr": self.CtrOf_layer(fused)[0]}
        if trace:
            out.update({k: v[0] for k, v in rgb_trace.items()})
            out.update({"rgb_emb_map": emb_map[0], "rgb_emb": emb[0], "point_feat": point_feat[0],
                        "fused": fused[0]})
            out.update(t)
        return out

    def inference_state_dict(self):
        """The state_dict without the unused keys: exactly the tensors of a model file."""
        return {k: v for k, v in self.state_dict().items() if not is_unused_key(k)}
