"""Sector distributions on synthetic pair sets with known answers (ctest: analysis_python)."""
import os
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
from densus_analysis import pairs  # noqa: E402
from densus_analysis import sectors  # noqa: E402

V, NS, TY, RATE, A = 2.0, 100, 750.0, 1.5, 0.025


def frame(normal, force=None, gap=None, v_n=None, v_t=None, contact=None, a=A):
    m = len(normal)
    normal = normal / np.linalg.norm(normal, axis=1)[:, None]
    gap = np.full(m, 0.001) if gap is None else gap
    branch = normal * (2 * a + gap)[:, None]
    zeros = np.zeros((m, 3))
    f = zeros if force is None else force
    return pairs.Frame(step=0, time=0.0, strain=0.0, normal=normal, branch=branch, gap=gap, a=np.full(m, a),
                       v_n=np.zeros(m) if v_n is None else v_n, v_t=zeros if v_t is None else v_t,
                       contact=np.ones(m, bool) if contact is None else contact,
                       forces={"contact": f, "lub_normal": 0.5 * f, "lub_shear": 0.25 * f},
                       volume=V, spheres=NS, shear_rate=RATE, normal_stress=TY)


def isotropic(m, rng):
    return rng.normal(size=(m, 3))


class Isotropic(unittest.TestCase):
    def test_flat_density(self):
        """Uniform directions on the sphere: every sector's count is Binomial(M, 1/n) about M/n.

        Tolerance: 4.5 binomial standard deviations on each of 18 sectors (fails by chance with
        probability below 1e-4; the seed is fixed, so the test is deterministic).
        """
        rng = np.random.default_rng(1)
        m, width = 36000, np.radians(10)
        for band in (None, np.radians(20)):
            r = sectors.frame_sectors(frame(isotropic(m, rng)), width, band)
            n = sectors.sector_count(width)
            kept = r["count"].sum()
            expected = kept / n
            sd = np.sqrt(kept * (1 / n) * (1 - 1 / n))
            self.assertLess(np.abs(r["count"] - expected).max(), 4.5 * sd, f"band {band}")
            # the density of a flat distribution: kept contacts / (pi N_s) per radian (or per sr in the band)
            flat = kept / (n * r["dS"] * NS)
            np.testing.assert_allclose(r["P"], flat, rtol=4.5 * sd / expected)
            if band is not None:  # the band keeps the fraction sin(beta/2) of uniform directions
                self.assertAlmostEqual(kept / m, np.sin(band / 2), delta=4.5 * np.sqrt(0.25 / m))

    def test_isotropic_stress_has_no_shear(self):
        """Repulsive forces along isotropic normals: sum sigma_xy -> 0 (within 5 standard errors)."""
        rng = np.random.default_rng(2)
        nrm = isotropic(20000, rng)
        nrm /= np.linalg.norm(nrm, axis=1)[:, None]
        fr = frame(nrm, force=-nrm)
        per_pair = -nrm[:, 0] * nrm[:, 1] * (2 * A + 0.001) / (V * TY)
        total = sectors.totals(fr)["sxy_contact"]
        self.assertLess(abs(total), 5 * per_pair.std() * np.sqrt(len(per_pair)))


