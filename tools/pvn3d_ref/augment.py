"""Photometric augmentation of a training batch (docs/pvn3d-notes.md 8.3, the parts that fit a CPU).

PVN3D augments only photometrically: ColorJitter(0.2, 0.2, 0.2, 0.05) on every image and, on
synthetic images, noise and blur. Geometry is never touched, so the cached points, labels, targets
and point indices stay valid; the points' colour channels are re-read from the augmented image at
`choose`, which is what the preprocessing does with a real image.

All randomness comes from the torch.Generator passed in, so a training run is reproducible.
"""

import torch
import torch.nn.functional as F

JITTER = (0.2, 0.2, 0.2, 0.05)  # brightness, contrast, saturation, hue
BLUR_P, NOISE_P, NOISE_SIGMA = 0.2, 0.8, 8.0

# RGB <-> YIQ: a hue shift is a rotation of the chroma plane (I, Q).
_YIQ = torch.tensor([[0.299, 0.587, 0.114], [0.596, -0.274, -0.322], [0.211, -0.523, 0.312]])
_GREY = torch.tensor([0.299, 0.587, 0.114])


def _uniform(g, b, lo, hi):
    return lo + (hi - lo) * torch.rand(b, generator=g)


def _gaussian_kernel(size, sigma):
    x = torch.arange(size, dtype=torch.float32) - (size - 1) / 2
    k = torch.exp(-0.5 * (x / sigma) ** 2)
    k = k / k.sum()
    return (k[:, None] * k[None, :])[None, None].repeat(3, 1, 1, 1)


def augment(rgb, g):
    """rgb [B, 3, H, W] float 0-255 in R, G, B order -> a jittered, noisy, sometimes blurred copy,
    rounded to integers in 0-255 like an 8-bit image."""
    b = rgb.shape[0]
    x = rgb / 255.0
    bri, con, sat, hue = JITTER
    x = x * _uniform(g, b, 1 - bri, 1 + bri)[:, None, None, None]
    grey = torch.einsum("c,bchw->bhw", _GREY, x)[:, None]
    mean = grey.mean(dim=(2, 3), keepdim=True)
    x = mean + (x - mean) * _uniform(g, b, 1 - con, 1 + con)[:, None, None, None]
    grey = torch.einsum("c,bchw->bhw", _GREY, x)[:, None]
    x = grey + (x - grey) * _uniform(g, b, 1 - sat, 1 + sat)[:, None, None, None]
    angle = _uniform(g, b, -hue, hue) * 2 * torch.pi
    cos, sin = torch.cos(angle), torch.sin(angle)
    rot = torch.zeros(b, 3, 3)
    rot[:, 0, 0] = 1
    rot[:, 1, 1], rot[:, 1, 2], rot[:, 2, 1], rot[:, 2, 2] = cos, -sin, sin, cos
    m = torch.linalg.inv(_YIQ)[None] @ rot @ _YIQ[None]  # [B, 3, 3]
    x = torch.einsum("bij,bjhw->bihw", m, x).clamp(0, 1) * 255.0
    blur = torch.rand(b, generator=g) < BLUR_P
    if blur.any():
        size = 3 if torch.rand(1, generator=g) < 0.5 else 5
        k = _gaussian_kernel(size, size / 3)
        blurred = F.conv2d(F.pad(x, [size // 2] * 4, mode="replicate"), k, groups=3)
        x = torch.where(blur[:, None, None, None], blurred, x)
    sigma = _uniform(g, b, 0, NOISE_SIGMA) * (torch.rand(b, generator=g) < NOISE_P)
    x = x + sigma[:, None, None, None] * torch.randn(x.shape, generator=g)
    return x.round().clamp(0, 255)


def recolour(cloud, rgb, choose):
    """The cloud [B, 9, N] with its colour rows re-read from rgb [B, 3, H, W] at choose [B, N]."""
    colour = torch.gather(rgb.flatten(2), 2, choose[:, None, :].expand(-1, 3, -1))
    return torch.cat([cloud[:, :3], colour, cloud[:, 6:]], dim=1)
