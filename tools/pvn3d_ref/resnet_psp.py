"""The RGB branch: ResNet34 trunk + PSP pyramid + 3 upsampling blocks (docs/pvn3d-notes.md 4.1).

Module names reproduce the official ones under `cnn.model.` (feats, psp.stages.{i}.1, bottleneck,
up_{1,2,3}.conv.{1,2,3}, final.0) so official state_dicts load strictly. The modules the official
code builds but never calls (feats.fc, final_seg, classifier) are kept with their official shapes
for the same reason; forward() never touches them.
"""

import torch
import torch.nn as nn
import torch.nn.functional as F

# final_seg and the classifier are built with PSPNet's default of 22 classes whatever the dataset,
# and the classifier's width is deep_features_size = 256 (docs/pvn3d-notes.md 4.1).
PSP_DEFAULT_CLASSES = 22
CLASSIFIER_WIDTH = 256


class BasicBlock(nn.Module):
    """Two 3x3 convs (no bias) + BN, residual, ReLU. Stride on conv1; never dilated.

    docs/pvn3d-notes.md section 2 says why (the official code ignores its dilation argument)."""

    def __init__(self, inplanes, planes, stride):
        super().__init__()
        self.conv1 = nn.Conv2d(inplanes, planes, 3, stride=stride, padding=1, bias=False)
        self.bn1 = nn.BatchNorm2d(planes)
        self.relu = nn.ReLU(inplace=False)
        self.conv2 = nn.Conv2d(planes, planes, 3, stride=1, padding=1, bias=False)
        self.bn2 = nn.BatchNorm2d(planes)
        self.downsample = None
        if stride != 1 or inplanes != planes:
            self.downsample = nn.Sequential(nn.Conv2d(inplanes, planes, 1, stride=stride, bias=False),
                                            nn.BatchNorm2d(planes))

    def forward(self, x):
        out = self.relu(self.bn1(self.conv1(x)))
        out = self.bn2(self.conv2(out))
        residual = x if self.downsample is None else self.downsample(x)
        return self.relu(out + residual)


class ResNet(nn.Module):
    """conv1 7x7 s2 + BN + ReLU, maxpool 3x3 s2, layer1..4 with strides 1, 2, 1, 1: stride 8."""

    STRIDES = (1, 2, 1, 1)

    def __init__(self, rc):
        super().__init__()
        self.conv1 = nn.Conv2d(3, rc["stem"], 7, stride=2, padding=3, bias=False)
        self.bn1 = nn.BatchNorm2d(rc["stem"])
        self.relu = nn.ReLU(inplace=False)
        self.maxpool = nn.MaxPool2d(3, stride=2, padding=1)
        inplanes = rc["stem"]
        for i, (w, n, s) in enumerate(zip(rc["widths"], rc["blocks"], self.STRIDES)):
            blocks = [BasicBlock(inplanes if b == 0 else w, w, s if b == 0 else 1) for b in range(n)]
            self.add_module(f"layer{i + 1}", nn.Sequential(*blocks))
            inplanes = w
        self.fc = nn.Linear(inplanes, 1000)  # unused, as in the official model

    def forward(self, x):
        x = self.maxpool(self.relu(self.bn1(self.conv1(x))))
        return self.layer4(self.layer3(self.layer2(self.layer1(x))))


class PSPModule(nn.Module):
    """Adaptive pools + 1x1 convs (no bias, no BN), bilinear back (align_corners=False), concat
    [stages..., feats], 1x1 conv with bias, ReLU."""

    def __init__(self, features, out_features, sizes):
        super().__init__()
        self.stages = nn.ModuleList(
            nn.Sequential(nn.AdaptiveAvgPool2d((s, s)), nn.Conv2d(features, features, 1, bias=False))
            for s in sizes)
        self.bottleneck = nn.Conv2d(features * (len(sizes) + 1), out_features, 1)
        self.relu = nn.ReLU()

    def forward(self, feats):
        h, w = feats.shape[2:]
        priors = [F.interpolate(stage(feats), size=(h, w), mode="bilinear", align_corners=False)
                  for stage in self.stages]
        return self.relu(self.bottleneck(torch.cat(priors + [feats], dim=1)))


class PSPUpsample(nn.Module):
    """Bilinear x2 (align_corners=True), 3x3 conv with bias, BN, PReLU with one parameter."""

    def __init__(self, in_channels, out_channels):
        super().__init__()
        self.conv = nn.Sequential(
            nn.Upsample(scale_factor=2, mode="bilinear", align_corners=True),
            nn.Conv2d(in_channels, out_channels, 3, padding=1),
            nn.BatchNorm2d(out_channels),
            nn.PReLU())

    def forward(self, x):
        return self.conv(x)


class PSPNet(nn.Module):
    """Modified_PSPNet: returns the per-pixel embedding (`final`, no activation) and, for golden
    files, the intermediate maps that locate an error."""

    def __init__(self, c):
        super().__init__()
        rc, pc = c["resnet"], c["psp"]
        self.feats = ResNet(rc)
        self.psp = PSPModule(rc["widths"][3], pc["bottleneck"], pc["pool_sizes"])
        self.drop_1 = nn.Dropout2d(p=0.3)
        self.up_1 = PSPUpsample(pc["bottleneck"], pc["up"][0])
        self.up_2 = PSPUpsample(pc["up"][0], pc["up"][1])
        self.up_3 = PSPUpsample(pc["up"][1], pc["up"][2])
        self.drop_2 = nn.Dropout2d(p=0.15)
        self.final = nn.Sequential(nn.Conv2d(pc["up"][2], pc["embedding"], 1))
        self.final_seg = nn.Sequential(nn.Conv2d(pc["up"][2], PSP_DEFAULT_CLASSES, 1),
                                       nn.LogSoftmax(dim=1))
        self.classifier = nn.Sequential(nn.Linear(CLASSIFIER_WIDTH, CLASSIFIER_WIDTH), nn.ReLU(),
                                        nn.Linear(CLASSIFIER_WIDTH, PSP_DEFAULT_CLASSES))

    def forward(self, x):
        f = self.feats(x)
        psp = self.psp(f)
        p = self.drop_2(self.up_1(self.drop_1(psp)))
        p = self.drop_2(self.up_2(p))
        p = self.up_3(p)
        return self.final(p), {"resnet_feats": f, "psp": psp}


class ModifiedResnet(nn.Module):
    """The `cnn` wrapper of the official model: it only holds `model`, hence `cnn.model.*`."""

    def __init__(self, c):
        super().__init__()
        self.model = PSPNet(c)

    def forward(self, x):
        return self.model(x)
