// Particles in Morton order at neighbour rebuilds (neighbours.reorder, ecs/particle_order.hpp): the pair
// state follows its particles through the permutation, a reordered run gives the same bits on 1 and 2
// threads and after a restart, its /particles frames stay in id order, and its trajectory is the
// unordered run's to round-off (the summation orders differ, the physics does not).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <map>

#include "ecs/io/h5.hpp"
#include "ecs/io/scene.hpp"
#include "ecs/io/snapshot.hpp"
#include "ecs/particle_order.hpp"
#include "ecs/simulation.hpp"
#include "kernels/grain.hpp"
#include "tests/run_helpers.hpp"
#include "tests/scratch.hpp"

using namespace densus;
using namespace densus::test;

namespace {

const char* scene_text =
    "[particles]\ncount = 300\nseed = 11\n[shear]\ninertial_number = 0.05\n"
    "[run]\nobserve_interval = 100\nsnapshot_interval = 500\n[output]\nprogress = false\n";

Scene with(std::initializer_list<const char*> sets) {
  Scene s = load_scene_text(scene_text, "order.toml");
  for (const char* a : sets) s.set(a);
  return s;
}



void expect_identical(const World& a, const World& b) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_TRUE(same_bits(a.p.id, b.p.id));
  EXPECT_TRUE(same_bits(a.p.pos, b.p.pos));
  EXPECT_TRUE(same_bits(a.p.vel, b.p.vel));
  EXPECT_TRUE(same_bits(a.p.omega, b.p.omega));
  EXPECT_TRUE(same_bits(a.pairs.i, b.pairs.i));
  EXPECT_TRUE(same_bits(a.pairs.j, b.pairs.j));
  Pairs pa = a.pairs;
  Pairs::zip_fields(pa, b.pairs, [](const PairFieldInfo& f, const auto& x, const auto& y) {
    if (f.restart) EXPECT_TRUE(same_bits(x, y)) << "pair field " << f.name;
  });
  for (int k = 0; k < 2; ++k) EXPECT_TRUE(same_bits(a.walls.spring[k], b.walls.spring[k]));
  EXPECT_EQ(a.plates[1].y, b.plates[1].y);
}


}  // namespace

TEST(ParticleOrder, PairStateFollowsItsParticles) {
  const World w0 = run(with({"run.steps=300"}), scratch_dir("order_unit"), 1);
  ASSERT_GT(w0.pairs.size(), 100u);
  World w = w0;
  std::vector<uint32_t> order(w.p.size());  // reversed: every pair's ends are exchanged
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = uint32_t(order.size() - 1 - k);
  reorder_world(ReorderView(w), order);
  ASSERT_EQ(w.pairs.size(), w0.pairs.size());
  std::map<std::pair<int64_t, int64_t>, std::size_t> at;  // (id_i, id_j) -> pair of the new table
  for (std::size_t q = 0; q < w.pairs.size(); ++q) {
    ASSERT_LT(w.pairs.i[q], w.pairs.j[q]);
    if (q > 0) ASSERT_TRUE(w.pairs.i[q - 1] < w.pairs.i[q] || w.pairs.j[q - 1] < w.pairs.j[q]);
    at[{w.p.id[w.pairs.i[q]], w.p.id[w.pairs.j[q]]}] = q;
  }
  for (std::size_t k = 0; k < w.p.size(); ++k) EXPECT_EQ(w.p.pos[k], w0.p.pos[order[k]]);
  for (std::size_t q = 0; q < w0.pairs.size(); ++q) {
    const int64_t a = w0.p.id[w0.pairs.i[q]], b = w0.p.id[w0.pairs.j[q]];
    ASSERT_TRUE(at.count({b, a})) << "pair " << a << "-" << b;  // reversed order: now stored as (b, a)
    const std::size_t r = at[{b, a}];
    EXPECT_EQ(w.pairs.spring[r], -1.0 * w0.pairs.spring[q]);
    EXPECT_EQ(w.pairs.branch[r], -1.0 * w0.pairs.branch[q]);
    EXPECT_EQ(w.pairs.f_contact[r], -1.0 * w0.pairs.f_contact[q]);
    EXPECT_EQ(w.pairs.t_contact_i[r], w0.pairs.t_contact_j[q]);
    EXPECT_EQ(w.pairs.t_contact_j[r], w0.pairs.t_contact_i[q]);
    EXPECT_EQ(w.pairs.gap[r], w0.pairs.gap[q]);
    EXPECT_EQ(w.pairs.contact[r], w0.pairs.contact[q]);
  }
}

TEST(ParticleOrder, SameBitsOnThreadsExactRestartFramesInIdOrder) {
  const SmallGrains grains;
  const std::string base = scratch_dir("order");
  const World one = run(with({"run.steps=1000", "neighbours.reorder=true"}), base + "_1", 1);
  EXPECT_GT(one.neighbour_builds, 1);
  EXPECT_FALSE(id_order(one.p.id).empty());  // the particles were reordered
  const World two = run(with({"run.steps=1000", "neighbours.reorder=true"}), base + "_2", 2);
  expect_identical(one, two);
  run(with({"run.steps=500", "neighbours.reorder=true"}), base + "_first", 2);
  Scene cont = load_scene_text(read_scene_toml(base + "_first/run.h5"), "stored");
  cont.set("run.steps=1000");
  const World resumed = run(cont, base + "_second", 1, base + "_first/run.h5");
  expect_identical(one, resumed);
  // The last frame (step 1000) in id order: row k is particle id k.
  auto f = h5::open_file(base + "_1/run.h5");
  std::vector<hsize_t> dims;
  const auto pos = h5::read_double(f.id(), "/particles/grains/position/value", &dims);
  const auto ids = h5::read_int(f.id(), "/particles/grains/id/value");
  const std::size_t n = one.p.size(), last = dims[0] - 1;
  for (std::size_t k = 0; k < n; ++k) {
    const int64_t id = one.p.id[k];
    ASSERT_EQ(ids[last * n + std::size_t(id)], id);
    EXPECT_EQ(pos[(last * n + std::size_t(id)) * 3 + 1], one.p.pos[k].y);
  }
}

TEST(ParticleOrder, SameTrajectoryAsUnorderedToRoundOff) {
  // Step by step through the confinement (where a run's end of preparation, tested every 100 steps,
  // could otherwise fall on different steps), with and without reordering at the rebuilds.
  auto steps = [](bool reorder, int n) {
    Scene s = with({reorder ? "neighbours.reorder=true" : "neighbours.reorder=false"});
    Simulation sim(s, RunOptions{});
    sim.setup_particles();
    for (int k = 0; k < n; ++k) sim.step();
    return sim.world();
  };
  const World a = steps(false, 600), b = steps(true, 600);
  ASSERT_EQ(a.p.size(), b.p.size());
  EXPECT_GT(b.neighbour_builds, 1);
  EXPECT_FALSE(id_order(b.p.id).empty());
  double rmean = 0;
  for (double r : a.p.radius) rmean += r / double(a.p.size());
  double worst = 0;
  for (std::size_t k = 0; k < b.p.size(); ++k) {
    const Vec3 d = a.box.min_image(b.p.pos[k] - a.p.pos[std::size_t(b.p.id[k])]);
    worst = std::max(worst, norm(d));
  }
  // Different summation orders only: positions agree far below the contact scale eps = 0.035 a.
  EXPECT_LT(worst, 1e-9 * rmean);
  EXPECT_NEAR(a.plates[1].y, b.plates[1].y, 1e-9 * rmean);
}
