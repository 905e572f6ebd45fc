"""The committed golden files (tests/data/golden_tiny) against the current reference, and the
evidence for the tolerance they are compared with."""

import json
import os
import unittest

import numpy as np
import torch

from pvn3d_ref import config as cfg
from pvn3d_ref import golden, model_file, safetensors_io, sensitivity
from pvn3d_ref.model import PVN3D, is_unused_key

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
GOLDEN = os.path.join(ROOT, "tests", "data", "golden_tiny")
# Regenerated here the files are byte-identical; another CPU (another oneDNN/BLAS code path) sums in
# another order. The CI machine measured 0.29 of the device tolerance on `ctr` (4.1e-4 on values up
# to 21), so the check allows half: the other half stays for the device itself.
SAME_REFERENCE_BUDGET = 0.5
REGENERATE = ("regenerate with: /usr/bin/python3 tools/make_golden.py --config tiny --seed 1 "
              "--out tests/data/golden_tiny")


class GoldenFilesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        golden.setup_determinism()
        cls.c, cls.weights, cls.meta = model_file.read(os.path.join(GOLDEN, "model.pvn3d"))
        cls.io, cls.io_meta = safetensors_io.load(os.path.join(GOLDEN, "io.safetensors"))
        cls.report = json.loads(cls.io_meta["report"])
        cls.model, cls.inputs, _ = golden.build(cls.c, cls.report["seed"])
        cls.out, _ = golden.run(cls.model, cls.inputs)

    def test_small_and_in_the_tiny_configuration(self):
        size = sum(os.path.getsize(os.path.join(GOLDEN, f)) for f in os.listdir(GOLDEN))
        self.assertLess(size, 4 << 20)
        self.assertEqual(self.c, cfg.tiny())
        self.assertEqual(cfg.from_json(self.io_meta["config"]), cfg.tiny())

    def test_io_tensors_and_layouts(self):
        c, n = self.c, self.c["num_points"]
        want = {"rgb": ((3, 48, 64), np.float32), "cloud": ((9, n), np.float32),
                "choose": ((n,), np.int32), "seg": ((4, n), np.float32),
                "kp": ((24, n), np.float32), "ctr": ((3, n), np.float32),
                "sa1_fps_idx": ((128,), np.int32), "sa1_ball_idx0": ((128, 8), np.int32),
                "rgb_emb": ((16, n), np.float32), "fused": ((cfg.fused_channels(c), n), np.float32)}
        for k, (shape, dtype) in want.items():
            self.assertEqual(self.io[k].shape, shape, k)
            self.assertEqual(self.io[k].dtype, dtype, k)
        self.assertEqual(set(self.io), {"rgb", "cloud", "choose", *golden.OUTPUTS,
                                        *golden.INTERMEDIATES})

    def test_files_match_the_current_reference(self):
        for k, v in self.model.inference_state_dict().items():
            np.testing.assert_allclose(self.weights[k], v.numpy(), rtol=1e-4, atol=1e-5,
                                       err_msg=f"{k}: {REGENERATE}")
        want, _ = golden.io_tensors(self.inputs, self.out, 1 << 30)
        for k, v in self.io.items():
            if v.dtype == np.int32:
                np.testing.assert_array_equal(v, want[k], err_msg=f"{k}: {REGENERATE}")
            else:
                s = golden.error_stats(torch.from_numpy(want[k]), torch.from_numpy(v))
                self.assertLess(s["budget"], SAME_REFERENCE_BUDGET, f"{k}: {s}; {REGENERATE}")

    def test_the_model_file_alone_reproduces_the_outputs(self):
        m = PVN3D(self.c)
        missing, unexpected = m.load_state_dict(
            {k: torch.from_numpy(v) for k, v in self.weights.items()}, strict=False)
        self.assertEqual(unexpected, [])
        self.assertTrue(all(is_unused_key(k) for k in missing))
        m.eval()
        inputs = (torch.from_numpy(self.io["rgb"]), torch.from_numpy(self.io["cloud"]),
                  torch.from_numpy(self.io["choose"]).long())
        with torch.no_grad():
            out = m(*inputs)
        for k in golden.OUTPUTS:
            self.assertLess(golden.error_stats(out[k], torch.from_numpy(self.io[k]))["budget"],
                            SAME_REFERENCE_BUDGET, k)

    def test_decisions_have_margins_a_one_ulp_difference_cannot_cross(self):
        for level in golden.decision_margins(self.c, self.inputs[1], self.out):
            self.assertGreater(level["fps_min_gap"], 1e-5, level)
            self.assertGreater(level["ball_min_margin"], 1e-5, level)

    def test_tolerance_sits_between_float32_noise_and_the_smallest_bug(self):
        self.assertEqual(self.report["tolerance"], golden.TOLERANCE)
        noise = golden.float64_study(self.model, self.inputs, self.out)
        for k in golden.OUTPUTS + golden.INTERMEDIATES:
            if "max_abs_err" in noise[k]:  # float tensors: use at most a quarter of the budget
                self.assertLess(noise[k]["budget"], 0.25, k)
                self.assertLess(noise[k]["nmse"], golden.TOLERANCE["nmse"] / 100, k)
            else:
                self.assertEqual(noise[k]["mismatches"], 0, k)
        for name, s in sensitivity.study(self.model, self.inputs, self.out).items():
            self.assertGreater(s["budget"], 10, name)
            self.assertGreater(s["nmse"], golden.TOLERANCE["nmse"] * 100, name)


if __name__ == "__main__":
    unittest.main()
