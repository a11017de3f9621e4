// Same bits on 1, 2 and 3 threads with every parallel loop split into at least four chunks; a restarted run ends
// bit-identical to an uninterrupted one; a NaN mid-run is reported with the particle and the step, and what was written
// survives.
#include <gtest/gtest.h>
#include <tbb/info.h>

#include "tests/scratch.hpp"
#include "tests/run_helpers.hpp"

#include <cstring>
#include <filesystem>
#include <limits>
#include <fstream>
#include <sstream>

#include "ecs/io/h5.hpp"
#include "ecs/io/scene.hpp"
#include "ecs/simulation.hpp"
#include "kernels/grain.hpp"
#include "ecs/io/snapshot.hpp"

using namespace densus;
using namespace densus::test;

namespace {

const char* scene_text =
    "[particles]\ncount = 300\nseed = 11\n[shear]\ninertial_number = 0.05\n"
    "[run]\nobserve_interval = 100\nsnapshot_interval = 1500\n[output]\nprogress = false\n";

Scene with(std::initializer_list<const char*> sets) {
  Scene s = load_scene_text(scene_text, "det.toml");
  for (const char* a : sets) s.set(a);
  return s;
}



// The whole state, bit for bit: particles, every pair field of the table, plate contacts, plates, clock.
void expect_identical(const World& a, const World& b) {
  ASSERT_EQ(a.p.size(), b.p.size());
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.strain, b.strain);
  EXPECT_TRUE(same_bits(a.p.pos, b.p.pos));
  EXPECT_TRUE(same_bits(a.p.vel, b.p.vel));
  EXPECT_TRUE(same_bits(a.p.omega, b.p.omega));
  EXPECT_TRUE(same_bits(a.p.force, b.p.force));
  EXPECT_TRUE(same_bits(a.p.torque, b.p.torque));
  EXPECT_TRUE(same_bits(a.pairs.i, b.pairs.i));
  EXPECT_TRUE(same_bits(a.pairs.j, b.pairs.j));
  Pairs pa = a.pairs;
  Pairs::zip_fields(pa, b.pairs, [](const PairFieldInfo& f, const auto& x, const auto& y) {
    if (f.restart) EXPECT_TRUE(same_bits(x, y)) << "pair field " << f.name;
  });
  for (int k = 0; k < 2; ++k) {
    EXPECT_TRUE(same_bits(a.walls.spring[k], b.walls.spring[k]));
    EXPECT_TRUE(same_bits(a.walls.force[k], b.walls.force[k]));
  }
  EXPECT_EQ(a.plates[1].y, b.plates[1].y);
  EXPECT_EQ(a.plates[1].vel, b.plates[1].vel);
  EXPECT_EQ(a.plates[1].force, b.plates[1].force);
  EXPECT_TRUE(same_bits(a.fluid.force, b.fluid.force));  // DEM-PFV (empty when not coupled)
  EXPECT_TRUE(same_bits(a.fluid.pressure, b.fluid.pressure));
}


}  // namespace

TEST(Determinism, SameBitsOnOneTwoAndThreeThreads) {
  const SmallGrains grains;
  const Scene s = with({"run.steps=2000"});
  const World a = run(s, scratch_dir("t1"), 1);
  SmallGrains::expect_four_chunks(a);
  const World b = run(s, scratch_dir("t2"), 2);
  expect_identical(a, b);
  const World c = run(s, scratch_dir("t3"), 3);
  expect_identical(a, c);
  EXPECT_GT(a.neighbour_builds, 1);  // the pair list was rebuilt with state carried over
}

TEST(Determinism, RestartContinuesBitIdentical) {
  const std::string base = scratch_dir("restart");
  const World whole = run(with({"run.steps=3000"}), base + "_whole", 2);
  run(with({"run.steps=1500"}), base + "_first", 2);  // stops after its snapshot at step 1500
  const Scene stored = load_scene_text(read_scene_toml(base + "_first/run.h5"), "stored");
  Scene cont = stored;
  cont.set("run.steps=3000");
  const World resumed = run(cont, base + "_second", 1, base + "_first/run.h5");
  expect_identical(whole, resumed);
}

TEST(Determinism, LubricatedTriangulationSameBitsAndExactRestart) {
  // Full pair model on triangulation edges: Maxwell states and edges must survive threads and restarts.
  const char* lub[] = {"fluid.viscous_number=0.2", "shear.inertial_number=0.14", "lubrication.pairs=triangulation",
                       "run.snapshot_interval=400", "lubrication.rebuild_interval=50"};
  auto scene = [&](const char* steps) {
    Scene s = with({steps});
    for (const char* a : lub) s.set(a);
    return s;
  };
  const std::string base = scratch_dir("lub");
  const SmallGrains grains;
  RunRecord rec;
  const World one = run(scene("run.steps=800"), base + "_1", 1, "", &rec);
  SmallGrains::expect_four_chunks(one);
  const World two = run(scene("run.steps=800"), base + "_2", 2);
  expect_identical(one, two);
  const World three = run(scene("run.steps=800"), base + "_3", 3);
  expect_identical(one, three);
  EXPECT_GE(rec.triangulation_builds, 16);  // every 50 steps at least
  run(scene("run.steps=400"), base + "_first", 2);
  Scene cont = load_scene_text(read_scene_toml(base + "_first/run.h5"), "stored");
  cont.set("run.steps=800");
  const World resumed = run(cont, base + "_second", 2, base + "_first/run.h5");
  expect_identical(one, resumed);
  for (std::size_t q = 0; q < one.pairs.size(); ++q) ASSERT_EQ(one.pairs.lub_fn[q], resumed.pairs.lub_fn[q]);
}

