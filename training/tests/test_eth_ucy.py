"""Windowing on the hand-made file that the Rust reader is tested on too
(datasets/tests/data/tiny_eth_ucy.txt; see datasets/src/eth_ucy_tests.rs for its layout)."""

import os
import unittest

import numpy as np

from socnav_training import eth_ucy

TINY = os.path.join(os.path.dirname(__file__), "..", "..", "datasets", "tests", "data", "tiny_eth_ucy.txt")


class WindowsTest(unittest.TestCase):
    def test_social_gan_windows(self):
        w = eth_ucy.windows_of_rows(eth_ucy.read_file(TINY))
        self.assertEqual(list(w.seq_start), [0, 2, 4])
        self.assertEqual(w.traj.shape, (4, 20, 2))
        np.testing.assert_array_equal(w.traj[0, 19], [9.5, 1.0])
        np.testing.assert_array_equal(w.traj[1, 3], [5.0, 0.9])
        np.testing.assert_array_equal(w.traj[2, 0], [1.0, 1.0])
        np.testing.assert_array_equal(w.traj[3, 0], [-0.8, 2.0])

    def test_constant_velocity_exact_on_straight_walks(self):
        w = eth_ucy.windows_of_rows(eth_ucy.read_file(TINY))
        straight = w.traj[[0, 3]]
        ade, fde = eth_ucy.ade_fde(eth_ucy.constant_velocity(straight[:, :8]), straight[:, 8:])
        self.assertLess(ade, 1e-12)
        self.assertLess(fde, 1e-12)

    def test_bad_row_names_file_and_line(self):
        import tempfile

        with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
            f.write("0\t1\t2.0\t3.0\n10\t1\t2.0\n")
        try:
            with self.assertRaisesRegex(ValueError, r":2: expected 4 columns"):
                eth_ucy.read_file(f.name)
        finally:
            os.unlink(f.name)


if __name__ == "__main__":
    unittest.main()
