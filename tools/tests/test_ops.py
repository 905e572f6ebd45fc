"""Point operations against plain-loop versions of the official kernels, including the cases
where a port is most likely to choose differently: ties, skipped points, empty balls."""

import unittest

import numpy as np
import torch

from pvn3d_ref import pointnet2_ops as ops
from tests import kernels_loop


def cloud(n, seed, spread=0.1):
    rng = np.random.RandomState(seed)
    xyz = rng.uniform(-spread, spread, size=(3, n)).astype(np.float32)
    xyz[2] += 0.5
    return xyz


class FpsTest(unittest.TestCase):
    def check(self, xyz, npoint):
        got = ops.furthest_point_sample(torch.from_numpy(xyz), npoint).tolist()
        self.assertEqual(got, kernels_loop.fps(xyz, npoint))
        return got

    def test_random_clouds(self):
        for seed, (n, m) in enumerate([(1, 1), (7, 7), (50, 17), (200, 64)]):
            self.check(cloud(n, seed), m)

    def test_starts_at_zero_and_spreads(self):
        xyz = np.array([[0.5, 0.6, 0.9, 0.51], [0, 0, 0, 0], [1, 1, 1, 1]], dtype=np.float32)
        self.assertEqual(self.check(xyz, 3), [0, 2, 1])

    def test_ties_go_to_the_lowest_index(self):
        # Points 1-4 sit on a unit circle round point 0: every remaining point's distance to the
        # picked set stays 1 (its distance to point 0), so each pick is an exact 4-, 3-, 2-way tie.
        xyz = np.array([[0, 1, 0, -1, 0], [0, 0, 1, 0, -1], [1, 1, 1, 1, 1]], dtype=np.float32)
        self.assertEqual(self.check(xyz, 5), [0, 1, 2, 3, 4])

    def test_near_origin_points_are_never_picked(self):
        xyz = cloud(30, 3)
        xyz[:, [4, 9, 10]] = 0.0  # depth holes back-projected to the origin
        xyz[:, 12] = [0.0, 0.0, 0.0316]  # |p|^2 = 0.000998... <= 1e-3: skipped
        got = self.check(xyz, 20)
        self.assertFalse({4, 9, 10, 12} & set(got[1:]))

    def test_threshold_is_the_double_1e3(self):
        # float32(1e-3) lies above 1e-3, so a point whose float32 |p|^2 is exactly float32(1e-3)
        # is usable (the kernel's `mag <= 1e-3` compares in double).
        target = np.float32(1e-3)
        found = None
        for x in np.arange(0, 200, dtype=np.float32) * np.float32(1e-5):
            z = np.float32(np.sqrt(max(target - x * x, 0)))
            for _ in range(4):
                mag = x * x + np.float32(0) * np.float32(0) + z * z
                if mag == target:
                    found = (x, z)
                    break
                z = np.nextafter(z, np.float32(1) if mag < target else np.float32(0),
                                 dtype=np.float32)
            if found:
                break
        self.assertIsNotNone(found)
        xyz = np.array([[0.0, found[0]], [0.0, 0.0], [0.5, found[1]]], dtype=np.float32)
        self.assertEqual(self.check(xyz, 2), [0, 1])

    def test_first_pick_is_zero_even_if_skipped_and_no_usable_point_gives_zero(self):
        xyz = np.zeros((3, 6), dtype=np.float32)
        xyz[:, 3] = [0.0, 0.0, 0.5]
        self.assertEqual(self.check(xyz, 4), [0, 3, 3, 3])
        self.assertEqual(self.check(np.zeros((3, 5), dtype=np.float32), 3), [0, 0, 0])

    def test_more_picks_than_distinct_points_repeat_the_lowest(self):
        xyz = np.repeat(cloud(3, 5), 2, axis=1)  # duplicates, as wrap padding makes them
        self.check(xyz, 6)


class BallQueryTest(unittest.TestCase):
    def check(self, radius, nsample, xyz, centres):
        got = ops.ball_query(radius, nsample, torch.from_numpy(xyz), torch.from_numpy(centres),
                             chunk=3)
        self.assertEqual(got.tolist(), kernels_loop.ball_query(radius, nsample, xyz, centres))
        return got

    def test_random(self):
        xyz = cloud(120, 1)
        centres = xyz[:, [0, 5, 17, 99, 100]]
        for radius, nsample in [(0.02, 4), (0.05, 8), (0.1, 16), (0.3, 200)]:
            self.check(radius, nsample, xyz, centres)

    def test_padding_with_the_first_hit_and_empty_balls(self):
        xyz = np.array([[0, 0.5, 0.01, 0.02], [0, 0, 0, 0], [1, 1, 1, 1]], dtype=np.float32)
        centres = np.array([[0.01, 0.3], [0, 0], [1, 1]], dtype=np.float32)
        got = self.check(0.015, 4, xyz, centres)
        self.assertEqual(got.tolist(), [[0, 2, 3, 0], [0, 0, 0, 0]])

    def test_strict_radius_in_float32(self):
        # A point exactly at d^2 == r^2 (in float32) is outside.
        xyz = np.array([[0.0, 0.5], [0.0, 0.0], [0.5, 0.5]], dtype=np.float32)
        got = self.check(0.5, 2, xyz, xyz[:, :1])
        self.assertEqual(got.tolist(), [[0, 0]])

    def test_group_offsets_are_not_divided_by_the_radius(self):
        xyz = torch.tensor([[0.0, 0.1, 0.2], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
        feats = torch.tensor([[5.0, 6.0, 7.0]])
        idx = torch.tensor([[1, 2]])
        g = ops.group(xyz, xyz[:, :1], feats, idx)
        torch.testing.assert_close(g[:, 0], torch.tensor([[0.1, 0.2], [0, 0], [0, 0], [6, 7]]))


class ThreeNnTest(unittest.TestCase):
    def test_random_and_ties(self):
        known = cloud(40, 2)
        known[:, 7] = known[:, 3]  # an exact duplicate: equal distances, lower index first
        unknown = np.concatenate([cloud(60, 4), known[:, 3:4]], axis=1)
        d2, idx = ops.three_nn(torch.from_numpy(unknown), torch.from_numpy(known), chunk=16)
        want_d, want_i = kernels_loop.three_nn(unknown, known)
        self.assertEqual(idx.tolist(), want_i)
        np.testing.assert_array_equal(d2.numpy(), want_d)
        self.assertEqual(idx[-1, :2].tolist(), [3, 7])

    def test_weights_and_interpolation(self):
        d2 = torch.tensor([[1.0, 4.0, 16.0]])
        w = ops.three_nn_weights(d2)
        want = np.array([1, 0.5, 0.25]) / 1.75
        np.testing.assert_allclose(w.numpy()[0], want, rtol=1e-6)
        feats = torch.tensor([[1.0, 2.0, 3.0, 4.0]])
        out = ops.three_interpolate(feats, torch.tensor([[3, 0, 1]]), w)
        self.assertAlmostEqual(float(out), (4 * 1 + 1 * 0.5 + 2 * 0.25) / 1.75, places=5)

    def test_fewer_than_three_known_points(self):
        known = np.array([[0.0, 1.0], [0, 0], [1, 1]], dtype=np.float32)
        d2, idx = ops.three_nn(torch.from_numpy(cloud(5, 0)), torch.from_numpy(known))
        self.assertTrue(torch.isinf(d2[:, 2]).all())
        w = ops.three_nn_weights(d2)
        torch.testing.assert_close(w[:, 2], torch.zeros(5))
        torch.testing.assert_close(w.sum(dim=1), torch.ones(5))


if __name__ == "__main__":
    unittest.main()