TEST(Determinism, RateControlSameBitsAndExactRestart) {
  // shear.rate_control = "rate": the plates' speed, reset every step from the gap, is part of the state the
  // threads must agree on and the restart must carry.
  const char* rate[] = {"fluid.viscous_number=0.2", "shear.inertial_number=0.14", "shear.rate_control=rate",
                        "run.snapshot_interval=400"};
  auto scene = [&](const char* steps) {
    Scene s = with({steps});
    for (const char* a : rate) s.set(a);
    return s;
  };
  const std::string base = scratch_dir("rate");
  const SmallGrains grains;
  const World one = run(scene("run.steps=800"), base + "_1", 1);
  SmallGrains::expect_four_chunks(one);
  const World two = run(scene("run.steps=800"), base + "_2", 2);
  expect_identical(one, two);
  EXPECT_EQ(one.plate_speed, two.plate_speed);
  run(scene("run.steps=400"), base + "_first", 2);
  Scene cont = load_scene_text(read_scene_toml(base + "_first/run.h5"), "stored");
  cont.set("run.steps=800");
  const World resumed = run(cont, base + "_second", 1, base + "_first/run.h5");
  expect_identical(one, resumed);
  EXPECT_EQ(one.plate_speed, resumed.plate_speed);
  EXPECT_EQ(one.plates[0].vel, resumed.plates[0].vel);
  EXPECT_EQ(one.energy.work_plates, resumed.energy.work_plates);
}

TEST(Determinism, ExplicitLubricationSameBits) {
  // The explicit film forces (kernels/lubrication.cpp lubrication_forces, the implicit tests never run them).
  const char* lub[] = {"fluid.viscous_number=0.2", "shear.inertial_number=0.14", "lubrication.integration=\"explicit\"",
                       "run.steps=300"};
  Scene s = with({});
  for (const char* a : lub) s.set(a);
  const std::string base = scratch_dir("lub_explicit");
  const SmallGrains grains;
  const World one = run(s, base + "_1", 1);
  SmallGrains::expect_four_chunks(one);
  expect_identical(one, run(s, base + "_2", 2));
}

TEST(Determinism, CoupledPoreFlowSameBitsAndExactRestart) {
  // Full model with the DEM-PFV coupling: the network rebuilt with the triangulation every 50 steps, the
  // solve and the fluid forces must give the same bits on 1 and 2 threads, and a restart (which rebuilds
  // the network from the saved build positions) must continue bit for bit.
  const char* pfv[] = {"fluid.viscous_number=0.2",
                       "shear.inertial_number=0.14",
                       "lubrication.pairs=triangulation",
                       "fluid.coupling=true",
                       "fluid.alpha=100",
                       "run.snapshot_interval=300",
                       "lubrication.rebuild_interval=70"};  // the restart at 300 falls between two builds
  auto scene = [&](const char* steps) {
    Scene s = with({steps});
    for (const char* a : pfv) s.set(a);
    return s;
  };
  const std::string base = scratch_dir("pfv");
  const SmallGrains grains;
  RunRecord rec;
  const World one = run(scene("run.steps=500"), base + "_1", 1, "", &rec);
  SmallGrains::expect_four_chunks(one);
  EXPECT_GE(rec.flow.builds, 7);
  ASSERT_EQ(one.fluid.force.size(), one.p.size());
  double fmax = 0;
  for (const Vec3& f : one.fluid.force) fmax = std::max(fmax, norm(f));
  EXPECT_GT(fmax, 0.0);  // the coupling acts
  const World two = run(scene("run.steps=500"), base + "_2", 2);
  expect_identical(one, two);
  run(scene("run.steps=300"), base + "_first", 2);
  Scene cont = load_scene_text(read_scene_toml(base + "_first/run.h5"), "stored");
  cont.set("run.steps=500");
  const World resumed = run(cont, base + "_second", 1, base + "_first/run.h5");
  expect_identical(one, resumed);
}

