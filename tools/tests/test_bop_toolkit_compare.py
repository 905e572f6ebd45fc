"""tools/bop_toolkit_compare.py's additions to a toolkit copy: the dataset_params.py entry and the
VSD tolerance land where the toolkit reads them, and the patched code still runs (CI has no
toolkit, so the two functions and the dict are stand-ins with the real files' anchors)."""

import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
import bop_toolkit_compare as btc  # noqa: E402

DATASET_PARAMS = '''
def get_model_params(datasets_path, dataset_name, model_type=None):
    obj_ids = {
        "lm": list(range(1, 16)),
        "xyzibd": [1, 2, 4]
    }[dataset_name]
    symmetric_obj_ids = {
        "lm": [3, 7, 10, 11],
        "xyzibd": [1, 2],
    }[dataset_name]
    return obj_ids, symmetric_obj_ids


def get_split_params(datasets_path, dataset_name, split, split_type=None):
    p = {}
    if dataset_name == "lm":
        p["scene_ids"] = list(range(1, 16))
        p["im_size"] = (640, 480)
    else:
        raise ValueError("Unknown BOP dataset ({}).".format(dataset_name))
    return p
'''

EVAL_BOP19 = '''p = {
    "errors": [
        {
            "vsd_deltas": {
                "hb": 15,
                "ycbv": 15,
            },
        },
    ],
}
'''


class RegisterDataset(unittest.TestCase):
    def test_the_entries_are_read_back_and_others_unchanged(self):
        with tempfile.TemporaryDirectory() as d:
            os.makedirs(os.path.join(d, "bop_toolkit_lib"))
            os.makedirs(os.path.join(d, "scripts"))
            with open(os.path.join(d, "bop_toolkit_lib", "dataset_params.py"), "w") as f:
                f.write(DATASET_PARAMS)
            with open(os.path.join(d, "scripts", "eval_bop19_pose.py"), "w") as f:
                f.write(EVAL_BOP19)
            for _ in range(2):  # a second run adds nothing
                btc.register_dataset(d, "synth", "test", [1, 2, 3], [2], [0, 1], (160, 120))
            ns = {}
            exec(open(os.path.join(d, "bop_toolkit_lib", "dataset_params.py")).read(), ns)
            self.assertEqual(ns["get_model_params"]("", "synth"), ([1, 2, 3], [2]))
            self.assertEqual(ns["get_model_params"]("", "xyzibd"), ([1, 2, 4], [1, 2]))
            self.assertEqual(ns["get_split_params"]("", "synth", "test"),
                             {"scene_ids": [0, 1], "im_size": (160, 120)})
            with self.assertRaises(ValueError):
                ns["get_split_params"]("", "unknown", "test")
            ns = {}
            exec(open(os.path.join(d, "scripts", "eval_bop19_pose.py")).read(), ns)
            self.assertEqual(ns["p"]["errors"][0]["vsd_deltas"],
                             {"synth": 15, "hb": 15, "ycbv": 15})

    def test_names_are_what_the_result_file_parser_reads(self):
        self.assertEqual(btc.toolkit_name("/data/my_synth/"), "mysynth")
        self.assertEqual(btc.toolkit_name("synth-v2"), "synthv2")
        self.assertEqual(btc.split_parts("train_pbr"), ("train", "pbr"))
        self.assertEqual(btc.split_parts("test"), ("test", None))


if __name__ == "__main__":
    unittest.main()
