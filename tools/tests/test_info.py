"""`pvn3d info` counts learned parameters the way PyTorch's parameters() does, and the BatchNorm
running statistics (buffers) apart; checked on the golden model against the reference module."""

import os
import re
import subprocess
import unittest

from pvn3d_ref import model_file
from pvn3d_ref.model import PVN3D, is_unused_key
from tests import built_binaries

GOLDEN_MODEL = os.path.join(built_binaries.ROOT, "tests", "data", "golden_tiny", "model.pvn3d")


@unittest.skipIf(built_binaries.path("PVN3D_CLI") is None, "pvn3d is not built (ctest runs this)")
class InfoTest(unittest.TestCase):
    def test_learned_parameters_and_running_statistics(self):
        c, _, _ = model_file.read(GOLDEN_MODEL)
        m = PVN3D(c)
        learned = sum(p.numel() for n, p in m.named_parameters() if not is_unused_key(n))
        statistics = sum(b.numel() for n, b in m.named_buffers()
                         if n.endswith(("running_mean", "running_var")))
        r = subprocess.run([built_binaries.path("PVN3D_CLI"), "info", GOLDEN_MODEL],
                           capture_output=True, text=True, check=True)
        found = re.search(r"parameters +([0-9]+) learned, plus ([0-9]+) BatchNorm running "
                          r"statistics", r.stdout)
        self.assertIsNotNone(found, r.stdout)
        self.assertEqual(int(found.group(1)), learned)
        self.assertEqual(int(found.group(2)), statistics)
        self.assertIn(f"image {c['width']} x {c['height']} (width x height)", r.stdout)


if __name__ == "__main__":
    unittest.main()
