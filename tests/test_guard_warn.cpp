// What the guards say short of stopping a run, and the guard path of a film doing
// positive work in a whole run.
//  - an overlap above run.warn_overlap (below run.guard_overlap) is a warning: recorded once with step, pair and
//    value, listed in summary.json, and the run goes on with the very same dynamics;
//  - the set-up names the lubrication film as the stress scale when it, not T_y, loads the springs (a warning),
//    and refuses a scene whose closest film would push spheres a radius into each other;
//  - a preparation that hits prepare.max_steps says T_y in significant digits;
//  - a film made to do positive work in a run (test-only fault hook, production guard code) stops the run with
//    step, pair and values, summary.json names the guard, and the last snapshot reads back.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ecs/schedule.hpp"
#include "ecs/io/scene.hpp"
#include "ecs/io/snapshot.hpp"
#include "ecs/simulation.hpp"
#include "kernels/guards.hpp"
#include "tests/scratch.hpp"
#include "tests/thrown.hpp"

using namespace densus;
namespace fs = std::filesystem;

namespace {

fs::path fresh(const std::string& name) { return fresh_scratch_dir("warn_" + name); }

RunOptions options(const fs::path& d) {
  RunOptions opt;
  opt.out_dir = d.string();
  opt.threads = 1;
  opt.quiet = true;
  return opt;
}

nlohmann::json summary(const fs::path& d) {
  std::ifstream in(d / "summary.json");
  return nlohmann::json::parse(in);
}

// N = 100 at 750 Pa, I = 0.05: the largest overlap passes 0.03 a in the shear (0.041 at step 250, measured
// for test_guard_run's bound test) and stays far below the 0.25 guard.
const char* kDry =
    "[particles]\ncount = 100\nseed = 3\n[shear]\ninertial_number = 0.05\n"
    "[run]\nsteps = 600\nobserve_interval = 50\nsnapshot_interval = 300\n[output]\nprogress = false\n";

}  // namespace

TEST(GuardWarn, OverlapAboveTheWarningLevelIsSaidOnceAndChangesNothing) {
  const fs::path a = fresh("warned"), b = fresh("quiet");
  Scene warned = load_scene_text(kDry, "dry.toml");
  warned.set("run.warn_overlap=0.03");
  Scene quiet = load_scene_text(kDry, "dry.toml");
  quiet.set("run.warn_overlap=10.0");
  Simulation sa(warned, options(a)), sb(quiet, options(b));
  ASSERT_NO_THROW(sa.run());
  ASSERT_NO_THROW(sb.run());
  const auto ja = summary(a), jb = summary(b);
  EXPECT_EQ(ja.at("status"), "ok");
  ASSERT_EQ(ja.at("run_warnings").size(), 1u) << ja.at("run_warnings").dump();
  const auto& w = ja.at("run_warnings")[0];
  EXPECT_EQ(w.at("kind"), "overlap");
  EXPECT_GE(w.at("step").get<int64_t>(), 0);
  EXPECT_GT(w.at("value").get<double>(), 0.03);
  EXPECT_LT(w.at("value").get<double>(), 0.25);
  EXPECT_EQ(w.at("level").get<double>(), 0.03);
  ASSERT_EQ(w.at("pair").size(), 2u);
  EXPECT_GE(w.at("pair")[0].get<int64_t>(), 0);
  EXPECT_NE(w.at("message").get<std::string>().find("overlaps by delta/a"), std::string::npos);
  EXPECT_NE(w.at("message").get<std::string>().find("step " + std::to_string(w.at("step").get<int64_t>())),
            std::string::npos);
  // the largest overlap the guards saw: at least the warned one, the same in both runs
  EXPECT_GE(ja.at("overlap_max").at("value").get<double>(), w.at("value").get<double>());
  EXPECT_EQ(ja.at("overlap_max").at("value"), jb.at("overlap_max").at("value"));
  EXPECT_TRUE(jb.at("run_warnings").empty());
  // warning is observation only: the two runs end in the same bits
  const World &wa = sa.world(), &wb = sb.world();
  ASSERT_EQ(wa.p.size(), wb.p.size());
  for (std::size_t k = 0; k < wa.p.size(); ++k) {
    ASSERT_EQ(wa.p.pos[k].x, wb.p.pos[k].x) << k;
    ASSERT_EQ(wa.p.vel[k].y, wb.p.vel[k].y) << k;
  }
  EXPECT_EQ(ja.at("mu"), jb.at("mu"));
  fs::remove_all(a);
  fs::remove_all(b);
}

