"""The reference network: its parts against independent computations, and its interface."""

import unittest

import torch
import torch.nn.functional as F
import torchvision

from pvn3d_ref import calibrate, golden
from pvn3d_ref import config as cfg
from pvn3d_ref.densefusion import DenseFusion
from pvn3d_ref.model import PVN3D
from pvn3d_ref.resnet_psp import ResNet


class RgbBranchTest(unittest.TestCase):
    def test_trunk_is_torchvision_resnet34_with_layer3_and_4_at_stride_1(self):
        torch.manual_seed(0)
        ours = ResNet(cfg.full()["resnet"]).eval()
        tv = torchvision.models.resnet34().eval()
        for layer in (tv.layer3, tv.layer4):  # not dilated (docs/pvn3d-notes.md 2): stride 1
            layer[0].conv1.stride = (1, 1)
            layer[0].downsample[0].stride = (1, 1)
        tv.load_state_dict(ours.state_dict())  # same names, same shapes: strict
        x = torch.rand(1, 3, 32, 40) * 255
        with torch.no_grad():
            want = tv.layer4(tv.layer3(tv.layer2(tv.layer1(
                tv.maxpool(tv.relu(tv.bn1(tv.conv1(x))))))))
            got = ours(x)
        self.assertEqual(tuple(got.shape), (1, 512, 4, 5))  # output stride 8
        torch.testing.assert_close(got, want)

    def test_adaptive_pool_bins_follow_the_spec_formula(self):
        # Bin i of s over length L covers [floor(i L / s), ceil((i + 1) L / s)): the shaders'
        # definition; they overlap for L = 80 with s = 3 and 6.
        x = torch.rand(1, 2, 60, 80, dtype=torch.float64)
        for s in (1, 2, 3, 6):
            got = F.adaptive_avg_pool2d(x, s)
            for i in range(s):
                for j in range(s):
                    r0, r1 = (i * 60) // s, -((-(i + 1) * 60) // s)
                    c0, c1 = (j * 80) // s, -((-(j + 1) * 80) // s)
                    want = x[0, :, r0:r1, c0:c1].mean(dim=(1, 2))
                    torch.testing.assert_close(got[0, :, i, j], want)


class FusionTest(unittest.TestCase):
    def test_output_is_feat1_feat2_and_the_mean_over_points(self):
        torch.manual_seed(1)
        c = cfg.tiny()
        df = DenseFusion(c).double()
        rgb = torch.rand(1, 16, 7, dtype=torch.float64)
        cld = torch.rand(1, 16, 7, dtype=torch.float64)
        with torch.no_grad():
            out = df(rgb, cld)[0]
        w = {k: v for k, v in df.state_dict().items()}

        def conv(name, x):
            return torch.relu(w[name + ".weight"][:, :, 0] @ x + w[name + ".bias"][:, None])
        feat_1 = torch.cat([rgb[0], cld[0]])
        feat_2 = torch.cat([conv("conv2_rgb", rgb[0]), conv("conv2_cld", cld[0])])
        g = conv("conv4", conv("conv3", feat_1)).mean(dim=1, keepdim=True).expand(-1, 7)
        torch.testing.assert_close(out, torch.cat([feat_1, feat_2, g]))
        self.assertEqual(out.shape[0], cfg.fused_channels(c))


class ModelTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        golden.setup_determinism()
        cls.c = cfg.tiny()
        cls.model, cls.inputs, _ = golden.build(cls.c, 1)
        cls.out, _ = golden.run(cls.model, cls.inputs)

    def test_output_shapes_and_values(self):
        n = self.c["num_points"]
        self.assertEqual(tuple(self.out["seg"].shape), (4, n))
        self.assertEqual(tuple(self.out["kp"].shape), (24, n))
        self.assertEqual(tuple(self.out["ctr"].shape), (3, n))
        for k, v in self.out.items():
            if v.is_floating_point():
                self.assertTrue(torch.isfinite(v).all(), k)
        # Calibrated weights: outputs of order 1-10 and every class predicted somewhere.
        self.assertLess(float(self.out["seg"].abs().max()), 100)
        self.assertEqual(len(torch.unique(self.out["seg"].argmax(0))), 4)

    def test_embedding_is_gathered_at_choose(self):
        rgb, _, choose = self.inputs
        emb = self.out["rgb_emb_map"]
        v, u = choose // rgb.shape[2], choose % rgb.shape[2]
        torch.testing.assert_close(self.out["rgb_emb"], emb[:, v, u])

    def test_float64_agrees_and_point_decisions_are_identical(self):
        stats = golden.float64_study(self.model, self.inputs, self.out)
        for k in golden.OUTPUTS:
            self.assertLess(stats[k]["rel_to_max"], 1e-4, k)
        self.assertEqual(stats["sa1_fps_idx"]["mismatches"], 0)
        self.assertEqual(stats["sa2_ball_idx1"]["mismatches"], 0)

    def test_deterministic(self):
        with torch.no_grad():
            again = self.model(*self.inputs)
        for k in golden.OUTPUTS:
            self.assertTrue(torch.equal(again[k], self.out[k]), k)

    def test_official_state_dict_loads_strictly(self):
        fresh = PVN3D(self.c)
        fresh.load_state_dict(self.model.state_dict(), strict=True)
        fresh.eval()
        with torch.no_grad():
            self.assertTrue(torch.equal(fresh(*self.inputs)["seg"], self.out["seg"]))

    def test_rejects_inputs_of_the_wrong_size(self):
        rgb, cloud, choose = self.inputs
        with self.assertRaisesRegex(ValueError, "cloud"):
            self.model(rgb, cloud.T.contiguous(), choose)
        with self.assertRaisesRegex(ValueError, "pixel index"):
            self.model(rgb, cloud, choose + 48 * 64)

    def test_calibration_keeps_dropout_off_and_bn_in_eval(self):
        self.assertFalse(any(m.training for m in self.model.modules()))
        bn = self.model.SEG_layer[0].normlayer.bn
        self.assertTrue(bool((bn.running_var > 0).all()))
        # Non-zero biases, so a dropped term shows.
        self.assertGreaterEqual(float(self.model.CtrOf_layer[3].conv.bias.abs().min()), 0.02)

    def test_balanced_inputs_scale_dxyz_by_the_radius(self):
        m = PVN3D(self.c)
        calibrate.randomise(m, 3)
        before = m.pointnet2.SA_modules[0].mlps[0].layer0.conv.weight.clone()
        calibrate.balance_inputs(m)
        after = m.pointnet2.SA_modules[0].mlps[0].layer0.conv.weight
        r = self.c["pointnet"]["sa"][0]["scales"][0]["radius"]
        torch.testing.assert_close(after[:, :3], before[:, :3] / r)
        torch.testing.assert_close(after[:, 3:6], before[:, 3:6] / 128)
        torch.testing.assert_close(after[:, 6:], before[:, 6:])


if __name__ == "__main__":
    unittest.main()
