"""The Python configurations and module names against the C++ definitions (host/)."""

import json
import unittest

import numpy as np
import torch

from pvn3d_ref import config as cfg
from pvn3d_ref.model import PVN3D, is_unused_key
from tests import cpp_dump

PY_CONFIGS = {"full": lambda: cfg.full(), "full_2": lambda: cfg.full(2),
              "tiny": lambda: cfg.tiny(), "tiny_2": lambda: cfg.tiny(2),
              "compact": lambda: cfg.compact()}


def as_float32_radii(c):
    """The config with radii rounded to float32: C++ stores them as float, so its JSON holds
    0.017500000074505806 where Python writes 0.0175; both are the same float32."""
    c = cfg.from_json(c)
    for level in c["pointnet"]["sa"]:
        for s in level["scales"]:
            s["radius"] = float(np.float32(s["radius"]))
    return c


class ConfigTest(unittest.TestCase):
    def test_derived_widths_of_the_full_configuration(self):
        c = cfg.full()
        self.assertEqual(cfg.fused_channels(c), 1792)
        self.assertEqual([cfg.fp_in_channels(c, i) for i in range(4)], [262, 608, 768, 1536])
        self.assertEqual(cfg.sa_out_channels(c["pointnet"]["sa"][0]), 96)

    def test_json_round_trip(self):
        for make in PY_CONFIGS.values():
            c = make()
            self.assertEqual(cfg.from_json(cfg.to_json(c)), c)

    def test_validation_names_the_field(self):
        c = cfg.tiny()
        c["pointnet"]["sa"][2]["npoint"] = 100  # more than SA2's 64
        with self.assertRaisesRegex(ValueError, r"pointnet.sa\[2\].npoint"):
            cfg.validate(c)
        c = cfg.tiny()
        c["height"] = 50
        with self.assertRaisesRegex(ValueError, "multiples of 8"):
            cfg.validate(c)
        c = cfg.tiny()
        del c["heads"]["kp"]
        with self.assertRaisesRegex(ValueError, "heads.kp"):
            cfg.validate(c)

    def test_parameter_counts_of_spec_2_6(self):
        for classes, total, used in ((22, 39185800, 38599924), (2, 39183220, 38597344)):
            m = PVN3D(cfg.full(classes))
            self.assertEqual(sum(p.numel() for p in m.parameters()), total)
            # At inference: without fc, final_seg, classifier (586,876 parameters).
            self.assertEqual(sum(v.numel() for k, v in m.named_parameters()
                                 if not is_unused_key(k)), used)


@unittest.skipIf(cpp_dump.load() is None, "build/tests/pvn3d_config_dump is not built")
class MatchesCppTest(unittest.TestCase):
    def test_configurations_equal_network_config_cpp(self):
        for name, make in PY_CONFIGS.items():
            with self.subTest(name):
                self.assertEqual(as_float32_radii(make()),
                                 as_float32_radii(cpp_dump.load()["configs"][name]))

    def test_python_json_loads_in_cpp_unchanged(self):
        for name, make in PY_CONFIGS.items():
            with self.subTest(name):
                c = make()
                self.assertEqual(as_float32_radii(cpp_dump.parse(cfg.to_json(c))),
                                 as_float32_radii(c))
        bad = cfg.tiny()
        bad["pointnet"]["sa"][0]["npoint"] = 1000
        with self.assertRaisesRegex(ValueError, r"pointnet.sa\[0\].npoint"):
            cpp_dump.parse(json.dumps(bad))

    def test_state_dict_keys_and_shapes_equal_expected_weights(self):
        for name, make in PY_CONFIGS.items():
            with self.subTest(name):
                with torch.no_grad():
                    sd = PVN3D(make()).state_dict()
                py = [(k, list(v.shape)) for k, v in sd.items()
                      if not k.endswith("num_batches_tracked")]
                cpp = [(w["key"], w["shape"]) for w in cpp_dump.load()["weights"][name]]
                self.assertEqual(py, cpp)  # same keys, same shapes, same (official) order
                unused = {w["key"] for w in cpp_dump.load()["weights"][name] if not w["used"]}
                self.assertEqual({k for k, _ in py if is_unused_key(k)}, unused)


if __name__ == "__main__":
    unittest.main()
