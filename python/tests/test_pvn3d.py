"""The Python module (python/pvn3d_module.cpp) on the shipped model and scene: poses against the
scene's BOP ground truth, arrays of every accepted layout against the packed one, frames in
flight, and errors as Python exceptions with pvn3d's messages. Run by ctest (python.module) with
PYTHONPATH=build/python on /usr/bin/python3."""
import json
import os
import pathlib

import numpy as np
import pytest
from PIL import Image

import pvn3d

ROOT = pathlib.Path(os.environ.get("PVN3D_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
MODEL = str(ROOT / "models" / "compact.pvn3d")
SCENE = ROOT / "models" / "sample_scene"
FRAME = SCENE / "test" / "000000"
# The shipped model's ADD-S stays under 4 cm on this scene (tests/runtime/shipped_model_test.cpp);
# the object origin's translation gets 5 cm.
MAX_ERROR_M = 0.05


@pytest.fixture(scope="module")
def frame():
    rgb = np.asarray(Image.open(FRAME / "rgb" / "000000.png").convert("RGB"))
    depth = np.asarray(Image.open(FRAME / "depth" / "000000.png")).astype(np.uint16)
    cam = json.loads((SCENE / "camera.json").read_text())
    K = np.array([[cam["fx"], 0, cam["cx"]], [0, cam["fy"], cam["cy"]], [0, 0, 1]])
    # BOP's depth_scale is millimetres per unit; pvn3d's, units per metre.
    return rgb, depth, K, 1000.0 / cam["depth_scale"]


@pytest.fixture(scope="module")
def estimator():
    return pvn3d.Estimator(MODEL)


def ground_truth():
    entries = json.loads((FRAME / "scene_gt.json").read_text())["0"]
    return [(e["obj_id"], np.array(e["cam_t_m2c"]) / 1000.0) for e in entries]


def poses(result):
    return [(o.class_id, o.rotation.copy(), o.translation.copy()) for o in result.objects]


def test_version_is_the_librarys():
    assert pvn3d.__version__.count(".") == 2
    assert all(part.isdigit() for part in pvn3d.__version__.split("."))


def test_every_object_of_the_scene_is_found(estimator, frame):
    rgb, depth, K, scale = frame
    r = estimator.estimate(rgb, depth, K, scale)
    assert r.usable, r.reason
    assert r.valid_points == int(np.count_nonzero(depth))
    assert estimator.classes[0] == "background" and len(estimator.classes) == 6
    for obj_id, t in ground_truth():
        errors = [np.linalg.norm(o.translation - t) for o in r.objects if o.class_id == obj_id]
        assert errors and min(errors) < MAX_ERROR_M, (obj_id, errors)
    for o in r.objects:
        assert o.rotation.shape == (3, 3) and o.translation.shape == (3,)
        np.testing.assert_allclose(o.rotation @ o.rotation.T, np.eye(3), atol=1e-6)
        assert o.class_name == estimator.classes[o.class_id]
        assert 0 <= o.score <= 1 and o.keypoints.shape[1] == 3
        # Poses below the default threshold are counted, not reported.
        assert pvn3d.DEFAULT_MIN_CONFIDENCE <= o.confidence <= 1, o.confidence
    assert r.low_confidence >= 0


def test_fp16_features_find_every_object_too(estimator, frame):
    assert estimator.precision == "fp32"  # auto on a CPU device
    half = pvn3d.Estimator(MODEL, precision="fp16")
    assert half.precision == "fp16"
    rgb, depth, K, scale = frame
    r = half.estimate(rgb, depth, K, scale)
    for obj_id, t in ground_truth():
        errors = [np.linalg.norm(o.translation - t) for o in r.objects if o.class_id == obj_id]
        assert errors and min(errors) < MAX_ERROR_M, (obj_id, errors)
    with pytest.raises(ValueError, match="precision must be 'auto', 'fp32' or 'fp16', got 'bf16'"):
        pvn3d.Estimator(MODEL, precision="bf16")


def test_strided_views_rgba_and_k_as_four_numbers_give_the_same_poses(estimator, frame):
    rgb, depth, K, scale = frame
    want = poses(estimator.estimate(rgb, depth, K, scale))
    h, w = depth.shape
    # A crop of a larger image: rows as they lie, with a row stride.
    big_rgb = np.zeros((h + 10, w + 30, 3), np.uint8)
    big_rgb[5:5 + h, 7:7 + w] = rgb
    big_depth = np.full((h + 10, w + 30), 999, np.uint16)
    big_depth[5:5 + h, 7:7 + w] = depth
    views = {
        "crops": (big_rgb[5:5 + h, 7:7 + w], big_depth[5:5 + h, 7:7 + w]),
        "column-major copies": (np.asfortranarray(rgb), np.asfortranarray(depth)),
        "RGBA": (np.dstack([rgb, np.full((h, w), 200, np.uint8)]), depth),
    }
    for name, (c, d) in views.items():
        got = poses(estimator.estimate(c, d, (K[0, 0], K[1, 1], K[0, 2], K[1, 2]), scale))
        assert len(got) == len(want), name
        for (gc, gr, gt), (wc, wr, wt) in zip(got, want):
            assert gc == wc, name
            np.testing.assert_array_equal(gr, wr, err_msg=name)
            np.testing.assert_array_equal(gt, wt, err_msg=name)


def test_float_depth_in_metres(estimator, frame):
    rgb, depth, K, scale = frame
    want = poses(estimator.estimate(rgb, depth, K, scale))
    metres = (depth.astype(np.float64) / scale).astype(np.float32)
    got = poses(estimator.estimate(rgb, metres, K, 1.0))
    assert [c for c, _, _ in got] == [c for c, _, _ in want]
    for (_, _, gt), (_, _, wt) in zip(got, want):
        np.testing.assert_allclose(gt, wt, atol=1e-3)  # float rounding of the depth only


def test_two_frames_in_flight(estimator, frame):
    rgb, depth, K, scale = frame
    want = poses(estimator.estimate(rgb, depth, K, scale))
    t1 = estimator.submit(rgb, depth, K, scale)
    t2 = estimator.submit(rgb, depth, K, scale)
    assert t2 == t1 + 1
    with pytest.raises(ValueError, match="2 frames are in flight already"):
        estimator.submit(rgb, depth, K, scale)
    assert isinstance(estimator.poll(t2), bool)
    for t in (t2, t1):
        got = poses(estimator.wait(t))
        for (gc, gr, gt), (wc, wr, wt) in zip(got, want):
            assert gc == wc
            np.testing.assert_array_equal(gt, wt)
    with pytest.raises(ValueError, match=f"ticket {t1} is not in flight"):
        estimator.wait(t1)


def test_errors_are_python_exceptions_with_pvn3ds_messages(estimator, frame):
    rgb, depth, K, scale = frame
    with pytest.raises(pvn3d.ModelError, match="/nonexistent/model.pvn3d") as e:
        pvn3d.Estimator("/nonexistent/model.pvn3d")
    assert isinstance(e.value, pvn3d.Error) and isinstance(e.value, RuntimeError)
    with pytest.raises(TypeError, match="rgb must be a numpy array of uint8, not float64"):
        estimator.estimate(rgb.astype(np.float64), depth, K, scale)
    with pytest.raises(ValueError, match="rgb must have 3 dimensions"):
        estimator.estimate(rgb[:, :, 0], depth, K, scale)
    with pytest.raises(ValueError, match="the colour image is 80 x 120 but the depth image 160 x 120"):
        estimator.estimate(rgb[:, :80], depth, K, scale)
    with pytest.raises(ValueError, match="K must be a 3x3 matrix"):
        estimator.estimate(rgb, depth, (1.0, 2.0), scale)
    with pytest.raises(ValueError, match="frames_in_flight = 9 must be 1 to 4"):
        pvn3d.Estimator(MODEL, frames_in_flight=9)


def test_the_tracker_follows_the_seeded_objects_on_the_same_frame(estimator, frame):
    rgb, depth, K, scale = frame
    detection = estimator.estimate(rgb, depth, K, scale)
    # Stand-in model points for every class: the corners and centre of a 4 cm cube.
    cube = np.array([[x, y, z] for x in (-0.02, 0.02) for y in (-0.02, 0.02)
                     for z in (-0.02, 0.02)] + [[0.0, 0.0, 0.0]])
    points = [None] + [cube] * (len(estimator.classes) - 1)
    tracker = pvn3d.Tracker(estimator, points, min_confidence=0.0, min_view_fraction=0.0)
    assert tracker.needs_detection
    tracker.seed(detection)
    assert not tracker.needs_detection
    assert tracker.tracked_objects == len(detection.objects)
    t = tracker.track(depth, K, scale)
    assert [o.class_id for o in t.objects] == [o.class_id for o in detection.objects]
    for o, d in zip(t.objects, detection.objects):
        assert o.rotation.shape == (3, 3)
        assert np.linalg.norm(o.translation - d.translation) < 0.1, o.class_name
        assert 0 <= o.confidence <= 1
        assert (o.loss == "none") == (not o.lost)
        assert o.lost or o.frames_tracked == 1
    tracker.seed(detection, keep_better=True)
    assert tracker.tracked_objects == len(detection.objects)


def test_the_tracker_refuses_bad_input_by_name(estimator, frame):
    rgb, depth, K, scale = frame
    with pytest.raises(ValueError, match=r"model_points\[1\] must be None or an N x 3 array"):
        pvn3d.Tracker(estimator, [None, np.zeros((4, 2))])
    tracker = pvn3d.Tracker(estimator, [None, np.zeros((1, 3))])
    with pytest.raises(TypeError, match="depth must be a numpy array of uint16"):
        tracker.track(depth.astype(np.float32), K, scale)
    with pytest.raises(ValueError, match="but the tracker takes"):
        tracker.track(depth[:10, :10].copy(), K, scale)
