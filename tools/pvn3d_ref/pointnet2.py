"""The point branch: PointNet++ MSG with 4 SA and 4 FP levels (docs/pvn3d-notes.md 4.2).

Names follow the official etw_pytorch_utils layers: a shared MLP is a Sequential of `layer{i}`,
each holding `conv` (no bias) and `normlayer.bn`, hence keys such as
`pointnet2.SA_modules.0.mlps.1.layer2.normlayer.bn.running_var`.

The modules work on one frame with a batch dimension of 1 ([1, C, ...]) so BatchNorm sees the
layout it expects; coordinates are channel-major [3, N], like the C++ side.
"""

import torch
import torch.nn as nn

from . import config as cfg
from . import pointnet2_ops as ops


class _BN(nn.Module):
    """The official `normlayer`: it wraps the BatchNorm as `bn`."""

    def __init__(self, channels, dims):
        super().__init__()
        self.bn = nn.BatchNorm2d(channels) if dims == 2 else nn.BatchNorm1d(channels)

    def forward(self, x):
        return self.bn(x)


class ConvBNReLU(nn.Module):
    """1x1 conv without bias, BatchNorm, ReLU: one layer of a shared MLP or of a head."""

    def __init__(self, cin, cout, dims):
        super().__init__()
        conv = nn.Conv2d if dims == 2 else nn.Conv1d
        self.conv = conv(cin, cout, 1, bias=False)
        self.normlayer = _BN(cout, dims)
        self.activation = nn.ReLU()

    def forward(self, x):
        return self.activation(self.normlayer(self.conv(x)))


class SharedMLP(nn.Sequential):
    def __init__(self, cin, widths):
        super().__init__()
        for i, w in enumerate(widths):
            self.add_module(f"layer{i}", ConvBNReLU(cin, w, 2))
            cin = w


class SAModuleMSG(nn.Module):
    """FPS centres, then per scale: ball query, group [dxyz, features], shared MLP, max."""

    def __init__(self, level, in_features):
        super().__init__()
        self.npoint = level["npoint"]
        self.scales = [(s["radius"], s["nsample"]) for s in level["scales"]]
        self.mlps = nn.ModuleList(SharedMLP(in_features + 3, s["mlp"]) for s in level["scales"])

    def forward(self, xyz, features, trace=None):
        """xyz [3, N], features [C, N] -> centres [3, npoint], features [C', npoint]."""
        idx = ops.furthest_point_sample(xyz, self.npoint)
        centres = xyz[:, idx]
        outs = []
        for s, ((radius, nsample), mlp) in enumerate(zip(self.scales, self.mlps)):
            ball = ops.ball_query(radius, nsample, xyz, centres)
            grouped = ops.group(xyz, centres, features, ball)  # [3 + C, npoint, nsample]
            outs.append(mlp(grouped[None]).amax(dim=3)[0])
            if trace is not None:
                trace[f"ball_idx{s}"] = ball
        if trace is not None:
            trace["fps_idx"] = idx
        return centres, torch.cat(outs, dim=0)


class FPModule(nn.Module):
    """3-NN inverse-distance interpolation, concat [interpolated, skip], shared MLP."""

    def __init__(self, cin, widths):
        super().__init__()
        self.mlp = SharedMLP(cin, widths)

    def forward(self, unknown, known, unknown_feats, known_feats):
        d2, idx = ops.three_nn(unknown, known)
        interpolated = ops.three_interpolate(known_feats, idx, ops.three_nn_weights(d2))
        x = torch.cat([interpolated, unknown_feats], dim=0)
        return self.mlp(x[None, :, :, None])[0, :, :, 0]


class Pointnet2MSG(nn.Module):
    def __init__(self, c):
        super().__init__()
        pn = c["pointnet"]
        self.SA_modules = nn.ModuleList()
        features = pn["input_features"]
        for level in pn["sa"]:
            self.SA_modules.append(SAModuleMSG(level, features))
            features = cfg.sa_out_channels(level)
        self.FP_modules = nn.ModuleList(
            FPModule(cfg.fp_in_channels(c, i), widths) for i, widths in enumerate(pn["fp"]))

    def forward(self, cloud, trace=None):
        """cloud [9, N] (xyz, then the 6 features) -> per-point features [C, N].

        `trace`, if a dict, receives per-level centres, features and FPS / ball indices.
        """
        xyz, feats = [cloud[:3]], [cloud[3:]]
        for i, sa in enumerate(self.SA_modules):
            t = {} if trace is not None else None
            x, f = sa(xyz[i], feats[i], t)
            xyz.append(x)
            feats.append(f)
            if trace is not None:
                trace.update({f"sa{i + 1}_{k}": v for k, v in t.items()})
                trace[f"sa{i + 1}_xyz"] = x
                trace[f"sa{i + 1}_features"] = f
        for i in range(len(self.FP_modules) - 1, -1, -1):
            feats[i] = self.FP_modules[i](xyz[i], xyz[i + 1], feats[i], feats[i + 1])
            if trace is not None:
                trace[f"fp{i}_features"] = feats[i]
        return feats[0]
