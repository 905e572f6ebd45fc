"""Training pieces: the input scaling folds exactly, the losses and the augmentation."""

import unittest

import numpy as np
import torch

from pvn3d_ref import augment, input_scaling, losses
from pvn3d_ref import config as cfg
from pvn3d_ref.model import PVN3D


def random_inputs(c, seed):
    g = torch.Generator().manual_seed(seed)
    n = c["num_points"]
    xyz = torch.rand(3, n, generator=g) * 0.2 + torch.tensor([[0.0], [0.0], [0.7]])
    colour = torch.randint(0, 256, (3, n), generator=g).float()
    normals = torch.nn.functional.normalize(torch.randn(3, n, generator=g), dim=0)
    rgb = torch.randint(0, 256, (3, c["height"], c["width"]), generator=g).float()
    choose = torch.randperm(c["height"] * c["width"], generator=g)[:n]
    return rgb, torch.cat([xyz, colour, normals]), choose


class InputScalingTest(unittest.TestCase):
    def test_folded_weights_on_raw_inputs_equal_the_scaled_model(self):
        torch.manual_seed(3)
        c = cfg.tiny()
        scaled = PVN3D(c)
        table = input_scaling.install(scaled, c)
        scaled.eval()
        plain = PVN3D(c)
        plain.load_state_dict(input_scaling.folded_state_dict(scaled, table))
        plain.eval()
        inputs = random_inputs(c, 5)
        with torch.no_grad():
            a, b = scaled(*inputs), plain(*inputs)
        for k in ("seg", "kp", "ctr"):
            np.testing.assert_allclose(a[k].numpy(), b[k].numpy(), rtol=1e-4, atol=1e-4,
                                       err_msg=k)
        # The scales really act: the same weights without folding give other outputs.
        unfolded = PVN3D(c)
        unfolded.load_state_dict(scaled.state_dict())
        unfolded.eval()
        with torch.no_grad():
            self.assertGreater(float((unfolded(*inputs)["kp"] - a["kp"]).abs().max()), 1e-2)

    def test_scales_name_the_columns_they_scale(self):
        c = cfg.tiny()
        table = input_scaling.scales(PVN3D(c), c)
        sa0 = table["pointnet2.SA_modules.0.mlps.0.layer0.conv"]
        r = c["pointnet"]["sa"][0]["scales"][0]["radius"]
        np.testing.assert_allclose(sa0.numpy(), [1 / r] * 3 + [1 / 255] * 3 + [1] * 3, rtol=1e-6)
        fp0 = table["pointnet2.FP_modules.0.mlp.layer0.conv"]
        self.assertTrue(bool((fp0[:-6] == 1).all()))
        np.testing.assert_allclose(fp0[-6:].numpy(), [1 / 255] * 3 + [1] * 3, rtol=1e-6)


class LossTest(unittest.TestCase):
    def test_focal_loss_matches_its_definition(self):
        logits = torch.tensor([[[2.0, -1.0], [0.5, 1.0], [-1.0, 0.0]]])  # [1, 3 classes, 2]
        labels = torch.tensor([[0, 2]])
        p = torch.softmax(logits, dim=1)
        want = np.mean([-(1 - p[0, 0, 0]) ** 2 * torch.log(p[0, 0, 0]),
                        -(1 - p[0, 2, 1]) ** 2 * torch.log(p[0, 2, 1])])
        self.assertAlmostEqual(float(losses.focal_loss(logits, labels)), float(want), places=6)

    def test_offset_loss_counts_foreground_points_only(self):
        pred = torch.zeros(1, 1, 3, 4)
        target = torch.tensor([[[[1.0, 1.0, 5.0, 5.0], [0, 0, 5, 5], [0, 0, 5, 5]]]])
        labels = torch.tensor([[1, 1, 0, 0]])
        self.assertAlmostEqual(float(losses.offset_l1_loss(pred, target, labels)),
                               2.0 / (2 + 1e-3), places=5)


class AugmentTest(unittest.TestCase):
    def test_deterministic_integer_images_in_range(self):
        rgb = torch.randint(0, 256, (2, 3, 16, 24)).float()
        a = augment.augment(rgb, torch.Generator().manual_seed(7))
        b = augment.augment(rgb, torch.Generator().manual_seed(7))
        self.assertTrue(torch.equal(a, b))
        self.assertTrue(bool(((a >= 0) & (a <= 255) & (a == a.round())).all()))
        self.assertFalse(torch.equal(a, rgb))


if __name__ == "__main__":
    unittest.main()
