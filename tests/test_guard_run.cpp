// The guards system in a run (ecs/systems/guards.cpp): a scene that trips a guard stops with a GuardError
// naming it, summary.json says `"status": "failed"` and `"guard": <name>`, and the last snapshot written
// before the trip (restart.h5) stays a readable state.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ecs/io/scene.hpp"
#include "ecs/io/snapshot.hpp"
#include "ecs/simulation.hpp"
#include "kernels/guards.hpp"
#include "tests/scratch.hpp"
#include "tests/thrown.hpp"

using namespace densus;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) { return fresh_scratch_dir("guard_" + name); }

// Runs the scene, expects a GuardError, returns summary.json.
nlohmann::json run_tripping(const std::string& text, const fs::path& dir, std::string* what) {
  RunOptions opt;
  opt.out_dir = dir.string();
  opt.threads = 1;
  opt.quiet = true;
  Simulation sim(load_scene_text(text, "guard.toml"), opt);
  bool tripped = false;
  try {
    sim.run();
  } catch (const GuardError& e) {
    tripped = true;
    *what = e.what();
  }
  EXPECT_TRUE(tripped) << "the run was expected to stop on a guard";
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

}  // namespace

// T_y = 1e5 Pa with the reference stiffness: kappa = k_n/(a T_y) = 5, overlaps ~ 4/kappa of a radius (measured
// 0.84 in the stability map): the overlap guard (bound 0.25) stops the confinement.
TEST(GuardRun, HighStressTripsTheOverlapGuard) {
  const fs::path d = scratch("stress");
  std::string what;
  const auto j = run_tripping(
      "[particles]\ncount = 100\nseed = 3\n[shear]\ninertial_number = 0.05\nnormal_stress = 1e5\n"
      "[run]\nsteps = 400\nobserve_interval = 50\nsnapshot_interval = 100\n[output]\nprogress = false\n",
      d, &what);
  EXPECT_EQ(j.at("status"), "failed");
  EXPECT_EQ(j.at("guard"), guard_name(GuardKind::overlap));
  EXPECT_NE(what.find("overlaps by delta/a"), std::string::npos) << what;
  EXPECT_NE(what.find("step"), std::string::npos) << what;
  fs::remove_all(d);
}

// A bound between the overlaps of the confinement (< 0.035 here) and of the shear at 750 Pa (0.041 at step 250,
// measured): the guard trips in the shear phase, after the
// first snapshot; that snapshot is the restart state left on disk and reads back whole.
TEST(GuardRun, OverlapBoundTripsInShearAndKeepsTheLastSnapshot) {
  const fs::path d = scratch("bound");
  std::string what;
  const auto j = run_tripping(
      "[particles]\ncount = 100\nseed = 3\n[shear]\ninertial_number = 0.05\n"
      "[run]\nsteps = 2000\nobserve_interval = 50\nsnapshot_interval = 100\nguard_overlap = 0.04\n"
      "[output]\nprogress = false\n"
      // the trip step below was measured on the particles in their generation order (a Morton reorder
      // changes the summation orders, and this small packing's trajectory then departs at round-off)
      "[neighbours]\nreorder = false\n",
      d, &what);
  EXPECT_EQ(j.at("guard"), guard_name(GuardKind::overlap));
  EXPECT_NE(what.find("shear step"), std::string::npos) << what;
  World back;
  ASSERT_NO_THROW(load_restart(d.string(), back));
  EXPECT_EQ(back.p.size(), 100u);
  EXPECT_NE(what.find("shear step 250 "), std::string::npos) << what;
  EXPECT_EQ(back.step, 200) << "the last snapshot before the trip at step 250";
  fs::remove_all(d);
}

// The set-up warning: a stiffness number below 100 is named in `densus check` and the run's warnings.
TEST(GuardRun, LowStiffnessNumberWarnsAtSetUp) {
  const Settings s = derive_settings(load_scene_text("[shear]\nnormal_stress = 1e5\n", "soft.toml"));
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_NE(s.warnings.back().find("stiffness number"), std::string::npos) << s.warnings.back();
  const Settings ok = derive_settings(load_scene_text("[shear]\nnormal_stress = 750\n", "ok.toml"));
  for (const auto& w : ok.warnings) EXPECT_EQ(w.find("stiffness number"), std::string::npos) << w;
}

// Runaway kinetic energy in a run: two free spheres that touch nothing (no plates glued, no servo, no shear),
// one given 50 m/s along x (periodic: it stays in the box) after the set-up, as an unstable mode would leave it.
// 1/2 m v^2 = 205 J against E_ref of a few mJ: the guard stops the run at its first check (step 2), names the
// sphere and the energies, summary.json names the guard, and the snapshot of step 0 reads back whole.
TEST(GuardRun, RunawayKineticEnergyStopsTheRunAndNamesTheParticle) {
  const fs::path d = scratch("runaway");
  const char* text =
      "[particles]\ndensity = 2500\ninline = [[0.2, 0.5, 0.5, 0.025], [0.7, 0.5, 0.5, 0.025]]\n"
      "[box]\nlength_x = 1.0\nheight = 1.0\n[prepare]\nenabled = false\n"
      "[shear]\nservo = false\nshear_rate = 0.0\nglue_gap = -1.0\n"
      "[run]\nsteps = 20\nobserve_interval = 2\nsnapshot_interval = 10\n[output]\nprogress = false\n";
  RunOptions opt;
  opt.out_dir = d.string();
  opt.threads = 1;
  opt.quiet = true;
  Simulation sim(load_scene_text(text, "runaway.toml"), opt);
  sim.setup_particles();
  sim.world().p.vel[1].x = 50;
  const auto e = thrown<GuardError>([&] { sim.run(); });
  ASSERT_TRUE(e) << "a runaway kinetic energy went unnoticed";
  const std::string what = e->what();
  EXPECT_NE(what.find("shear step 2 "), std::string::npos) << what;
  EXPECT_NE(what.find("guard runaway kinetic energy"), std::string::npos) << what;
  EXPECT_NE(what.find("particle 1 carries"), std::string::npos) << what;
  EXPECT_NE(what.find("kinetic energy 20"), std::string::npos) << what;  // 205 J
  std::ifstream in(d / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("status"), "failed");
  EXPECT_EQ(j.at("guard"), guard_name(GuardKind::runaway_kinetic));
  World back;
  ASSERT_NO_THROW(load_restart(d.string(), back));
  ASSERT_EQ(back.p.size(), 2u);
  EXPECT_EQ(back.step, 0);
  EXPECT_EQ(back.p.vel[1].x, 50.0);
  fs::remove_all(d);
}
