"""safetensors and model-file reading and writing, including the refusals of model-format.md."""

import json
import os
import struct
import tempfile
import unittest

import numpy as np

from pvn3d_ref import config as cfg
from pvn3d_ref import model_file, safetensors_io, scene


class SafetensorsTest(unittest.TestCase):
    def test_round_trip_layout(self):
        tensors = {"a": np.arange(6, dtype=np.float32).reshape(2, 3),
                   "idx": np.array([3, -1], dtype=np.int32), "e": np.zeros((0,), np.float32)}
        blob = safetensors_io.dumps(tensors, {"k": "v"})
        (n,) = struct.unpack("<Q", blob[:8])
        self.assertEqual(n % 8, 0)
        header = json.loads(blob[8:8 + n])
        self.assertEqual(header["a"], {"dtype": "F32", "shape": [2, 3], "data_offsets": [0, 24]})
        self.assertEqual(header["__metadata__"], {"k": "v"})
        self.assertEqual(blob[8 + n:8 + n + 24], tensors["a"].tobytes())
        got, meta = safetensors_io.loads(blob)
        self.assertEqual(meta, {"k": "v"})
        for k, v in tensors.items():
            np.testing.assert_array_equal(got[k], v)
            self.assertEqual(got[k].dtype, v.dtype)

    def test_refuses_malformed_files(self):
        good = safetensors_io.dumps({"a": np.ones(4, np.float32), "b": np.ones(2, np.float32)})
        (n,) = struct.unpack("<Q", good[:8])
        header = json.loads(good[8:8 + n])

        def with_header(h):
            text = json.dumps(h).encode()
            return struct.pack("<Q", len(text)) + text + good[8 + n:]
        cases = {
            "shorter than": b"\x01\x02",
            "past the end": struct.pack("<Q", 1 << 40) + b"{}",
            "not JSON": struct.pack("<Q", 3) + b"{x}",
            "unsupported dtype": with_header({**header, "a": {**header["a"], "dtype": "BF16"}}),
            "do not fit shape": with_header({**header, "a": {**header["a"], "shape": [5]}}),
            "leave the data": with_header({**header, "b": {**header["b"],
                                                          "data_offsets": [16, 64]}}),
            "overlap": with_header({**header, "b": {**header["b"], "data_offsets": [8, 16]}}),
            "not a list of sizes": with_header({**header, "a": {**header["a"], "shape": [-4]}}),
        }
        for message, blob in cases.items():
            with self.subTest(message), self.assertRaisesRegex(ValueError, message):
                safetensors_io.loads(blob)


class ModelFileTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import torch
        from pvn3d_ref.model import PVN3D
        cls.c = cfg.tiny()
        torch.manual_seed(0)
        cls.tensors = {k: v.numpy().copy() for k, v in PVN3D(cls.c).inference_state_dict().items()}
        cls.objects = [dict(o) for o in scene.objects()]
        cls.classes = ["background"] + [o["name"] for o in cls.objects]
        cls.tmp = tempfile.TemporaryDirectory()

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.tmp.name, name)

    def test_round_trip(self):
        p = self.path("m.pvn3d")
        model_file.write(p, self.c, self.tensors, self.classes, self.objects, "linemod", "test")
        c, tensors, meta = model_file.read(p)
        self.assertEqual(c, self.c)
        self.assertEqual(list(tensors), list(model_file.expected_shapes(self.c)))
        for k, v in self.tensors.items():
            np.testing.assert_array_equal(tensors[k], v)
        self.assertEqual(meta["input"]["channel_order"], "bgr")
        self.assertEqual(meta["voting"], model_file.PRESETS["linemod"]["voting"])
        self.assertEqual(meta["objects"], self.objects)
        self.assertFalse(any(k.startswith("cnn.model.final_seg") for k in tensors))

    def test_refuses_tensors_and_objects_that_do_not_fit(self):
        t = dict(self.tensors)
        del t["cnn.model.final.0.bias"]
        t["SEG_layer.3.conv.bias"] = np.zeros(5, np.float32)
        t["extra"] = np.zeros(1, np.float32)
        t["KpOF_layer.3.conv.bias"] = np.full(24, np.nan, np.float32)
        objects = [dict(o) for o in self.objects]
        objects[1]["corners"] = objects[1]["corners"][:7]
        with self.assertRaises(ValueError) as e:
            model_file.write(self.path("bad.pvn3d"), self.c, t, self.classes, objects)
        msg = str(e.exception)
        for part in ("missing cnn.model.final.0.bias", "shape of SEG_layer.3.conv.bias is [5]",
                     "unexpected extra", "KpOF_layer.3.conv.bias holds a NaN",
                     "object 2 (box_2): corners must be 8"):
            self.assertIn(part, msg)
        self.assertFalse(os.path.exists(self.path("bad.pvn3d")))

    def test_read_refuses_missing_metadata_and_non_f32(self):
        p = self.path("raw.safetensors")
        safetensors_io.save(p, {"x": np.zeros(1, np.float32)}, {"format": "pvn3d-vk-model"})
        with self.assertRaisesRegex(ValueError, "missing metadata format_version"):
            model_file.read(p)
        p2 = self.path("f64.pvn3d")
        model_file.write(p2, self.c, self.tensors, self.classes, self.objects)
        tensors, meta = safetensors_io.load(p2)
        tensors["rgbd_feat.conv3.bias"] = tensors["rgbd_feat.conv3.bias"].astype(np.float64)
        safetensors_io.save(p2, tensors, meta)
        with self.assertRaisesRegex(ValueError, "rgbd_feat.conv3.bias is not F32"):
            model_file.read(p2)


if __name__ == "__main__":
    unittest.main()
