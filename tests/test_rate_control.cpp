// shear.rate_control = "rate": the plates move at V = gammadot H at every step, H the distance between the plate
// planes at the end of the step (kernels/plates.hpp hold_shear_rate), so the rate run is the nominal one while
// the packing dilates: on every observation row V/H = gammadot to round-off, the strain is gammadot times the
// shear time, and summary.json's shear_rate_run, I_run and Iv_run are the scene's I and Iv. The Lees-Edwards
// cell's images move at gammadot L_y(t) alike. (The energy budget in this mode: tests/test_energy_budget.cpp;
// threads and restarts: tests/test_determinism.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "ecs/io/scene.hpp"
#include "ecs/simulation.hpp"
#include "tests/cli.hpp"
#include "tests/scratch.hpp"

using namespace densus;

namespace {

// Lubricated start-up at I = 0.14, Iv = 0.2: the confined packing dilates by a few percent within 600 steps,
// so a fixed plate speed would shear it measurably slower (tests/test_fluid_viscous.cpp).
const char* text =
    "[particles]\ncount = 200\nseed = 3\n[shear]\ninertial_number = 0.14\nrate_control = \"rate\"\n"
    "[fluid]\nviscous_number = 0.2\n"
    "[run]\nsteps = 600\nobserve_interval = 20\naverage_from_strain = 0\n[output]\nprogress = false\n";

struct Ran {
  Observables obs;
  World world;
  Settings settings;
  nlohmann::json summary;
};

Ran run(const std::string& name, std::initializer_list<std::string> sets) {
  const std::string dir = scratch_dir(name);
  std::filesystem::remove_all(dir);
  Scene s = load_scene_text(text, "rate.toml");
  for (const std::string& a : sets) s.set(a);
  RunOptions opt;
  opt.out_dir = dir;
  opt.threads = 1;
  opt.quiet = true;
  Simulation sim(s, opt);
  sim.run();
  Ran r{sim.observables(), sim.world(), sim.settings(), {}};
  std::ifstream in(dir + "/summary.json");
  r.summary = nlohmann::json::parse(in);
  std::filesystem::remove_all(dir);
  return r;
}

// Relative round-off allowed on V/H against gammadot: gammadot H / H is within an ulp or two of gammadot.
constexpr double kRoundOff = 1e-14;

}  // namespace

TEST(RateControl, PlateCellRunsTheNominalRateAtEveryRow) {
  const Ran r = run("rate_plates", {});
  const double g = r.settings.shear_rate, dt = r.settings.dt;
  ASSERT_GT(g, 0.0);
  const auto &rate = r.obs["shear_rate"], &H = r.obs["H"], &strain = r.obs["strain"];
  std::size_t sheared = 0, first = rate.size();
  for (std::size_t k = 0; k < rate.size(); ++k) {
    if (r.obs.step[k] == 0) continue;  // the row of the start of the shear
    if (first == rate.size()) first = k;
    ++sheared;
    EXPECT_NEAR(rate[k] / g, 1.0, kRoundOff) << "row " << k;
    // the strain integration: gammadot dt per step
    EXPECT_NEAR(strain[k], g * dt * double(r.obs.step[k]), 1e-12 * strain[k]) << "row " << k;
  }
  EXPECT_EQ(sheared, 600u / 20u);
  // The gap changed enough that a fixed plate speed would have run a rate visibly off the nominal one.
  EXPECT_GT(H.back() / H[first], 1.005);
  // The final state: the plates' relative speed is gammadot times their distance, and V records it.
  const World& w = r.world;
  const double V = w.plates[1].vel.x - w.plates[0].vel.x, gap = w.plates[1].y - w.plates[0].y;
  EXPECT_NEAR(V / gap, g, kRoundOff * g);
  EXPECT_EQ(w.plate_speed, V);
  EXPECT_EQ(w.plates[0].vel.x, -w.plates[1].vel.x);
  // summary.json: the mode, and the run values equal to the nominal ones.
  EXPECT_EQ(r.summary.at("rate_control"), "rate");
  EXPECT_NEAR(r.summary.at("shear_rate_run").get<double>() / g, 1.0, 1e-12);
  EXPECT_NEAR(r.summary.at("Iv_run").get<double>() / r.settings.Iv, 1.0, 1e-12);
  EXPECT_NEAR(r.summary.at("I_run").get<double>() / r.settings.inertial_number, 1.0, 1e-12);
}

TEST(RateControl, VelocityModeKeepsThePlateSpeedOfTheStart) {
  // The same scene in the default mode: V fixed, so the rate falls with the dilation the rate mode absorbs.
  const Ran r = run("rate_velocity", {"shear.rate_control=\"velocity\""});
  const double g = r.settings.shear_rate;
  EXPECT_EQ(r.summary.at("rate_control"), "velocity");
  const World& w = r.world;
  const double V = w.plates[1].vel.x - w.plates[0].vel.x;
  EXPECT_EQ(V, w.plate_speed);
  const auto& H = r.obs["H"];
  EXPECT_NEAR(V, g * H.front(), 1e-6 * V);  // gammadot H_0 (H_0 the gap at the start of the shear)
  EXPECT_LT(r.obs["shear_rate"].back() / g, 1 / 1.005);
}

TEST(RateControl, LeesEdwardsImagesMoveAtTheNominalRate) {
  const Ran r = run("rate_le", {"shear.boundary=\"lees_edwards\"", "shear.inertial_number=0.1",
                                "fluid.viscous_number=0.1", "lubrication.pairs=\"cutoff\""});
  const double g = r.settings.shear_rate;
  const World& w = r.world;
  ASSERT_TRUE(w.box.sheared());
  const auto &rate = r.obs["shear_rate"], &H = r.obs["H"];
  for (std::size_t k = 0; k < rate.size(); ++k) {
    if (r.obs.step[k] > 0) {
      EXPECT_NEAR(rate[k] / g, 1.0, kRoundOff) << "row " << k;
    }
  }
  EXPECT_GT(std::abs(H.back() / H.front() - 1), 1e-3);  // the L_y servo moved the cell height
  EXPECT_NEAR(w.box.le_speed / w.box.Ly, g, kRoundOff * g);
  EXPECT_EQ(w.box.le_speed, w.plate_speed);
  EXPECT_NEAR(r.summary.at("Iv_run").get<double>() / r.settings.Iv, 1.0, 1e-12);
}

TEST(RateControl, CheckNamesTheModeAndABadOneIsRefused) {
  using densus::test::quoted;
  using densus::test::shell;
  const std::string scene = std::string(DENSUS_SOURCE_DIR) + "/scenes/shear_lub.toml";
  const std::string check = quoted(DENSUS_BINARY) + " check " + quoted(scene);
  auto r = shell(check);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("rate control: velocity"), std::string::npos) << r.output;  // the reference protocol
  r = shell(check + " --set shear.rate_control=rate");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("rate control: rate"), std::string::npos) << r.output;
  r = shell(check + " --set shear.rate_control=strain");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("shear.rate_control"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"velocity\" or \"rate\""), std::string::npos) << r.output;
}
