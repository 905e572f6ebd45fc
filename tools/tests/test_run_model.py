"""`pvn3d run-model` against the PyTorch reference on the tiny golden model: the inputs written in
PVN3D's own layout (rgb [1, 3, H, W], cld_rgb_nrm [1, N, 9], choose [1, 1, N] int64), as a user
saves them from the official code, and the device's outputs compared with a live forward of the
reference built from the same model file."""

import os
import subprocess
import tempfile
import unittest

import numpy as np
import torch

from pvn3d_ref import golden, model_file, safetensors_io
from pvn3d_ref.model import PVN3D, is_unused_key
from tests import built_binaries

GOLDEN = os.path.join(built_binaries.ROOT, "tests", "data", "golden_tiny")


@unittest.skipIf(built_binaries.path("PVN3D_CLI") is None, "pvn3d is not built (ctest runs this)")
class RunModelTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        golden.setup_determinism()
        cls.c, weights, _ = model_file.read(os.path.join(GOLDEN, "model.pvn3d"))
        cls.model = PVN3D(cls.c)
        missing, unexpected = cls.model.load_state_dict(
            {k: torch.from_numpy(v) for k, v in weights.items()}, strict=False)
        assert not unexpected and all(is_unused_key(k) for k in missing)
        cls.model.eval()
        cls.io, _ = safetensors_io.load(os.path.join(GOLDEN, "io.safetensors"))

    def run_model(self, tensors):
        with tempfile.TemporaryDirectory() as d:
            src, dst = os.path.join(d, "in.safetensors"), os.path.join(d, "out.safetensors")
            safetensors_io.save(src, tensors)
            r = subprocess.run([built_binaries.path("PVN3D_CLI"), "run-model", "--model",
                                os.path.join(GOLDEN, "model.pvn3d"), "--inputs", src, "--out",
                                dst], capture_output=True, text=True,
                               env={**os.environ, "PVN3D_VALIDATION": "1"})
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertNotIn("validation", (r.stdout + r.stderr).lower().replace(
                "validation on", ""))
            out, meta = safetensors_io.load(dst)
        return out, meta, r.stdout

    def assert_conforms(self, got, want, name):
        s = golden.error_stats(torch.from_numpy(np.ascontiguousarray(got)),
                               torch.from_numpy(np.ascontiguousarray(want)))
        self.assertLess(s["budget"], 1.0, f"{name}: {s}")

    def test_official_layout_matches_a_live_pytorch_forward(self):
        rgb = self.io["rgb"]
        cloud = self.io["cloud"]  # [9, N]
        choose = self.io["choose"]
        n = cloud.shape[1]
        # A different point order than the golden file's, so nothing is looked up by position.
        order = np.random.RandomState(3).permutation(n)
        cloud, choose = np.ascontiguousarray(cloud[:, order]), np.ascontiguousarray(choose[order])
        with torch.no_grad():
            want = self.model(torch.from_numpy(rgb), torch.from_numpy(cloud),
                              torch.from_numpy(choose).long())
        out, meta, stdout = self.run_model({
            "rgb": rgb[None], "cld_rgb_nrm": np.ascontiguousarray(cloud.T[None]),
            "choose": choose[None, None].astype(np.int64)})
        self.assertEqual(meta["layout"], "official")
        self.assertIn("PVN3D's layout", stdout)
        k = self.c["num_keypoints"]
        self.assertEqual(out["pred_rgbd_seg"].shape, (1, n, self.c["num_classes"]))
        self.assertEqual(out["pred_kp_of"].shape, (1, k, n, 3))
        self.assertEqual(out["pred_ctr_of"].shape, (1, 1, n, 3))
        # The official layouts: seg transposed, kp viewed [K, 3, N] then permuted to [K, N, 3].
        self.assert_conforms(out["pred_rgbd_seg"][0], want["seg"].numpy().T, "seg")
        self.assert_conforms(out["pred_kp_of"][0],
                             want["kp"].numpy().reshape(k, 3, n).transpose(0, 2, 1), "kp")
        self.assert_conforms(out["pred_ctr_of"][0, 0], want["ctr"].numpy().T, "ctr")

    def test_references_in_the_inputs_are_compared(self):
        # The user's own PyTorch outputs beside the inputs: the command compares them; a wrong one
        # fails it.
        tensors = {"rgb": self.io["rgb"], "cloud": self.io["cloud"], "choose": self.io["choose"],
                   "seg": self.io["seg"], "kp": self.io["kp"]}
        _, _, stdout = self.run_model(tensors)
        self.assertRegex(stdout, r"compare +seg .* PASS")
        self.assertRegex(stdout, r"compare +kp .* PASS")
        wrong = dict(tensors, kp=self.io["kp"] + 0.01)
        with tempfile.TemporaryDirectory() as d:
            src = os.path.join(d, "in.safetensors")
            safetensors_io.save(src, wrong)
            r = subprocess.run([built_binaries.path("PVN3D_CLI"), "run-model", "--model",
                                os.path.join(GOLDEN, "model.pvn3d"), "--inputs", src, "--out",
                                os.path.join(d, "out.safetensors")], capture_output=True,
                               text=True)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertRegex(r.stdout, r"compare +kp .* FAIL")


if __name__ == "__main__":
    unittest.main()
