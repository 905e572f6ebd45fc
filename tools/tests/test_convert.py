"""The converter on checkpoints the reference saves in the official layout (docs/pvn3d-notes.md
5.1): a YCB head (22 classes) and a LineMOD head (2 classes), in the tiny configuration to keep
them small, and broken ones that must be refused with every problem listed."""

import io
import os
import subprocess
import sys
import tempfile
import unittest
from contextlib import redirect_stderr, redirect_stdout

import numpy as np
import torch

import convert_checkpoint
from pvn3d_ref import calibrate, checkpoint, model_file
from pvn3d_ref import config as cfg
from pvn3d_ref.model import PVN3D, is_unused_key

TOOLS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
YCB_SYMMETRIC = [13, 16, 19, 20, 21]


def official_checkpoint(model):
    """What train_ycb_pvn3d.py's checkpoint_state() saves (num_batches_tracked included)."""
    return {"epoch": 7, "it": 12345, "best_prec": 0.0123, "model_state": model.state_dict(),
            "optimizer_state": {"state": {}, "param_groups": [{"lr": 1e-3, "params": [0, 1]}]}}


def write_object_files(root, names, seed):
    """classes.txt, radius.txt and kps/{name}/{farthest,corners}.txt as in the official repo."""
    rng = np.random.RandomState(seed)
    with open(os.path.join(root, "classes.txt"), "w") as f:
        f.write("\n".join(names) + "\n")
    np.savetxt(os.path.join(root, "radius.txt"), rng.uniform(0.05, 0.2, len(names)))
    for name in names:
        d = os.path.join(root, "kps", name)
        os.makedirs(d)
        np.savetxt(os.path.join(d, "farthest.txt"), rng.uniform(-0.1, 0.1, (8, 3)))
        h = rng.uniform(0.02, 0.1, 3)
        corners = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]) * h
        np.savetxt(os.path.join(d, "corners.txt"), corners)


class _RunsCode:
    """Unpickling this would create `path`: what a malicious checkpoint does."""

    def __init__(self, path):
        self.path = path

    def __reduce__(self):
        return (os.makedirs, (self.path,))


class _ConverterFixture(unittest.TestCase):
    """Checkpoints and object files made once per test class (no tests of its own)."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.root = cls.tmp.name
        cls.models = {}
        for dataset, names in (("ycb", [f"{i:03d}_object" for i in range(1, 22)]),
                               ("linemod", ["ape"])):
            d = os.path.join(cls.root, dataset)
            os.makedirs(d)
            write_object_files(d, names, seed=len(names))
            torch.manual_seed(len(names))
            m = PVN3D(cfg.tiny(len(names) + 1))
            calibrate.randomise(m, len(names))
            cls.models[dataset] = m
            torch.save(official_checkpoint(m), os.path.join(d, "ckpt.pth.tar"))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def args(self, dataset, ckpt=None, out="out.pvn3d", extra=()):
        d = os.path.join(self.root, dataset)
        return ["--checkpoint", ckpt or os.path.join(d, "ckpt.pth.tar"), "--config", "tiny",
                "--classes", os.path.join(d, "classes.txt"), "--keypoints-dir",
                os.path.join(d, "kps"), "--radius", os.path.join(d, "radius.txt"),
                "--out", os.path.join(self.root, out), *extra]

    def convert(self, args):
        """(exit code, stdout, stderr) of the CLI's main()."""
        out, err = io.StringIO(), io.StringIO()
        with redirect_stdout(out), redirect_stderr(err):
            rc = convert_checkpoint.main(args)
        return rc, out.getvalue(), err.getvalue()

    def save(self, obj, name, **kw):
        p = os.path.join(self.root, name)
        torch.save(obj, p, **kw)
        return p

    def check_every_tensor(self, path, model):
        c, tensors, meta = model_file.read(path)
        want = model.inference_state_dict()
        self.assertEqual(set(tensors), set(want))
        for k, v in want.items():
            np.testing.assert_array_equal(tensors[k], v.numpy(), err_msg=k)
        return c, meta


