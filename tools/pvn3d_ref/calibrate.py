"""Calibrated random weights for golden files (docs/developing.md, "Test weights").

BatchNorm statistics drawn independently of the data compound over ~30 layers into activations of
1e2-1e3 and a segmentation argmax that collapses to one class, which hides errors. Instead: one
training-mode pass over the golden input sets the running statistics, which are then perturbed
(mean +- 0.2 sigma, var x 0.7-1.3) so that eval mode is not an exact re-normalisation. Every bias,
BN affine and PReLU weight gets a non-zero random value, so a dropped term shows in the outputs.
"""

import math

import torch
import torch.nn as nn


def _magnitude(shape, lo, hi, g):
    """Values with |v| in [lo, hi] and a random sign: never near zero."""
    mag = torch.empty(shape).uniform_(lo, hi, generator=g)
    sign = torch.randint(0, 2, shape, generator=g) * 2 - 1
    return mag * sign


def randomise(model, seed):
    """Deterministic random parameters: conv / linear weights U(+-sqrt(3 / fan_in)) (unit gain),
    biases and BN beta +-[0.02, 0.1], BN gamma U(0.8, 1.2), PReLU U(0.1, 0.3)."""
    g = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for name, module in model.named_modules():
            if isinstance(module, (nn.Conv1d, nn.Conv2d, nn.Linear)):
                fan_in = module.weight[0].numel()
                bound = math.sqrt(3.0 / fan_in)
                module.weight.copy_(torch.empty(module.weight.shape).uniform_(-bound, bound,
                                                                              generator=g))
                if module.bias is not None:
                    module.bias.copy_(_magnitude(module.bias.shape, 0.02, 0.1, g))
            elif isinstance(module, nn.modules.batchnorm._BatchNorm):
                module.weight.copy_(torch.empty(module.weight.shape).uniform_(0.8, 1.2, generator=g))
                module.bias.copy_(_magnitude(module.bias.shape, 0.02, 0.1, g))
            elif isinstance(module, nn.PReLU):
                module.weight.copy_(torch.empty(module.weight.shape).uniform_(0.1, 0.3, generator=g))


COLOUR_SCALE = 1.0 / 128  # colour arrives as 0-255


def balance_inputs(model):
    """Scales the weight columns of the layers that read raw inputs so each input group has unit
    scale: dxyz (|dxyz| < r) by 1 / r, colour (0-255) by 1/128, normals as they are.

    Without this the colour would drown everything else in SA1 and FP[0] (a dxyz of 0.02 m
    against a colour of 100), and a wrong offset sign, a missing centre subtraction or a
    division by the radius would change the outputs by less than the tolerance. A trained
    network has learnt such scales; random weights need them given.
    """
    c = model.config
    pn = model.pointnet2
    with torch.no_grad():
        for level, sa in zip(c["pointnet"]["sa"], pn.SA_modules):
            for scale, mlp in zip(level["scales"], sa.mlps):
                w = mlp.layer0.conv.weight
                w[:, :3] /= scale["radius"]
        for mlp in pn.SA_modules[0].mlps:
            mlp.layer0.conv.weight[:, 3:6] *= COLOUR_SCALE
        fp0 = pn.FP_modules[0].mlp.layer0.conv.weight
        skip = fp0.shape[1] - c["pointnet"]["input_features"]
        fp0[:, skip:skip + 3] *= COLOUR_SCALE


def calibrate(model, inputs, seed):
    """Sets every BatchNorm's running statistics from one pass over `inputs` (rgb, cloud, choose),
    then perturbs them. Dropout stays off: only the BatchNorms are put in training mode."""
    bns = [m for m in model.modules() if isinstance(m, nn.modules.batchnorm._BatchNorm)]
    model.eval()
    for bn in bns:
        bn.reset_running_stats()
        bn.momentum = None  # cumulative average: after one pass, exactly the batch statistics
        bn.train()
    with torch.no_grad():
        model(*inputs)
    g = torch.Generator().manual_seed(seed + 1)
    with torch.no_grad():
        for bn in bns:
            sigma = bn.running_var.sqrt()
            bn.running_mean.add_(torch.empty(sigma.shape).uniform_(-0.2, 0.2, generator=g) * sigma)
            bn.running_var.mul_(torch.empty(sigma.shape).uniform_(0.7, 1.3, generator=g))
            bn.momentum = 0.1
            bn.num_batches_tracked.zero_()
    model.eval()
