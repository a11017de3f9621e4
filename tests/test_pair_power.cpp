// The lub_power pair field (added through ecs/components/pair_fields.hpp alone): exported in /pairs, equal to the
// power of the lubrication forces and torques, and never positive for a purely viscous film.
#include <gtest/gtest.h>

#include "tests/scratch.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "ecs/io/h5.hpp"
#include "ecs/io/scene.hpp"
#include "ecs/simulation.hpp"
#include "kernels/pair_power.hpp"

using namespace densus;

TEST(PairPower, KernelIsTheWorkRateOfTheForcesOnBothSpheres) {
  // Two pairs sharing sphere 1: P is F.v_i - F.v_j + T_i.w_i + T_j.w_j, written out by hand.
  const std::vector<uint32_t> pi{0, 1}, pj{1, 2};
  const std::vector<Vec3> vel{{1, 2, 3}, {-1, 0.5, 2}, {0, 0, 1}}, omega{{0.1, 0, 0}, {0, -2, 1}, {3, 0, 0}};
  const std::vector<Vec3> fn{{1, 0, 0}, {0, 2, 0}}, fs{{0, 1, 0}, {0, 0, -1}};
  const std::vector<Vec3> ti{{0, 0, 1}, {1, 1, 1}}, tj{{2, 0, 0}, {0, 0, 5}};
  std::vector<double> P(2);
  lubrication_power(pi, pj, vel, omega, fn, fs, ti, tj, P);
  EXPECT_DOUBLE_EQ(P[0], (1 * 2 + 1 * 1.5 + 0 * 1) + (0.1 * 0 + 0 + 1 * 0) + (2 * 0 + 0 + 0));
  EXPECT_DOUBLE_EQ(P[1], (0 + 2 * 0.5 - 1 * 1) + (0 - 2 + 1) + (0 + 0 + 0));
}

TEST(PairPower, ViscousFilmDissipatesOnEveryExportedPair) {
  const std::string dir = scratch_dir("power");
  std::filesystem::remove_all(dir);
  Scene s = load_scene_text(
      "[particles]\ncount = 300\nseed = 11\n[shear]\ninertial_number = 0.14\n[fluid]\nviscous_number = 0.2\n"
      "[lubrication]\nviscoelastic = false\npairs = \"cutoff\"\n"
      "[run]\nsteps = 300\nobserve_interval = 100\nsnapshot_interval = 300\n"
      "[output]\nprogress = false\npairs_interval = 100\n",
      "power.toml");
  RunOptions opt;
  opt.out_dir = dir;
  opt.quiet = true;
  Simulation sim(s, opt);
  sim.run();
  auto f = h5::open_file(dir + "/run.h5");
  for (const char* frame : {"/pairs/000000", "/pairs/000001", "/pairs/000002"}) {
    auto g = h5::group(f.id(), frame);
    const auto P = h5::read_double(g.id(), "lub_power");
    const auto gap = h5::read_double(g.id(), "gap");
    ASSERT_EQ(P.size(), gap.size()) << frame;
    ASSERT_GT(P.size(), 100u) << frame;
    double most = 0, sum = 0;
    for (double p : P) {
      most = std::max(most, std::abs(p));
      sum += p;
    }
    ASSERT_GT(most, 0) << frame << ": the film did no work";
    EXPECT_LT(sum, 0) << frame;
    for (std::size_t k = 0; k < P.size(); ++k)
      ASSERT_LE(P[k], 1e-12 * most) << frame << " row " << k << ": a viscous film gave energy back";
  }
}
