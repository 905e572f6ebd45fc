"""How far typical port bugs move the golden outputs, to set the tolerance between the float32
noise (the reference against itself in float64) and the smallest bug.

Each entry changes one thing the way a shader or graph builder could get it wrong, on a copy of
the model, and reports the worst relative error (max |d| / max |ref|), NMSE and tolerance budget
(golden.error_stats) over seg, kp, ctr.
"""

import contextlib
import copy

import torch
import torch.nn.functional as F

from . import densefusion, golden, pointnet2, pointnet2_ops, resnet_psp


@contextlib.contextmanager
def _patched(obj, name, value):
    old = getattr(obj, name)
    setattr(obj, name, value)
    try:
        yield
    finally:
        setattr(obj, name, old)


def _psp_align_true(self, feats):
    h, w = feats.shape[2:]
    priors = [F.interpolate(s(feats), size=(h, w), mode="bilinear", align_corners=True)
              for s in self.stages]
    return self.relu(self.bottleneck(torch.cat(priors + [feats], dim=1)))


def _ball_pad_zero(radius, nsample, xyz, centres, chunk=256):
    idx = _ORIG_BALL(radius, nsample, xyz, centres, chunk)
    dup = torch.zeros_like(idx, dtype=torch.bool)
    dup[:, 1:] = idx[:, 1:] == idx[:, :1]
    return torch.where(dup, torch.zeros_like(idx), idx)


def _group_centre_minus_point(xyz, centres, features, idx):
    g = _ORIG_GROUP(xyz, centres, features, idx)
    g[:3] = -g[:3]
    return g


def _fps_from_last(xyz, npoint):
    """FPS over the points in reverse order: it starts at the last point, not at index 0."""
    flipped = _ORIG_FPS(torch.flip(xyz, dims=[1]), npoint)
    return xyz.shape[1] - 1 - flipped


def _weights_no_sqrt(d2):
    recip = 1.0 / (d2.float() + pointnet2_ops.THREE_NN_EPS)
    return recip / recip.sum(dim=1, keepdim=True)


def _fusion_global_max(self, rgb_emb, cld_emb):
    out = _ORIG_FUSION(self, rgb_emb, cld_emb)
    rgbd = F.relu(self.conv4(F.relu(self.conv3(torch.cat([rgb_emb, cld_emb], 1)))))
    out[:, -rgbd.shape[1]:] = rgbd.amax(dim=2, keepdim=True)
    return out


_ORIG_BALL = pointnet2_ops.ball_query
_ORIG_GROUP = pointnet2_ops.group
_ORIG_FPS = pointnet2_ops.furthest_point_sample
_ORIG_FUSION = densefusion.DenseFusion.forward


def _decoder_align_false(model):
    for m in model.modules():
        if isinstance(m, torch.nn.Upsample):
            m.align_corners = False


def _zero(key):
    def f(model):
        with torch.no_grad():
            model.state_dict()[key].zero_()
    return f


def _bn_eps(model):
    for m in model.modules():
        if isinstance(m, torch.nn.modules.batchnorm._BatchNorm):
            m.eps = 1e-3


def _prelu_as_relu(model):
    for m in model.modules():
        if isinstance(m, torch.nn.PReLU):
            with torch.no_grad():
                m.weight.zero_()


# name -> (model edit or None, (object, attribute, replacement) patches, input edit or None)
BUGS = {
    "psp upsample align_corners=True": (None, [(resnet_psp.PSPModule, "forward", _psp_align_true)],
                                        None),
    "decoder upsample align_corners=False": (_decoder_align_false, [], None),
    "BatchNorm eps 1e-3": (_bn_eps, [], None),
    "PReLU as ReLU": (_prelu_as_relu, [], None),
    "final conv bias dropped": (_zero("cnn.model.final.0.bias"), [], None),
    "one head bias dropped (ctr)": (_zero("CtrOf_layer.3.conv.bias"), [], None),
    "ball query pads with index 0": (None, [(pointnet2_ops, "ball_query", _ball_pad_zero)], None),
    "group offset sign (centre - point)": (
        None, [(pointnet2_ops, "group", _group_centre_minus_point)], None),
    "FPS starts at the last point": (
        None, [(pointnet2_ops, "furthest_point_sample", _fps_from_last)], None),
    "3-NN weights 1/d^2 (no sqrt)": (
        None, [(pointnet2_ops, "three_nn_weights", _weights_no_sqrt)], None),
    "fusion global max, not mean": (
        None, [(densefusion.DenseFusion, "forward", _fusion_global_max)], None),
    "rgb image in bgr order": (None, [], lambda rgb, cloud, choose: (rgb.flip(0), cloud, choose)),
    "choose read as u * H + v": (
        None, [], lambda rgb, cloud, choose: (
            rgb, cloud, (choose % rgb.shape[2]) * rgb.shape[1] + choose // rgb.shape[2])),
}


def worst(out, ref):
    stats = [golden.error_stats(out[k], ref[k]) for k in golden.OUTPUTS]
    return {k: max(s[k] for s in stats) for k in ("rel_to_max", "nmse", "budget")}


def study(model, inputs, ref):
    """{bug name: worst error over seg, kp, ctr} for every entry of BUGS."""
    assert pointnet2.ops is pointnet2_ops  # the patches below reach the SA / FP modules
    results = {}
    for name, (edit, patches, input_edit) in BUGS.items():
        m = copy.deepcopy(model)
        if edit:
            edit(m)
        x = input_edit(*inputs) if input_edit else inputs
        with contextlib.ExitStack() as stack:
            for obj, attr, value in patches:
                stack.enter_context(_patched(obj, attr, value))
            with torch.no_grad():
                out = m(*x)
        results[name] = worst(out, ref)
    return results