// delta/a ~ 270 eta gammadot / (k_n/a) = 270 Iv T_y / (k_n/a) (kernels/guards.hpp): 0.085 at Iv = 0.21
// (shear_lub.toml: no warning, at eps/a 0.035 and 0.001 alike), 0.243 at Iv = 0.6 (the stability map's 300 Pa s
// row, which tripped the 0.25 guard: a warning naming the films), 1.22 at Iv = 3 (refused, naming the key).
TEST(GuardWarn, FilmCompressionAtSetUpNamesTheLubricationAsTheStressScale) {
  auto setup = [](double iv, double eps = 0.035) {
    const std::string text =
        "[particles]\ncount = 60\nseed = 2\n[contact]\nroughness = " + std::to_string(eps) +
        "\n[shear]\ninertial_number = 0.14\n[fluid]\nviscous_number = " + std::to_string(iv) +
        "\n[output]\nprogress = false\n";
    Simulation sim(load_scene_text(text, "lub.toml"), RunOptions{});
    sim.setup_particles();
    return sim.settings();
  };
  auto film = [](const Settings& s) -> std::string {
    for (const auto& w : s.warnings)
      if (w.find("lubrication films") != std::string::npos) return w;
    return "";
  };
  EXPECT_EQ(film(setup(0.21)), "") << "the reference scene's films stay below kFilmWarn";
  EXPECT_EQ(film(setup(0.21, 0.001)), "") << "ran fine in the stability map (largest overlap 0.12 a)";
  const Settings s = setup(0.6);
  const std::string w = film(s);
  ASSERT_NE(w, "") << "no film warning at Iv = 0.6";
  EXPECT_NE(w.find("viscous stress eta gammadot = 450 Pa"), std::string::npos) << w;  // Iv T_y
  EXPECT_NE(w.find("sees only T_y"), std::string::npos) << w;
  const double expect = 270 * s.viscosity * s.shear_rate / s.contact.kn_over_r;
  EXPECT_NEAR(expect, 270 * 0.6 * 750 / 5e5, 1e-12);
  const auto at = w.find("(k_n/a) = ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_NEAR(std::strtod(w.c_str() + at + 10, nullptr), expect, 1e-5 * expect) << w;
  // a whole radius: refused before any preparation, naming the key
  const auto refused = thrown<SceneError>([&] { setup(3.0); });
  ASSERT_TRUE(refused) << "Iv = 3 (delta/a ~ 1.2) was accepted";
  const std::string m = refused->what();
  EXPECT_NE(m.find("fluid.viscous_number"), std::string::npos) << m;
  EXPECT_NE(m.find("refused"), std::string::npos) << m;
}

// A confinement stopped by prepare.max_steps while the plate is still moving in: the message gives T_y in
// significant digits, equal to the world's, with the target and the rest ratio (it printed "T_y = 0.000000 Pa"
// for anything below 5e-7 Pa).
TEST(GuardWarn, PreparationLimitMessageGivesTyInSignificantDigits) {
  const char* text =
      "[particles]\ncount = 60\nseed = 4\n[shear]\nnormal_stress = 1.0\ninertial_number = 0.05\n"
      "[prepare]\nmax_steps = 6000\n[output]\nprogress = false\n";
  Simulation sim(load_scene_text(text, "soft.toml"), RunOptions{});
  sim.setup_particles();
  const auto e = thrown<RunError>([&] { sim.confine(); });
  ASSERT_TRUE(e) << "prepared within 6000 steps: the test needs an unfinished confinement";
  const std::string m = e->what();
  const World& w = sim.world();
  const double Ty = w.plates[1].force.y / (w.box.Lx * w.box.Lz);
  ASSERT_NE(Ty, 0.0) << "the plate should press on the packing at step 6000 (15 Pa, measured): " << m;
  const auto at = m.find("T_y = ");
  ASSERT_NE(at, std::string::npos) << m;
  const double printed = std::strtod(m.c_str() + at + 6, nullptr);
  EXPECT_NE(printed, 0.0) << m;
  EXPECT_NEAR(printed, Ty, 1e-3 * std::abs(Ty)) << m;  // %.4g
  EXPECT_NE(m.find("against the target shear.normal_stress = 1 Pa"), std::string::npos) << m;
  EXPECT_NE(m.find("unbalanced force ratio"), std::string::npos) << m;
}

// The positive-lubrication-work guard in a whole run. No scene can make a film inject energy (the levers are
// consistent, tests/test_pair_power.cpp), so the fault hook flips the sign of one film's dissipative power on
// the guard step at shear step 20, as a sign error in a kernel would leave it; the check that reads it is the
// production guards system. The run stops there naming the step, the pair and the power against its scale;
// summary.json says failed with the guard; restart.h5 holds the snapshot of step 10 and reads back.
TEST(GuardWarn, PositiveFilmPowerInARunStopsItAndKeepsTheLastSnapshot) {
  const fs::path d = fresh("lubpower");
  const char* text =
      "[particles]\ncount = 100\nseed = 3\n[shear]\ninertial_number = 0.14\n[fluid]\nviscous_number = 0.21\n"
      "[run]\nsteps = 60\nobserve_interval = 10\nsnapshot_interval = 10\n[output]\nprogress = false\n";
  struct Hook {
    int64_t flipped_i = -1, flipped_j = -1;
    ~Hook() { Schedule::before_system = nullptr; }
  } hook;
  Schedule::before_system = [&hook](const System& sys, World& w) {
    if (sys.name != "guards" || w.phase != Phase::shear || w.step != 20) return;
    std::size_t best = w.pairs.size();
    for (std::size_t q = 0; q < w.pairs.size(); ++q)  // the most dissipative film
      if (w.pairs.edge[q] && (best == w.pairs.size() || w.pairs.lub_power[q] < w.pairs.lub_power[best])) best = q;
    ASSERT_LT(best, w.pairs.size());
    ASSERT_LT(w.pairs.lub_power[best], 0.0) << "a film in the shear dissipates";
    w.pairs.lub_power[best] = -w.pairs.lub_power[best];
    hook.flipped_i = w.p.id[w.pairs.i[best]];
    hook.flipped_j = w.p.id[w.pairs.j[best]];
  };
  Simulation sim(load_scene_text(text, "lub.toml"), options(d));
  const auto e = thrown<GuardError>([&] { sim.run(); });
  ASSERT_TRUE(e) << "a film doing positive work went unnoticed";
  const std::string what = e->what();
  EXPECT_EQ(e->guard, guard_name(GuardKind::lub_positive_power));
  ASSERT_GE(hook.flipped_i, 0);
  EXPECT_NE(what.find("shear step 20 "), std::string::npos) << what;
  EXPECT_NE(what.find("pair (" + std::to_string(hook.flipped_i) + ", " + std::to_string(hook.flipped_j) + ")"),
            std::string::npos)
      << what;
  EXPECT_NE(what.find("does positive work: power "), std::string::npos) << what;
  EXPECT_NE(what.find("power scale"), std::string::npos) << what;
  const auto j = summary(d);
  EXPECT_EQ(j.at("status"), "failed");
  EXPECT_EQ(j.at("guard"), guard_name(GuardKind::lub_positive_power));
  EXPECT_NE(j.at("error").get<std::string>().find("shear step 20 "), std::string::npos);
  World back;
  ASSERT_NO_THROW(load_restart(d.string(), back));
  EXPECT_EQ(back.step, 10) << "the last snapshot before the trip";
  EXPECT_EQ(back.p.size(), 100u);
  for (const Vec3& x : back.p.pos) ASSERT_TRUE(std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z));
  fs::remove_all(d);
}
