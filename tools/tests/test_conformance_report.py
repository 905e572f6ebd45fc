"""tools/conformance_report.py: its table from a canned gtest run (a pass, a failure, a skipped
case, integer cases without errors), and a real run of the conformance binary when it is built."""

import json
import os
import subprocess
import sys
import tempfile
import unittest

import conformance_report
from tests import built_binaries

LOG = """[device] llvmpipe (LLVM 15.0.6, 256 bits) (CPU), driver llvmpipe Mesa 22.3.6, Vulkan 1.3.230, validation on
[ RUN      ] table/GemmConformance.MatchesReference/gemm_a
[conformance] gemm_a   n=17 max_abs=1.00e-06 max_rel=2.00e-05 nmse=1.00e-12 bad=0 nan=0 PASS
[       OK ] table/GemmConformance.MatchesReference/gemm_a (3 ms)
[ RUN      ] table/GemmConformance.MatchesReference/gemm_b
[conformance] gemm_b   n=17 max_abs=4.00e-03 max_rel=9.00e-01 nmse=3.00e-05 bad=2 nan=0 FAIL
[  FAILED  ] table/GemmConformance.MatchesReference/gemm_b (3 ms)
[ RUN      ] table/ArgmaxConformance.MatchesReference/argmax_a
[conformance] argmax_a   n=1 bad=0 PASS
[       OK ] table/ArgmaxConformance.MatchesReference/argmax_a (1 ms)
[ RUN      ] tiny/NetworkGolden.Matches/x
[conformance] net_seg   n=2048 max_abs=3.00e-05 max_rel=1.00e-04 nmse=1.00e-11 bad=0 nan=0 PASS
[conformance] net_kp    n=12288 max_abs=5.00e-05 max_rel=2.00e-04 nmse=4.00e-11 bad=0 nan=0 PASS
[       OK ] tiny/NetworkGolden.Matches/x (9 ms)
"""

RESULTS = {"testsuites": [
    {"name": "table/GemmConformance", "testsuite": [
        {"name": "MatchesReference/gemm_a", "status": "RUN", "result": "COMPLETED"},
        {"name": "MatchesReference/gemm_b", "status": "RUN", "result": "COMPLETED",
         "failures": [{"failure": "gemm_b: ..."}]}]},
    {"name": "table/ArgmaxConformance", "testsuite": [
        {"name": "MatchesReference/argmax_a", "status": "RUN", "result": "COMPLETED"},
        {"name": "MatchesReference/argmax_b", "status": "RUN", "result": "SKIPPED"}]},
    {"name": "tiny/NetworkGolden", "testsuite": [
        {"name": "Matches/x", "status": "RUN", "result": "COMPLETED"}]}]}


class ConformanceReportTest(unittest.TestCase):
    def test_table_from_a_canned_run(self):
        r = conformance_report.parse(LOG, RESULTS)
        self.assertTrue(r["device"].startswith("llvmpipe"))
        ops = {e["op"]: e for e in r["ops"]}
        self.assertEqual(set(ops), {"Gemm", "Argmax", "NetworkGolden"})
        self.assertEqual((ops["Gemm"]["cases"], ops["Gemm"]["passed"]), (2, 1))
        self.assertEqual(ops["Gemm"]["failed"], ["table/GemmConformance.MatchesReference/gemm_b"])
        self.assertEqual(ops["Gemm"]["worst"], {"max_abs": 4e-3, "max_rel": 0.9, "nmse": 3e-5})
        # A skipped case is not a pass.
        self.assertEqual((ops["Argmax"]["cases"], ops["Argmax"]["passed"]), (2, 1))
        self.assertEqual(ops["Argmax"]["skipped"], ["table/ArgmaxConformance.MatchesReference/"
                                                    "argmax_b"])
        self.assertEqual(ops["Argmax"]["worst"], {})  # exact comparisons print no error
        self.assertEqual(ops["NetworkGolden"]["worst"]["max_abs"], 5e-5)
        self.assertEqual(r["total"], {"cases": 5, "passed": 3})
        text = conformance_report.table(r)
        self.assertIn("| Gemm | 2 | 1 | 4.00e-03 | 9.00e-01 | 3.00e-05 |", text)
        self.assertIn("| Argmax | 2 | 1 | - | - | - |", text)
        self.assertIn("FAILED table/GemmConformance.MatchesReference/gemm_b", text)
        self.assertIn("SKIPPED table/ArgmaxConformance.MatchesReference/argmax_b", text)

    @unittest.skipIf(built_binaries.path("PVN3D_CONFORMANCE_TESTS") is None,
                     "the conformance tests are not built (ctest runs this)")
    def test_an_unknown_device_is_reported_once(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "r.json")
            r = subprocess.run([sys.executable, conformance_report.__file__, "--binary",
                                built_binaries.path("PVN3D_CONFORMANCE_TESTS"), "--json", out],
                               capture_output=True, text=True,
                               env={**os.environ, "PVN3D_DEVICE": "no-such-gpu"})
            self.assertEqual(r.returncode, 1)
            self.assertIn("no case ran", r.stderr)
            self.assertEqual(r.stderr.count("matches no Vulkan device"), 1, r.stderr)
            with open(out) as f:
                report = json.load(f)
        self.assertEqual(report["total"], {"cases": 0, "passed": 0})
        self.assertIn("no-such-gpu", report["error"])


if __name__ == "__main__":
    unittest.main()