TEST(Determinism, LeesEdwardsSameBitsAndExactRestart) {
  // The wall-free cell (shear.boundary = "lees_edwards", lubrication on cut-off pairs): its box state (L_y,
  // servoed, and the image offset) is part of the restart.
  const char* le[] = {"shear.boundary=\"lees_edwards\"", "shear.inertial_number=0.1", "fluid.viscous_number=0.1",
                      "run.snapshot_interval=400"};
  auto scene = [&](const char* steps) {
    Scene s = with({steps});
    for (const char* a : le) s.set(a);
    return s;
  };
  const std::string base = scratch_dir("le");
  const SmallGrains grains;
  const World one = run(scene("run.steps=800"), base + "_1", 1);
  SmallGrains::expect_four_chunks(one);
  ASSERT_TRUE(one.box.sheared());
  EXPECT_GT(one.box.le_offset, 0);
  EXPECT_GT(one.neighbour_builds, 1);
  const World two = run(scene("run.steps=800"), base + "_2", 2);
  expect_identical(one, two);
  run(scene("run.steps=400"), base + "_first", 2);
  Scene cont = load_scene_text(read_scene_toml(base + "_first/run.h5"), "stored");
  cont.set("run.steps=800");
  const World resumed = run(cont, base + "_second", 1, base + "_first/run.h5");
  expect_identical(one, resumed);
  EXPECT_EQ(one.box.Ly, resumed.box.Ly);
  EXPECT_EQ(one.box.le_offset, resumed.box.le_offset);
  EXPECT_EQ(one.box.Ly, one.plates[1].y);
  // No plates: nothing glued, no plane contact; pair forces cancel, so the y momentum stays zero.
  double Py = 0, M = 0;
  for (std::size_t k = 0; k < one.p.size(); ++k) {
    ASSERT_EQ(one.p.body[k], 0);
    ASSERT_EQ(one.walls.force[0][k], Vec3{});
    Py += one.p.vel[k].y * one.p.mass[k];
    M += one.p.mass[k];
  }
  EXPECT_LT(std::abs(Py / M), 1e-9 * one.plate_speed);
}

TEST(Determinism, NonFiniteStateIsReportedAndOutputKept) {
  const std::string dir = scratch_dir("nan");
  std::filesystem::remove_all(dir);
  const char* text =
      "[particles]\ndensity = 2500\ninline = [[0.2, 0.5, 0.5, 0.025], [0.7, 0.5, 0.5, 0.025]]\n"
      "[box]\nlength_x = 1.0\nheight = 1.0\n[prepare]\nenabled = false\n"
      "[shear]\nservo = false\nshear_rate = 0.0\nglue_gap = -1.0\n"
      "[run]\nsteps = 100\nobserve_interval = 1\nsnapshot_interval = 1\n[output]\nprogress = false\n";
  RunOptions opt;
  opt.out_dir = dir;
  opt.quiet = true;
  Simulation sim(load_scene_text(text, "nan.toml"), opt);
  sim.setup_particles();
  // A corrupted state (as an overflow would leave it) in sphere 1, which touches nothing.
  sim.world().p.vel[1].y = std::numeric_limits<double>::quiet_NaN();
  try {
    sim.run();
    FAIL() << "a non-finite state went unnoticed";
  } catch (const RunError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("particle 1 has a non-finite state"), std::string::npos) << m;
    EXPECT_NE(m.find("shear step 0"), std::string::npos) << m;
  }
  // What was written before the failure is readable, and the summary says what happened.
  auto f = h5::open_file(dir + "/run.h5");
  EXPECT_TRUE(h5::exists(f.id(), "/particles/grains/position/value"));
  EXPECT_TRUE(h5::exists(f.id(), "/observables/T_y/value"));
  std::ifstream js(dir + "/summary.json");
  std::stringstream buf;
  buf << js.rdbuf();
  EXPECT_NE(buf.str().find("\"status\": \"failed\""), std::string::npos);
  EXPECT_NE(buf.str().find("particle 1"), std::string::npos);
}

// No thread count given (threads 0): the first shear steps try 1 and 2 threads in interleaved blocks and the
// run goes on with the faster (ecs/thread_trial.hpp). summary.json says what was measured and chosen, and the
// run is the same bits as on a fixed thread count (the trial's steps are steps of the run).
TEST(Determinism, MeasuredThreadCountKeepsTheBits) {
  if (tbb::info::default_concurrency() < 2) GTEST_SKIP() << "one core: no trial";
  const std::string d0 = scratch_dir("det_auto"), d1 = scratch_dir("det_auto_1");
  // Long enough for the trial (7 blocks of about 0.1 s) on a loaded machine.
  const Scene s = with({"particles.count=200", "run.steps=150000", "run.observe_interval=5000"});
  const World a = run(s, d0, 0);
  const World b = run(s, d1, 1);
  expect_identical(a, b);
  std::ifstream in(d0 + "/summary.json");
  std::stringstream text;
  text << in.rdbuf();
  const std::string j = text.str();
  ASSERT_NE(j.find("\"thread_trial_seconds_per_step\""), std::string::npos) << "the trial did not finish";
  EXPECT_NE(j.find("\"1\":"), std::string::npos);
  EXPECT_NE(j.find("\"2\":"), std::string::npos);
  std::filesystem::remove_all(d0);
  std::filesystem::remove_all(d1);
}