class OnePair(unittest.TestCase):
    def test_lands_in_its_sector_with_its_weight(self):
        width = np.radians(15)
        for deg in (3.0, 50.0, 91.0, 135.0, 179.0, 200.0, -45.0):
            th = np.radians(deg)
            n = np.array([[np.cos(th), np.sin(th), 0.0]])
            fr = frame(n, force=np.array([[2.0, -3.0, 0.5]]))
            r = sectors.frame_sectors(fr, width)
            sector = int(np.mod(deg, 180) // 15)
            expect = np.zeros(12)
            expect[sector] = 1 / (width * NS)
            np.testing.assert_array_equal(r["count"], expect * width * NS)
            np.testing.assert_allclose(r["P"], expect, rtol=1e-14)
            weight = 2.0 * fr.branch[0, 1] / (V * width * TY)  # f_x l_y / (V dS T_y)
            np.testing.assert_allclose(r["sxy_contact"][sector], weight, rtol=1e-13)
            self.assertEqual(np.count_nonzero(r["sxy_contact"]), 1)
            np.testing.assert_allclose(r["sxy_lub_shear"][sector], 0.25 * weight, rtol=1e-13)
            self.assertAlmostEqual(r["h_2a"][sector], 0.001 / (2 * A), places=14)
            self.assertTrue(np.isnan(np.delete(r["h_2a"], sector)).all())

    def test_reading_from_either_sphere_is_the_same_pair(self):
        rng = np.random.default_rng(3)
        n = isotropic(500, rng)
        f, vt, vn = rng.normal(size=(500, 3)), rng.normal(size=(500, 3)), rng.normal(size=500)
        a = sectors.frame_sectors(frame(n, force=f, v_t=vt, v_n=vn), np.radians(10))
        b = sectors.frame_sectors(frame(-n, force=-f, v_t=-vt, v_n=vn), np.radians(10))
        for q in sectors.QUANTITIES:
            np.testing.assert_allclose(a[q], b[q], rtol=1e-12, atol=1e-15, err_msg=q)


class Integrals(unittest.TestCase):
    def test_densities_integrate_to_counts_and_stress(self):
        rng = np.random.default_rng(4)
        m = 3000
        contact = rng.random(m) < 0.4
        fr = frame(isotropic(m, rng), force=rng.normal(size=(m, 3)), contact=contact)
        tot = sectors.totals(fr)
        for deg in (5, 10, 30, 90):
            w = np.radians(deg)
            r = sectors.frame_sectors(fr, w)
            self.assertEqual(r["count"].sum(), m)
            self.assertAlmostEqual((r["P"] * w).sum(), contact.sum() / NS, places=12)
            for q in sectors.STRESS_PARTS:
                self.assertAlmostEqual((r[q] * w).sum(), tot[q], places=12)
            direct = (fr.forces["contact"][:, 0] * fr.branch[:, 1]).sum() / (V * TY)
            self.assertAlmostEqual((r["sxy_contact"] * w).sum(), direct, places=12)

    def test_width_must_divide_180(self):
        with self.assertRaises(ValueError):
            sectors.sector_count(np.radians(7))


class MeanShear(unittest.TestCase):
    def test_affine_velocities_have_the_papers_signs(self):
        """Spheres on v_x = gammadot y spinning at -gammadot/2: v_n = gammadot d sin cos, and the objective
        sliding velocity gives v_s = -(2a + h) gammadot cos(2 theta)/2 (docs/model.md section 3 levers)."""
        th = np.radians(np.arange(0.5, 180, 1.0))
        n = np.stack([np.cos(th), np.sin(th), np.zeros_like(th)], 1)
        h = np.full(len(th), 0.002)
        d = 2 * A + h
        dv = np.stack([RATE * d * np.sin(th), 0 * th, 0 * th], 1)
        wn = np.cross(n, dv) / d[:, None]
        spin = np.array([0, 0, -RATE / 2])
        vt = np.cross(n, (spin - wn) * (d / 2)[:, None] * 2)
        fr = frame(n, gap=h, v_n=(dv * n).sum(1), v_t=vt)
        r = sectors.frame_sectors(fr, np.radians(1))
        c = np.radians(np.arange(0.5, 180, 1.0))
        np.testing.assert_allclose(r["vn"], (d / (2 * A)) * np.sin(c) * np.cos(c), rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(r["vs"], -(d / (2 * A)) * np.cos(2 * c) / 2, rtol=1e-12, atol=1e-15)
        self.assertGreater(r["vs"][90], 0.5)  # positive near pi/2 as in the paper's figure


class NormalForce(unittest.TestCase):
    def test_cosine_force_distribution(self):
        """One contact at each sector centre with f_n = f0 (1 + b cos 2(theta - theta0)), pushing the spheres
        apart (f on i = -f_n n): the sector means over the overall mean are 1 + b cos 2(theta - theta0)."""
        width = np.radians(10)
        c = sectors.centres(width)
        n = np.stack([np.cos(c), np.sin(c), np.zeros_like(c)], 1)
        fn = 3.0 * (1 + 0.4 * np.cos(2 * (c - np.radians(135))))
        r = sectors.frame_sectors(frame(n, force=-fn[:, None] * n), width)
        np.testing.assert_allclose(r["fn"], fn / fn.mean(), rtol=1e-13)
        np.testing.assert_allclose(fn.mean(), 3.0, rtol=1e-13)  # the cosine averages out over the sectors
        # a sector without contact has no mean; lubrication-only rows do not count
        contact = np.ones(len(c), bool)
        contact[4] = False
        r = sectors.frame_sectors(frame(n, force=-fn[:, None] * n, contact=contact), width)
        self.assertTrue(np.isnan(r["fn"][4]))
        np.testing.assert_allclose(np.delete(r["fn"], 4), np.delete(fn, 4) / np.delete(fn, 4).mean(), rtol=1e-13)


def write_run(path, frames_data, spheres=NS, normal_stress=TY, average_from=0.1):
    """A minimal run.h5 in the current densus layout (docs/pairs-format.md)."""
    with h5py.File(path, "w") as f:
        f.create_group("parameters").attrs["scene"] = (
            f"[shear]\nnormal_stress = {normal_stress}\n[run]\naverage_from_strain = {average_from}\n")
        g = f.create_group("particles/grains")
        g["radius/value"] = np.full((1, spheres), A)
        g["id/value"] = np.arange(spheres)[None, :]
        steps = np.array([s for s, _, _ in frames_data])
        times = steps * 0.01
        strain = times * RATE
        for name, val in (("strain", strain), ("H", np.full(len(steps), 1.0))):
            o = f.create_group(f"observables/{name}")
            o["step"], o["time"], o["value"] = steps, times, val
        for k, (step, normal, fx) in enumerate(frames_data):
            p = f.create_group(f"pairs/{k:06d}")
            p.attrs.update(step=step, time=times[k], strain=strain[k], box_edges=b"2.000000 9.000000 1.000000")
            m = len(normal)
            p["id_i"], p["id_j"] = np.zeros(m, np.int64), np.ones(m, np.int64)
            p["normal"], p["branch"] = normal, normal * 2.1 * A
            p["gap"] = np.full(m, 0.1 * A)
            p["v_n"], p["v_t"] = np.zeros(m), np.zeros((m, 3))
            force = np.zeros((m, 3))
            force[:, 0] = fx
            p["f_contact"], p["f_lub_normal"], p["f_lub_shear"] = force, force, force
            p["torque_i"], p["torque_j"] = np.zeros((m, 3)), np.zeros((m, 3))
            p["contact"] = np.ones(m, np.int64)


class RunFile(unittest.TestCase):
    def test_frames_average_with_standard_error(self):
        """Three frames (the first before the averaging window) with 1, 2 and 4 pairs at theta = 90 deg."""
        up = np.array([[0.0, 1.0, 0.0]])
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "run.h5")
            write_run(path, [(1, up, 5.0), (10, np.repeat(up, 2, 0), 1.0), (20, np.repeat(up, 4, 0), 1.0)])
            frames = pairs.read_frames(path)  # average_from_strain 0.1 drops step 1 (strain 0.015)
            self.assertEqual([fr.step for fr in frames], [10, 20])
            self.assertEqual(frames[0].volume, 2.0 * 1.0 * 1.0)  # H from the observable, not box_edges
            np.testing.assert_allclose(frames[0].a, A)
            self.assertAlmostEqual(frames[0].shear_rate, RATE)
            w = np.radians(30)
            r = sectors.average(frames, w)
            counts = np.array([2, 4]) / (w * NS)
            self.assertAlmostEqual(r["P"][3], counts.mean())
            self.assertAlmostEqual(r["P_err"][3], counts.std(ddof=1) / np.sqrt(2))
            self.assertEqual(r["P"][0], 0.0)
            self.assertAlmostEqual(r["h_2a"][3], 0.05)
            self.assertEqual(r["h_2a_err"][3], 0.0)

    def test_plate_rows(self):
        """A row with id_j = -1 (a plate partner): dropped by default; kept with plates=True, a = a_i."""
        up = np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]])
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "run.h5")
            write_run(path, [(10, up, 1.0)])
            with h5py.File(path, "r+") as f:
                f["particles/grains/radius/value"][0, 3] = 0.02
                del f["pairs/000000/id_j"]
                f["pairs/000000/id_j"] = np.array([1, -1])
                del f["pairs/000000/id_i"]
                f["pairs/000000/id_i"] = np.array([0, 3])
            self.assertEqual(len(pairs.read_frames(path)[0].gap), 1)
            fr = pairs.read_frames(path, plates=True)[0]
            np.testing.assert_allclose(fr.a, [A, 0.02])
            r = sectors.frame_sectors(fr, np.radians(30))
            self.assertEqual(r["count"][3], 2)  # both rows land in the 90-120 deg sector

    def test_cli_writes_table_and_figures(self):
        from densus_analysis import distributions
        rng = np.random.default_rng(5)
        with tempfile.TemporaryDirectory() as d:
            n = isotropic(50, rng)
            n /= np.linalg.norm(n, axis=1)[:, None]
            path = os.path.join(d, "run.h5")
            write_run(path, [(10, n, 1.0), (20, n, 2.0)])
            self.assertEqual(distributions.main([path, "--out", d, "--width", "20", "--labels", "synthetic"]), 0)
            for name in ("distributions.csv", "distributions.json", "distributions_cartesian.png",
                         "distributions_polar.png"):
                self.assertGreater(os.path.getsize(os.path.join(d, name)), 100, name)
            with open(os.path.join(d, "distributions.csv")) as f:
                rows = f.read().splitlines()
            self.assertEqual(len(rows), 1 + 9)
            # the launcher the workflow calls (tools/analysis/distributions) runs the same main
            launcher = os.path.join(os.path.dirname(os.path.dirname(HERE)), "analysis", "distributions")
            out = os.path.join(d, "launched")
            r = subprocess.run([launcher, path, "--out", out, "--width", "20", "--labels", "synthetic", "--plot", "none"],
                               capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(os.path.join(out, "distributions.csv")) as f:
                self.assertEqual(f.read().splitlines(), rows)


if __name__ == "__main__":
    unittest.main()
