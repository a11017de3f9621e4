"""Boyer's law, the fabric tensor and the row stress against hand-computed values (ctest: analysis_python)."""
import math
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from densus_analysis import boyer, fabric, stress  # noqa: E402
from densus_analysis.runfile import PairsFrame  # noqa: E402


class Boyer(unittest.TestCase):
    def test_values(self):
        # Iv = I0: the contact part is half-way from mu1 to mu2
        self.assertAlmostEqual(boyer.mu_contact(0.005), 0.32 + 0.38 / 2, places=15)
        self.assertAlmostEqual(boyer.mu_hydro(0.04), 0.04 + 2.5 * 0.585 * 0.2, places=15)
        self.assertAlmostEqual(boyer.mu(0.04), 0.32 + 0.38 * 0.04 / 0.045 + 0.04 + 0.2925, places=14)
        self.assertAlmostEqual(boyer.phi(0.25), 0.585 / 1.5, places=15)
        # the dry limit and the contact part's plateau
        self.assertEqual(boyer.mu(0.0), 0.32)
        self.assertEqual(boyer.phi(0.0), 0.585)
        self.assertAlmostEqual(boyer.mu_contact(1e9), 0.7, places=9)

    def test_arrays_and_scalars(self):
        iv = np.array([0.0, 0.01, 0.2])
        m = boyer.mu(iv)
        self.assertIsInstance(m, np.ndarray)
        self.assertIsInstance(boyer.mu(0.2), float)
        np.testing.assert_array_equal(m, [boyer.mu(x) for x in iv])
        self.assertTrue(np.all(np.diff(boyer.phi(iv)) < 0))


def ring(m, a=0.0, theta0=0.0):
    """m in-plane unit normals at evenly spaced angles with weights 1 + a cos 2(theta - theta0)."""
    th = (np.arange(m) + 0.5) * np.pi / m
    n = np.stack([np.cos(th), np.sin(th), np.zeros(m)], 1)
    return th, n, 1 + a * np.cos(2 * (th - theta0))


class Fabric(unittest.TestCase):
    def test_axes_and_isotropy(self):
        np.testing.assert_array_equal(fabric.fabric_tensor([[0, 1, 0], [0, -1, 0]]), np.diag([0.0, 1, 0]))
        six = np.vstack([np.eye(3), -np.eye(3)])
        np.testing.assert_allclose(fabric.fabric_tensor(six), np.eye(3) / 3, atol=1e-16)
        self.assertTrue(np.isnan(fabric.fabric_tensor(np.zeros((0, 3)))).all())

    def test_planar_anisotropy_of_a_cosine_density(self):
        """P(theta) ~ 1 + a cos 2(theta - theta0) sampled on a ring: the x-y block gives back a and theta0."""
        for a, t0 in ((0.3, np.radians(135)), (0.1, np.radians(20)), (0.0, 0.0)):
            _, n, w = ring(360, a, t0)
            F = fabric.fabric_tensor(n, w)
            self.assertAlmostEqual(np.trace(F), 1.0, places=14)
            got_a, got_t = fabric.planar_anisotropy(F)
            self.assertAlmostEqual(got_a, a, places=12)
            if a > 0:
                self.assertAlmostEqual(got_t, t0, places=12)

    def test_contacts_of_a_frame(self):
        """Only sphere-sphere rows in contact count; coordination 2 C / N."""
        fr = PairsFrame(normal=np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1], [0, -1, 0]]),
                        contact=np.array([1, 1, 0, 1]), id_j=np.array([3, 4, 5, -1]))
        np.testing.assert_array_equal(fabric.contact_fabric(fr), np.diag([0.5, 0.5, 0]))
        np.testing.assert_array_equal(fabric.contact_fabric(fr, spheres_only=False),
                                      np.diag([1 / 3, 2 / 3, 0]))
        self.assertEqual(fabric.coordination(fr, spheres=8), 0.5)


class Stress(unittest.TestCase):
    def test_virial_by_hand(self):
        s = stress.virial([[1.0, 2, 3]], [[4.0, 5, 6]], 2.0)
        np.testing.assert_array_equal(s, np.outer([1, 2, 3], [4, 5, 6]) / 2.0)

    def test_parts_of_a_frame(self):
        rng = np.random.default_rng(7)
        p = 50
        fr = PairsFrame(branch=rng.normal(size=(p, 3)), f_contact=rng.normal(size=(p, 3)),
                        f_lub_normal=rng.normal(size=(p, 3)), id_j=np.r_[np.arange(p - 5), -np.ones(5, int)])
        fr.volume = 3.0
        parts = stress.stress_parts(fr)
        self.assertEqual(sorted(parts), ["contact", "lub_normal"])
        sxy = sum(fr["f_contact"][k, 0] * fr["branch"][k, 1] for k in range(p)) / 3.0
        self.assertAlmostEqual(parts["contact"][0, 1], sxy, places=13)
        spheres = stress.stress_parts(fr, rows=fr.spheres)["lub_normal"]
        direct = (fr["f_lub_normal"][:p - 5, 1] * fr["branch"][:p - 5, 1]).sum() / 3.0
        self.assertAlmostEqual(spheres[1, 1], direct, places=13)
        self.assertEqual(stress.observable_name("lub_shear", "yy"), "sigma_yy_lub_shear")


if __name__ == "__main__":
    unittest.main()
