"""DenseFusion and the three heads (docs/pvn3d-notes.md sections 4.4 and 4.5)."""

import torch
import torch.nn as nn
import torch.nn.functional as F

from .pointnet2 import ConvBNReLU


class DenseFusion(nn.Module):
    """feat_1 = [rgb, point]; feat_2 = [relu(conv2_rgb(rgb)), relu(conv2_cld(point))];
    global = mean over all N points of relu(conv4(relu(conv3(feat_1)))), broadcast back.
    Output [feat_1, feat_2, global]. No BatchNorm in this block.

    The official AvgPool1d(num_points) is the mean over every point, wrap-padded duplicates
    included; a mean over the actual N is the same whenever N == num_points.
    """

    def __init__(self, c):
        super().__init__()
        rgb, cld = c["psp"]["embedding"], c["pointnet"]["fp"][0][-1]
        f = c["fusion"]
        self.conv2_rgb = nn.Conv1d(rgb, f["conv2"], 1)
        self.conv2_cld = nn.Conv1d(cld, f["conv2"], 1)
        self.conv3 = nn.Conv1d(rgb + cld, f["conv3"], 1)
        self.conv4 = nn.Conv1d(f["conv3"], f["conv4"], 1)

    def forward(self, rgb_emb, cld_emb):
        """rgb_emb, cld_emb [1, C, N] -> [1, fused_channels, N]."""
        feat_1 = torch.cat([rgb_emb, cld_emb], dim=1)
        feat_2 = torch.cat([F.relu(self.conv2_rgb(rgb_emb)), F.relu(self.conv2_cld(cld_emb))], dim=1)
        rgbd = F.relu(self.conv4(F.relu(self.conv3(feat_1))))
        global_feat = rgbd.mean(dim=2, keepdim=True).expand(-1, -1, rgbd.shape[2])
        return torch.cat([feat_1, feat_2, global_feat], dim=1)


class Head(nn.Sequential):
    """pt_utils.Seq: hidden `{i}` = Conv1d (no bias) + BN + ReLU; the last `{n}.conv` has a bias
    and no activation."""

    def __init__(self, cin, hidden, cout):
        super().__init__()
        for i, w in enumerate(hidden):
            self.add_module(str(i), ConvBNReLU(cin, w, 1))
            cin = w
        self.add_module(str(len(hidden)), _LastConv(cin, cout))


class _LastConv(nn.Module):
    def __init__(self, cin, cout):
        super().__init__()
        self.conv = nn.Conv1d(cin, cout, 1, bias=True)

    def forward(self, x):
        return self.conv(x)
