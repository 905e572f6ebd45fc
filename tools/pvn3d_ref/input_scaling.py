"""Training-time input scaling that folds into the first layers, so the trained weights run on
PVN3D's raw inputs unchanged (official layout, the C++ network, converted checkpoints).

PVN3D feeds its point branch [relative xyz in metres, colour 0-255, normals]: one first-layer
column sees values near 0.02, another near 128. BatchNorm follows, so the network could weigh them
in principle, but Adam moves every weight by about the learning rate per step, so the weights that
read the tiny xyz columns would need thousands of steps to matter: trained from scratch on a CPU
budget, the geometry (the only cue that tells the 1.0x clamp from the 1.3x one) stays invisible.
Training therefore multiplies each input column of these bias-free convolutions by a fixed scale:
  SA level i, scale s, layer0: relative xyz x 1 / radius, colour x 1 / 255 (level 0), rest x 1
  FP level 0, layer0: the skip colour columns x 1 / 255
  RGB branch conv1: x 1 / 255
and `folded_state_dict` multiplies the weight columns by the same scales: conv(W, s * x) =
conv(W * s, x) exactly (zero padding stays zero), BatchNorm statistics included.
"""

import torch


def scales(model, c):
    """{module name: per-input-channel scale (float32 tensor)} for the model's configuration."""
    out = {"cnn.model.feats.conv1": torch.full((3,), 1.0 / 255.0)}
    colour = slice(0, 3)  # the input features are colour (3), then normals (3)
    for i, level in enumerate(c["pointnet"]["sa"]):
        for s, scale in enumerate(level["scales"]):
            conv = model.get_submodule(f"pointnet2.SA_modules.{i}.mlps.{s}.layer0.conv")
            v = torch.ones(conv.in_channels)
            v[:3] = 1.0 / scale["radius"]
            if i == 0:
                v[3:][colour] = 1.0 / 255.0
            out[f"pointnet2.SA_modules.{i}.mlps.{s}.layer0.conv"] = v
    fp0 = model.get_submodule("pointnet2.FP_modules.0.mlp.layer0.conv")
    v = torch.ones(fp0.in_channels)
    skip = fp0.in_channels - c["pointnet"]["input_features"]
    v[skip:][colour] = 1.0 / 255.0
    out["pointnet2.FP_modules.0.mlp.layer0.conv"] = v
    return out


def install(model, c):
    """Scales the inputs of the first layers (forward pre-hooks); returns the scales."""
    table = scales(model, c)
    for name, v in table.items():
        conv = model.get_submodule(name)
        if conv.bias is not None:
            raise ValueError(f"{name} has a bias: its input scaling would not fold")
        shape = (1, -1) + (1,) * (conv.weight.dim() - 2)

        def hook(_module, args, v=v, shape=shape):
            return (args[0] * v.to(args[0].dtype).view(shape),)

        conv.register_forward_pre_hook(hook)
    return table


def folded_state_dict(model, table):
    """The model's state_dict with each scaled layer's weight columns multiplied by its scales:
    weights for the raw inputs, in the official layout."""
    state = {k: v.detach().clone() for k, v in model.state_dict().items()}
    for name, v in table.items():
        w = state[name + ".weight"]
        state[name + ".weight"] = w * v.view((1, -1) + (1,) * (w.dim() - 2)).to(w.dtype)
    return state
