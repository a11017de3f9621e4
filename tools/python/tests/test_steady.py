"""Batch means, block averages, MSER-5 and the stopping rule on series with known answers
(ctest: analysis_python; the comparison with the C++ on a real run is test_against_densus.py)."""
import math
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from densus_analysis import steady  # noqa: E402


class BatchMeans(unittest.TestCase):
    def test_by_hand(self):
        """1..20 in 4 batches: means 3, 8, 13, 18; mean 10.5, var 125, err sqrt(125/12), lag1 31.25/125."""
        b = steady.batch_means(np.arange(1.0, 21.0), 4)
        self.assertEqual((b["batches"], b["per_batch"]), (4, 5))
        self.assertEqual(b["mean"], 10.5)
        self.assertAlmostEqual(b["err"], math.sqrt(125 / 12), places=14)
        self.assertAlmostEqual(b["lag1"], 0.25, places=15)
        self.assertEqual(steady.batch_means([1.0, 2.0], 3)["batches"], 0)

    def test_block_average_window_and_remainder(self):
        """Rows before the window are left out; the batches cover every sample of the window (as summary.json)."""
        strain = np.linspace(0, 2.2, 23)
        x = np.r_[np.full(10, 100.0), np.arange(1.0, 14.0)]  # strain >= 1: 1..13 in batches of 4, 4 and 5
        mean, err, n = steady.block_average(strain, x, 1.0 - 1e-12, 3)
        self.assertEqual(n, 13)
        self.assertEqual(mean, 7.0)  # the mean of all 13
        # batch means 2.5, 6.5, 11 weighted by 4/13, 4/13, 5/13: sqrt(3/2 (16 20.25 + 16 0.25 + 25 16) / 169)
        self.assertAlmostEqual(err, math.sqrt(1.5 * 728 / 169), places=14)
        self.assertEqual(steady.block_average(strain, x, 5.0, 3)[2], 0)

    def test_lag1_limit(self):
        self.assertAlmostEqual(steady.lag1_limit(10), -0.1 + 1.645 / math.sqrt(10), places=15)
        self.assertEqual(steady.stopping_batches(10), 20)
        self.assertEqual(steady.stopping_batches(40), 40)


class Mser(unittest.TestCase):
    def test_finds_the_end_of_a_transient(self):
        """A decay over the first 60 samples, then a flat noisy plateau: the truncation lands at the decay's
        end (batch of 5: within one batch) and is detected; a series of 40 samples is too short."""
        rng = np.random.default_rng(11)
        x = np.r_[np.linspace(5, 1, 60), 1 + 0.01 * rng.standard_normal(240)]
        start, detected = steady.mser5(x)
        self.assertTrue(detected)
        self.assertTrue(55 <= start <= 65, start)
        self.assertEqual(steady.mser5(x[:9]), (0, False))
        self.assertFalse(steady.mser5(x[:40])[1])

    def test_stationary_series_starts_near_zero(self):
        rng = np.random.default_rng(12)
        start, detected = steady.mser5(rng.standard_normal(500))
        self.assertTrue(detected)
        self.assertLess(start, 250)


class Rule(unittest.TestCase):
    def series(self, n=400, seed=13):
        rng = np.random.default_rng(seed)
        mu = np.r_[np.linspace(0.8, 0.4, 50), 0.4 + 0.02 * rng.standard_normal(n - 50)]
        return np.linspace(0, 4, n), mu

    def test_skips_the_row_before_the_shear(self):
        """With strain, the leading strain-0 row (mu = 0 there) is left out as the run leaves it out."""
        strain, mu = self.series()
        mu = np.r_[0.0, mu[1:]]
        with_strain = steady.steady_state(mu, strain=strain, rel=0.01)
        by_hand = steady.steady_state(mu[1:], rel=0.01)
        self.assertEqual(with_strain["start"], by_hand["start"] + 1)
        self.assertEqual(with_strain["err"], by_hand["err"])
        self.assertEqual(with_strain["transient_strain"], strain[with_strain["start"]])

    def test_converges_once_the_error_is_small_enough(self):
        strain, mu = self.series()
        st = steady.steady_state(mu, strain=strain, rel=0.01)
        self.assertTrue(st["detected"] and st["uncorrelated"] and st["converged"])
        self.assertLessEqual(st["err"], 0.01 * st["mean"])
        self.assertFalse(steady.steady_state(mu, strain=strain, rel=1e-6)["converged"])
        n = steady.stop_index(mu, rel=0.01, strain=strain)
        self.assertIsNotNone(n)
        self.assertTrue(steady.steady_state(mu[:n], rel=0.01, strain=strain[:n])["converged"])
        self.assertFalse(steady.steady_state(mu[:n - 1], rel=0.01, strain=strain[:n - 1])["converged"])

    def test_coupled_waits_for_the_pore_pressure(self):
        """mu steady, p / T_y still far from 0 over the window: not converged; p relaxed: converged."""
        strain, mu = self.series()
        ty = np.full(len(mu), 750.0)
        rng = np.random.default_rng(14)
        relaxed = 0.5 * rng.standard_normal(len(mu))
        base = steady.steady_state(mu, strain=strain, rel=0.01)
        self.assertTrue(steady.steady_state(mu, strain=strain, rel=0.01, pore_pressure=relaxed, T_y=ty)["converged"])
        suction = relaxed - 100.0  # -0.13 T_y throughout
        st = steady.steady_state(mu, strain=strain, rel=0.01, pore_pressure=suction, T_y=ty)
        self.assertFalse(st["converged"])
        self.assertEqual(st["start"], base["start"])


if __name__ == "__main__":
    unittest.main()