class ConvertTest(_ConverterFixture):
    def test_ycb_checkpoint(self):
        sym = ",".join(map(str, YCB_SYMMETRIC))
        rc, out, err = self.convert(self.args("ycb", out="ycb.pvn3d", extra=["--symmetric", sym]))
        self.assertEqual(rc, 0, err)
        self.assertIn("dropped", out)
        c, meta = self.check_every_tensor(os.path.join(self.root, "ycb.pvn3d"), self.models["ycb"])
        self.assertEqual(c["num_classes"], 22)
        self.assertEqual(meta["classes"][0], "background")
        self.assertEqual([i + 1 for i, o in enumerate(meta["objects"]) if o["symmetric"]],
                         YCB_SYMMETRIC)
        self.assertEqual(meta["input"]["channel_order"], "rgb")
        self.assertTrue(meta["voting"]["use_center_filter"])
        radii = np.loadtxt(os.path.join(self.root, "ycb", "radius.txt"))
        np.testing.assert_allclose([o["radius"] for o in meta["objects"]], radii)
        kps = np.loadtxt(os.path.join(self.root, "ycb", "kps", "005_object", "farthest.txt"))
        np.testing.assert_allclose(meta["objects"][4]["keypoints"], kps)
        self.assertIn("sha256", meta["source"])

    def test_linemod_checkpoint_through_the_command_line(self):
        args = self.args("linemod", out="lm.pvn3d")
        r = subprocess.run([sys.executable, os.path.join(TOOLS, "convert_checkpoint.py"), *args],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("linemod conventions", r.stdout)
        c, meta = self.check_every_tensor(os.path.join(self.root, "lm.pvn3d"),
                                          self.models["linemod"])
        self.assertEqual(c["num_classes"], 2)
        self.assertEqual(meta["input"]["channel_order"], "bgr")
        self.assertFalse(meta["voting"]["refine_mask"])
        corners = np.loadtxt(os.path.join(self.root, "linemod", "kps", "ape", "corners.txt"))
        np.testing.assert_allclose(meta["objects"][0]["center"], corners.mean(axis=0))

    def test_module_prefix_bare_state_dict_and_legacy_format(self):
        m = self.models["linemod"]
        prefixed = {"module." + k: v for k, v in m.state_dict().items()}
        cases = {
            "prefixed": self.save(dict(official_checkpoint(m), model_state=prefixed), "p.pth.tar"),
            "bare": self.save(m.state_dict(), "bare.pth.tar"),
            "legacy": self.save(official_checkpoint(m), "legacy.pth.tar",
                                _use_new_zipfile_serialization=False),
        }
        for name, ckpt in cases.items():
            with self.subTest(name):
                rc, out, err = self.convert(self.args("linemod", ckpt, out=name + ".pvn3d"))
                self.assertEqual(rc, 0, err)
                self.check_every_tensor(os.path.join(self.root, name + ".pvn3d"), m)
                if name == "prefixed":
                    self.assertIn("stripped 'module.'", out)

    def test_broken_checkpoint_lists_every_problem(self):
        state = dict(self.models["ycb"].state_dict())
        del state["pointnet2.SA_modules.1.mlps.0.layer2.normlayer.bn.running_var"]
        state["CtrOf_layer.3.conv.weight"] = torch.zeros(4, 16, 1)
        state["rgbd_feat.conv5.weight"] = torch.zeros(3)
        state["cnn.model.up_2.conv.2.running_mean"] = torch.full((16,), float("nan"))
        ckpt = self.save(dict(official_checkpoint(self.models["ycb"]), model_state=state),
                         "broken.pth.tar")
        rc, _, err = self.convert(self.args("ycb", ckpt, out="broken.pvn3d"))
        self.assertEqual(rc, 1)
        for part in ("4 problems",
                     "missing pointnet2.SA_modules.1.mlps.0.layer2.normlayer.bn.running_var [24]",
                     "shape of CtrOf_layer.3.conv.weight is [4, 16, 1], expected [3, 16, 1]",
                     "unexpected rgbd_feat.conv5.weight [3]",
                     "cnn.model.up_2.conv.2.running_mean holds a NaN"):
            self.assertIn(part, err)
        self.assertFalse(os.path.exists(os.path.join(self.root, "broken.pvn3d")))

    def test_a_linemod_checkpoint_with_ycb_classes_names_the_head(self):
        ckpt = os.path.join(self.root, "linemod", "ckpt.pth.tar")
        rc, _, err = self.convert(self.args("ycb", ckpt, out="mixed.pvn3d"))
        self.assertEqual(rc, 1)
        self.assertIn("shape of SEG_layer.3.conv.weight is [2, 16, 1], expected [22, 16, 1]", err)
        self.assertIn("shape of SEG_layer.3.conv.bias is [2], expected [22]", err)

    def test_refuses_a_pickle_that_would_run_code(self):
        marker = os.path.join(self.root, "ran")
        # The float comes first, so torch 1.13's weights-only loader gives up and the restricted
        # fallback meets the payload.
        evil = self.save({"best_prec": 0.5, "model_state": self.models["linemod"].state_dict(),
                          "x": _RunsCode(marker)}, "evil.pth.tar")
        legacy = self.save({"model_state": {}, "x": _RunsCode(marker)}, "evil_legacy.pth.tar",
                           _use_new_zipfile_serialization=False)
        numpy_scalar = self.save({"model_state": {}, "best_prec": np.float64(1.0)}, "np.pth.tar")
        for path in (evil, legacy, numpy_scalar):
            with self.subTest(os.path.basename(path)):
                rc, _, err = self.convert(self.args("linemod", path, out="evil.pvn3d"))
                self.assertEqual(rc, 1)
                self.assertIn("refused: it holds more than tensors and plain data", err)
                self.assertFalse(os.path.exists(marker))

    def test_refuses_bad_object_files(self):
        d = os.path.join(self.root, "ycb")
        bad = os.path.join(self.root, "badkps")
        subprocess.run(["cp", "-r", os.path.join(d, "kps"), bad], check=True)
        np.savetxt(os.path.join(bad, "003_object", "farthest.txt"), np.zeros((7, 3)))
        rc, _, err = self.convert(self.args("ycb", extra=["--keypoints-dir", bad]))
        self.assertEqual(rc, 1)
        self.assertIn("7 x 3 numbers, expected 8 x 3", err)
        np.savetxt(os.path.join(bad, "003_object", "farthest.txt"), np.full((8, 3), np.nan))
        rc, _, err = self.convert(self.args("ycb", extra=["--keypoints-dir", bad]))
        self.assertIn("NaN", err)
        radius = os.path.join(self.root, "radius20.txt")
        np.savetxt(radius, np.ones(20))
        rc, _, err = self.convert(self.args("ycb", extra=["--radius", radius]))
        self.assertIn("20 radius values for 21 objects", err)
        rc, _, err = self.convert(self.args("linemod", extra=["--symmetric", "2"]))
        self.assertIn("symmetric class ids [2] are not in 1..1", err)


class ConverterGuidanceTest(_ConverterFixture):
    """What a user with the official repository's files meets: notes for made-up values, warnings
    for unit mistakes, the classes file's background line, symmetric ids, a wrong --config, and
    LineMOD's models_info.yml."""

    def test_every_defaulted_value_is_noted(self):
        args = [a for a in self.args("ycb", out="defaults.pvn3d")]
        i = args.index("--radius")
        del args[i:i + 2]
        rc, out, err = self.convert(args)
        self.assertEqual(rc, 0, err)
        self.assertIn("no --radius: each radius is half the diagonal of corners.txt's box", out)
        self.assertIn("no --diameters or --models-info: each diameter is the diagonal", out)
        _, meta = self.check_every_tensor(os.path.join(self.root, "defaults.pvn3d"),
                                          self.models["ycb"])
        corners = np.loadtxt(os.path.join(self.root, "ycb", "kps", "004_object", "corners.txt"))
        diagonal = np.linalg.norm(corners.max(axis=0) - corners.min(axis=0))
        self.assertAlmostEqual(meta["objects"][3]["radius"], diagonal / 2)
        self.assertAlmostEqual(meta["objects"][3]["diameter"], diagonal)
        self.assertIn(f"004_object {diagonal / 2:.4f} m", out)

    def test_radii_that_look_like_millimetres(self):
        radii = np.loadtxt(os.path.join(self.root, "ycb", "radius.txt"))
        metres_by_mistake = os.path.join(self.root, "radius_x20.txt")
        np.savetxt(metres_by_mistake, radii * 20)  # 1 - 4 "metres": suspicious, still possible
        rc, out, err = self.convert(self.args("ycb", out="big.pvn3d",
                                              extra=["--radius", metres_by_mistake]))
        self.assertEqual(rc, 0, err)
        self.assertIn("warning: radius of", err)
        self.assertIn("millimetres given as metres?", err)
        millimetres = os.path.join(self.root, "radius_mm.txt")
        np.savetxt(millimetres, radii * 1000)
        rc, _, err = self.convert(self.args("ycb", out="mm.pvn3d", extra=["--radius", millimetres]))
        self.assertEqual(rc, 1)
        self.assertIn("larger than a 10 m object (millimetres given as metres?)", err)
        self.assertFalse(os.path.exists(os.path.join(self.root, "mm.pvn3d")))

    def test_a_background_line_in_the_classes_file_is_named(self):
        d = os.path.join(self.root, "ycb")
        with open(os.path.join(d, "classes.txt")) as f:
            names = f.read().split()
        with_background = os.path.join(self.root, "classes_bg.txt")
        with open(with_background, "w") as f:
            f.write("\n".join(["background"] + names) + "\n")
        rc, _, err = self.convert(self.args("ycb", extra=["--classes", with_background]))
        self.assertEqual(rc, 1)
        self.assertIn(f"{with_background}: line 1 is 'background': list the objects only", err)
        self.assertNotIn("radius values", err)

    def test_symmetric_ids_are_checked_against_the_classes(self):
        for spec, message in (("0", "symmetric class ids [0] are not in 1..21"),
                              ("13,x", "'x' is not a class id"),
                              ("13,13", "ids [13] appear twice"),
                              ("22", "symmetric class ids [22] are not in 1..21")):
            with self.subTest(spec):
                rc, _, err = self.convert(self.args("ycb", extra=["--symmetric", spec]))
                self.assertEqual(rc, 1)
                self.assertIn(message, err)
        rc, out, err = self.convert(self.args("ycb", out="sym.pvn3d", extra=["--symmetric", "13,16"]))
        self.assertEqual(rc, 0, err)
        self.assertIn("symmetric: 13 013_object, 16 016_object", out)

    def test_a_wrong_configuration_names_the_one_that_fits(self):
        args = self.args("ycb")
        args[args.index("--config") + 1] = "full"
        rc, _, err = self.convert(args)
        self.assertEqual(rc, 1)
        self.assertIn("the checkpoint fits the 'tiny' configuration: pass --config tiny", err)
        listed = [line for line in err.splitlines() if line.startswith("  ") and "..." not in line]
        self.assertLessEqual(len(listed), checkpoint.MAX_LISTED_PROBLEMS + 1)  # + the hint
        self.assertRegex(err, r"\.\.\. and [0-9]+ more")

    def test_a_checkpoint_with_another_class_count_says_so(self):
        ckpt = os.path.join(self.root, "linemod", "ckpt.pth.tar")
        rc, _, err = self.convert(self.args("ycb", ckpt, out="mixed.pvn3d"))
        self.assertEqual(rc, 1)
        self.assertIn("the checkpoint's heads are for 2 classes (1 object and the background), "
                      "--classes lists 21 objects", err)

    def test_linemod_models_info_gives_the_diameters(self):
        yml = os.path.join(self.root, "models_info.yml")
        with open(yml, "w") as f:  # the layout of LineMOD's dataset_config/models_info.yml
            f.write("1: {diameter: 102.09865663, min_x: -37.9343, min_y: -38.7996, min_z: "
                    "-45.8845, size_x: 75.8686, size_y: 77.5992, size_z: 91.769}\n"
                    "2: {diameter: 247.50624233, min_x: -107.83500, min_y: -60.9279, min_z: "
                    "-109.705, size_x: 215.67000, size_y: 121.85600, size_z: 219.41000}\n")
        rc, out, err = self.convert(self.args("linemod", out="lm_info.pvn3d",
                                              extra=["--models-info", yml]))
        self.assertEqual(rc, 0, err)
        self.assertIn("diameters from", out)
        self.assertIn("LineMOD's ids of the class names", out)
        _, meta = self.check_every_tensor(os.path.join(self.root, "lm_info.pvn3d"),
                                          self.models["linemod"])
        self.assertAlmostEqual(meta["objects"][0]["diameter"], 0.10209865663)
        # A BOP models_info.json with an explicit id; a missing id is named.
        js = os.path.join(self.root, "models_info.json")
        with open(js, "w") as f:
            f.write('{"2": {"diameter": 247.50624233}}')
        rc, _, err = self.convert(self.args("linemod", out="lm_js.pvn3d",
                                            extra=["--models-info", js, "--object-ids", "2"]))
        self.assertEqual(rc, 0, err)
        _, meta = model_file.read(os.path.join(self.root, "lm_js.pvn3d"))[1:]
        self.assertAlmostEqual(meta["objects"][0]["diameter"], 0.24750624233)
        rc, _, err = self.convert(self.args("linemod", extra=["--models-info", js]))
        self.assertEqual(rc, 1)
        self.assertIn("no entry for ape (id 1)", err)


class FullConfigurationKeysTest(unittest.TestCase):
    def test_full_state_dict_fits_and_a_broken_one_is_listed(self):
        c = cfg.full()
        with torch.no_grad():
            state = {k: v for k, v in PVN3D(c).state_dict().items() if not is_unused_key(k)}
        checkpoint.check_state(c, state)
        state["cnn.model.feats.layer3.0.downsample.0.weight"] = torch.zeros(256, 128, 3, 3)
        del state["KpOF_layer.2.normlayer.bn.weight"]
        with self.assertRaises(checkpoint.CheckpointError) as e:
            checkpoint.check_state(c, state)
        self.assertIn("2 problems", str(e.exception))
        self.assertIn("missing KpOF_layer.2.normlayer.bn.weight [256]", str(e.exception))


if __name__ == "__main__":
    unittest.main()
