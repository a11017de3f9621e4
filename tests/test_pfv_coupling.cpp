// The DEM-PFV coupling in the run loop (ecs/systems/pore_flow.cpp): particles at rest give p = 0 exactly,
// a rigid translation gives no pressure, the fluid part of the stress closes sigma_xy against T_x, and
// the plate and particle fluid forces balance the pressure on the pores' walls.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>

#include "tests/run_helpers.hpp"
#include "tests/scratch.hpp"
#include "ecs/io/h5.hpp"
#include "ecs/io/scene.hpp"
#include "ecs/io/snapshot.hpp"
#include "ecs/settings.hpp"
#include "ecs/simulation.hpp"
#include "flow/pore_flow.hpp"

using namespace densus;

namespace {

// A jittered 4 x 6 x 4 lattice of non-touching spheres (spacing s, radius 0.4 s) between fixed plates,
// no glue, no shear: nothing but the given velocities moves the spheres (no contact, no gravity).
std::unique_ptr<Simulation> lattice(const std::string& velocity, double viscosity = 0.1) {
  const double s = 0.05;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jit(-0.02 * s, 0.02 * s), unit(-1, 1);
  std::string rows;
  char buf[256];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 4; ++k) {
        Vec3 v;
        if (velocity == "translation") v = {0.01, 0, -0.003};
        if (velocity == "random") v = Vec3{unit(rng), unit(rng), unit(rng)} * 0.01;
        std::snprintf(buf, sizeof buf, "%s[%.17g, %.17g, %.17g, %g, %.17g, %.17g, %.17g]", rows.empty() ? "" : ", ",
                      (i + 0.5) * s + jit(rng), (j + 0.5) * s + jit(rng), (k + 0.5) * s + jit(rng), 0.4 * s, v.x, v.y,
                      v.z);
        rows += buf;
      }
  const std::string text = "[particles]\ninline = [" + rows +
                           "]\n[box]\nlength_x = 0.2\nlength_z = 0.2\nheight = 0.3\n[prepare]\nenabled = false\n"
                           "[shear]\nservo = false\nshear_rate = 0.0\nglue_gap = -1.0\n"
                           "[fluid]\nviscosity = " +
                           std::to_string(viscosity) +
                           "\ncoupling = true\nalpha = 100.0\n"
                           "[lubrication]\npairs = \"triangulation\"\n[run]\nsteps = 3\nobserve_interval = 1\n";
  auto sim = std::make_unique<Simulation>(load_scene_text(text, "lattice.toml"), RunOptions{});
  sim->setup_particles();
  sim->begin_shear();
  return sim;
}

// A scene whose 4th line has a bad value: the error names the file and line and the accepted word.
void expect_scene_error(const char* toml, const char* word) {
  try {
    derive_settings(load_scene_text(toml, "bad.toml"));
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml:4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
  }
}

double max_abs_pressure(const World& w) {
  double m = 0;
  for (double p : w.fluid.pressure) m = std::max(m, std::abs(p));
  return m;
}

}  // namespace

TEST(PoreFlowCoupling, ParticlesAtRestGiveZeroPressureAndForce) {
  const auto sim = lattice("rest");
  for (int k = 0; k < 3; ++k) sim->step();
  const World& w = sim->world();
  ASSERT_TRUE(w.fluid.flow);
  ASSERT_GT(w.fluid.pressure.size(), 500u);  // the pores exist (about 6 per sphere)
  EXPECT_EQ(max_abs_pressure(w), 0.0);
  for (const Vec3& f : w.fluid.force) ASSERT_EQ(f, Vec3{});
  EXPECT_EQ(w.fluid.plate_force[0], Vec3{});
  EXPECT_EQ(w.fluid.plate_force[1], Vec3{});
}

TEST(PoreFlowCoupling, RigidTranslationGivesNoPressure) {
  // The whole packing slides along the plates (x and z) at one velocity: no pore changes volume, so the
  // pressure is round-off against that of a random motion of the same size.
  const auto moving = lattice("translation"), random = lattice("random");
  moving->step();
  random->step();
  const double pr = max_abs_pressure(random->world());
  ASSERT_GT(pr, 0.0);
  EXPECT_LT(max_abs_pressure(moving->world()), 1e-9 * pr);
}

// The explicit drag check at each network build: dt D_fluid (ecs/neighbour_rebuild.cpp) is linear in the
// viscosity; a build above the measured stability limit 0.4 (bench/RESULTS.md, stability map II: 0.42 ran,
// 0.43 diverged) stops the run naming the drag, below it runs.
TEST(PoreFlowCoupling, DragCheckRefusesAboveTheMeasuredLimit) {
  const double base = lattice("rest")->world().fluid.max_dt_D;
  ASSERT_GT(base, 0.0);
  const double eta_ok = 0.1 * 0.3 / base, eta_bad = 0.1 * 0.6 / base;  // dt D = 0.3 and 0.6
  const auto ok = lattice("rest", eta_ok);
  EXPECT_NEAR(ok->world().fluid.max_dt_D, 0.3, 0.3 * 1e-3);  // the estimate is linear in eta
  try {
    lattice("rest", eta_bad);
    ADD_FAILURE() << "dt D_fluid = 0.6 was not refused";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("too stiff"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("time.step_factor"), std::string::npos) << e.what();
  }
}

TEST(PoreFlowCoupling, SigmaXyWithFluidAgreesWithTx) {
  // A short coupled shear of the full model: the stress parts, the fluid one included, add up to the
  // plate traction averaged over the run's second half (momentum balance of the sample; the tolerance
  // covers the inertia of the unsteady start at this size).
  const char* text =
      "[particles]\ncount = 300\nseed = 11\n[shear]\ninertial_number = 0.14\n"
      "[fluid]\nviscous_number = 0.2\ncoupling = true\nalpha = 100.0\n[lubrication]\npairs = \"triangulation\"\n"
      "[run]\nsteps = 3000\nobserve_interval = 20\nguard_overlap = 0.5\n[output]\nprogress = false\n";  // the coupled
                                                                                                        // start-up
                                                                                                        // transient
                                                                                                        // compresses
                                                                                                        // contacts
                                                                                                        // (delta/a
                                                                                                        // about 0.25 at
                                                                                                        // N = 300)
  RunOptions opt;
  opt.out_dir = scratch_dir("pfv_stress");
  opt.quiet = true;
  opt.threads = 2;
  Simulation sim(load_scene_text(text, "pfv.toml"), opt);
  sim.run();
  const Observables& o = sim.observables();
  const auto& tx = o["T_x"];
  const auto& sxy = o["sigma_xy"];
  const auto& sf = o["sigma_xy_fluid"];
  const auto& pp = o["pore_pressure"];
  double mt = 0, ms = 0, mf = 0, mp = 0;
  const std::size_t from = tx.size() / 2;
  for (std::size_t r = from; r < tx.size(); ++r) mt += tx[r], ms += sxy[r], mf += sf[r], mp += pp[r];
  const double n = double(tx.size() - from);
  mt /= n, ms /= n, mf /= n, mp /= n;
  std::printf("T_x %.4g sigma_xy %.4g (fluid %.4g), mean pore pressure %.4g Pa\n", mt, ms, mf, mp);
  EXPECT_NEAR(ms / mt, 1.0, 0.1);
  EXPECT_NE(mf, 0.0);
  EXPECT_LT(sim.world().fluid.max_dt_D, 1.0);  // the explicit coupling stays in its stable range
  // The mass balance of every observed solve (flow_balance_*: round-off, about 1e-12; a wrong right-hand
  // side or a broken factor shows as O(1)).
  double worst = 0;
  for (const char* key : {"flow_balance_pore", "flow_balance_total"}) {
    ASSERT_EQ(o[key].size(), tx.size());
    for (double x : o[key]) worst = std::max(worst, x);
  }
  EXPECT_LT(worst, 1e-8);
  EXPECT_GT(o["flow_balance_pore"].back(), 0.0);  // evaluated in the run, not a default
  // The fluid frames: per pore a pressure, a volume and four vertices; the restart's network inputs.
  auto f = h5::open_file(opt.out_dir + "/run.h5");
  const auto frames = h5::children(h5::group(f.id(), "/fluid").id());
  ASSERT_EQ(frames.size(), 2u);  // at the start of shear and at the end
  auto g = h5::group(f.id(), "/fluid/" + frames.back());
  const auto p = h5::read_double(g.id(), "pressure"), v = h5::read_double(g.id(), "volume");
  const auto vert = h5::read_int(g.id(), "vertices");
  ASSERT_EQ(p.size(), sim.world().fluid.pressure.size());
  EXPECT_EQ(v.size(), p.size());
  EXPECT_EQ(vert.size(), 4 * p.size());
  for (double x : v) ASSERT_GT(x, 0.0);
  EXPECT_EQ(h5::attr_int(g.id(), "step"), 3000);
  EXPECT_EQ(h5::read_double(h5::group(f.id(), "/restart").id(), "flow_build_pos").size(), 3 * 300u);
}

TEST(PoreFlowCoupling, SceneKeysAndErrors) {
  const Scene ok = load_scene_text(
      "[fluid]\nviscosity = 0.1\ncoupling = true\nalpha = 3.0\nbottom = \"pressure\"\nbottom_pressure = 10.0\n"
      "top = \"no_flux\"\ngradient_x = 2.5\n",
      "pfv.toml");
  const Settings s = derive_settings(ok);
  EXPECT_TRUE(s.fluid_coupling);
  EXPECT_EQ(s.flow.alpha, 3.0);
  EXPECT_TRUE(s.flow.bc[0].pressure);
  EXPECT_EQ(s.flow.bc[0].value, 10.0);
  EXPECT_FALSE(s.flow.bc[1].pressure);
  EXPECT_EQ(s.flow.gradient.x, 2.5);
  // The reference: no flux at the bottom, p = 0 at the top.
  const Settings r = derive_settings(load_scene_text("[fluid]\nviscosity = 0.1\ncoupling = true\n", "ref.toml"));
  EXPECT_FALSE(r.flow.bc[0].pressure);
  EXPECT_TRUE(r.flow.bc[1].pressure);
  EXPECT_EQ(r.flow.bc[1].value, 0.0);
  // Dry: the coupling is off, with a warning.
  const Settings dry = derive_settings(load_scene_text("[fluid]\ncoupling = true\n", "dry.toml"));
  EXPECT_FALSE(dry.fluid_coupling);
  EXPECT_FALSE(dry.warnings.empty());
  expect_scene_error("[fluid]\nviscosity = 0.1\ncoupling = true\nbottom = \"open\"\n", "no_flux");
  EXPECT_FALSE(r.flow_rebuild_edges);
  EXPECT_TRUE(
      derive_settings(load_scene_text("[fluid]\nviscosity = 0.1\ncoupling = true\nrebuild = \"edges\"\n", "e.toml"))
          .flow_rebuild_edges);
  expect_scene_error("[fluid]\nviscosity = 0.1\ncoupling = true\nrebuild = \"always\"\n", "edges");
}

// fluid.rebuild = "edges": the network is kept across pair-list rebuilds until a pore edge changed by twice
// the rebuild displacement, and a restart between two network builds (it rebuilds the kept network from
// the saved build inputs, then tests the same criterion) continues bit for bit.
TEST(PoreFlowCoupling, KeptNetworkRebuildsLessAndRestartsExactly) {
  const char* text =
      "[particles]\ncount = 300\nseed = 11\n[shear]\ninertial_number = 0.14\n"
      "[fluid]\nviscous_number = 0.2\ncoupling = true\nalpha = 100.0\nrebuild = \"edges\"\n"
      "[lubrication]\npairs = \"triangulation\"\nrebuild_displacement = 0.1\n"
      "[run]\nobserve_interval = 100\nsnapshot_interval = 300\n[output]\nprogress = false\n";
  auto scene = [&](const char* steps) {
    Scene s = load_scene_text(text, "kept.toml");
    s.set(steps);
    return s;
  };
  const std::string base = scratch_dir("pfv_kept");
  RunRecord rec;
  const World one = test::run(scene("run.steps=600"), base + "_1", 1, "", &rec);
  EXPECT_GE(rec.flow.builds, 3);                     // the network did rebuild, on its own criterion
  EXPECT_LT(rec.flow.builds, one.neighbour_builds);  // and the pair list also alone
  test::run(scene("run.steps=300"), base + "_first", 1);
  Scene cont = load_scene_text(read_scene_toml(base + "_first/run.h5"), "stored");
  cont.set("run.steps=600");
  const World resumed = test::run(cont, base + "_second", 1, base + "_first/run.h5");
  EXPECT_EQ(resumed.step, one.step);
  EXPECT_TRUE(test::same_bits(one.p.pos, resumed.p.pos));
  EXPECT_TRUE(test::same_bits(one.p.vel, resumed.p.vel));
  EXPECT_TRUE(test::same_bits(one.fluid.force, resumed.fluid.force));
  EXPECT_TRUE(test::same_bits(one.fluid.pressure, resumed.fluid.pressure));
}

// The lagged-network scene (N = 300, lag 60) of the two tests below, with their settings.
namespace {
Scene lagged_scene(const char* steps, const char* extra = nullptr) {
  Scene s = load_scene_text(
      "[particles]\ncount = 300\nseed = 11\n[shear]\ninertial_number = 0.14\n"
      "[fluid]\nviscous_number = 0.2\ncoupling = true\nalpha = 100.0\nrebuild = \"edges\"\nrebuild_lag = 60\n"
      "[lubrication]\npairs = \"triangulation\"\nrebuild_displacement = 0.1\n"
      "[run]\nobserve_interval = 100\nsnapshot_interval = 300\n[output]\nprogress = false\n",
      "lagged.toml");
  s.set(steps);
  if (extra) s.set(extra);
  return s;
}
}  // namespace

// fluid.rebuild_lag: a due network is built (from the positions predicted for its adoption; on its own
// thread when the run has two) and adopted a fixed number of steps later. The run is the same bits on 1 and
// 2 threads (the step of adoption does not depend on when the thread finishes), differs from the unlagged
// run (the lag acts), and a restart taken while a build is under way (its inputs are in restart.h5)
// continues bit for bit.
TEST(PoreFlowCoupling, LaggedNetworkSameOnAnyThreadsAndRestartsExactly) {
  const std::string base = scratch_dir("pfv_lag");
  RunRecord rec1, rec2;
  const World one = test::run(lagged_scene("run.steps=600"), base + "_1", 1, "", &rec1);
  const World two = test::run(lagged_scene("run.steps=600"), base + "_2", 2, "", &rec2);
  EXPECT_GE(rec1.flow.builds, 3);
  EXPECT_TRUE(test::same_bits(one.p.pos, two.p.pos));
  EXPECT_TRUE(test::same_bits(one.p.vel, two.p.vel));
  EXPECT_TRUE(test::same_bits(one.fluid.pressure, two.fluid.pressure));
  EXPECT_EQ(rec1.flow.builds, rec2.flow.builds);
  const World now = test::run(lagged_scene("run.steps=600", "fluid.rebuild_lag=0"), base + "_0", 1);
  EXPECT_FALSE(test::same_bits(one.p.pos, now.p.pos));

  test::run(lagged_scene("run.steps=280"), base + "_first", 2);  // a build started at 238 is adopted at 298
  {
    auto f = h5::open_file(base + "_first/restart.h5");
    auto r = h5::group(f.id(), "/restart");
    ASSERT_TRUE(h5::exists(r.id(), "flow_next_pos")) << "the restart must be taken while a build is under way";
    EXPECT_GT(h5::attr_int(r.id(), "flow_next_step"), 280);
  }
  Scene cont = load_scene_text(read_scene_toml(base + "_first/run.h5"), "stored");
  cont.set("run.steps=600");
  const World resumed = test::run(cont, base + "_second", 2, base + "_first/run.h5");
  EXPECT_EQ(resumed.step, one.step);
  EXPECT_TRUE(test::same_bits(one.p.pos, resumed.p.pos));
  EXPECT_TRUE(test::same_bits(one.p.vel, resumed.p.vel));
  EXPECT_TRUE(test::same_bits(one.fluid.pressure, resumed.fluid.pressure));
}

// fluid.rebuild_predict: a lagged network built from the positions extrapolated to its adoption step fits
// the packing it serves. Against the same run with the network built and used at once (lag 0), its fluid
// forces and positions stay closer than those of the network built from the start step's positions,
// and it is due less often (its edge criterion no longer counts the lag's affine shear).
TEST(PoreFlowCoupling, PredictedLaggedNetworkIsCloserToTheUnlaggedRun) {
  auto scene = [](const char* extra) { return lagged_scene("run.steps=600", extra); };
  const std::string base = scratch_dir("pfv_predict");
  RunRecord rec_now, rec_pred;
  const World at_once = test::run(scene("fluid.rebuild_lag=0"), base + "_0", 1);
  const World now = test::run(scene("fluid.rebuild_predict=false"), base + "_now", 1, "", &rec_now);
  const World pred = test::run(scene("fluid.rebuild_predict=true"), base + "_pred", 1, "", &rec_pred);
  // Per particle by id (the Morton reorder renumbers the particles at each run's own pair-list rebuilds).
  auto rms = [](const World& a, const World& b, auto field) {
    std::vector<std::size_t> ia(a.p.id.size()), ib(b.p.id.size());
    for (std::size_t k = 0; k < ia.size(); ++k) ia[std::size_t(a.p.id[k])] = k, ib[std::size_t(b.p.id[k])] = k;
    double s = 0;
    for (std::size_t q = 0; q < ia.size(); ++q) s += norm2(field(a)[ia[q]] - field(b)[ib[q]]);
    return std::sqrt(s / double(ia.size()));
  };
  auto force = [](const World& w) -> const std::vector<Vec3>& { return w.fluid.force; };
  auto position = [](const World& w) -> const std::vector<Vec3>& { return w.p.pos; };
  const double f_now = rms(now, at_once, force), f_pred = rms(pred, at_once, force);
  const double x_now = rms(now, at_once, position), x_pred = rms(pred, at_once, position);
  std::printf("from lag 0, RMS of the fluid forces: predicted %.3e, from the start step %.3e; of the positions "
              "%.3e, %.3e; builds %lld, %lld\n",
              f_pred, f_now, x_pred, x_now, (long long)rec_pred.flow.builds, (long long)rec_now.flow.builds);
  EXPECT_LT(f_pred, 0.9 * f_now);
  EXPECT_LT(x_pred, 0.8 * x_now);
  EXPECT_LT(rec_pred.flow.builds, rec_now.flow.builds);
  // How stale each network was when adopted (summary.json flow_adoption_edge_change_mean, mean radii).
  ASSERT_GT(rec_pred.flow.adoptions, 0);
  ASSERT_GT(rec_now.flow.adoptions, 0);
  const double stale_pred = rec_pred.flow.adoption_edge_change_sum / double(rec_pred.flow.adoptions);
  const double stale_now = rec_now.flow.adoption_edge_change_sum / double(rec_now.flow.adoptions);
  std::printf("edge change at adoption, mean radii: predicted %.4f, from the start step %.4f\n", stale_pred, stale_now);
  EXPECT_LT(stale_pred, 0.5 * stale_now);
  // A network adopted past the criterion (2 x 0.1 mean radii) is a run warning, said once (here one built
  // from its start step's positions and adopted 250 steps later; predicted, its largest is 0.16).
  auto stale_warnings = [](const World& w) {
    std::vector<RunWarning> out;
    for (const RunWarning& x : w.health.warnings)
      if (x.kind == "stale_network") out.push_back(x);
    return out;
  };
  EXPECT_TRUE(stale_warnings(pred).empty()) << "largest " << rec_pred.flow.adoption_edge_change_max;
  RunRecord rec_old;
  Scene late = lagged_scene("run.steps=600", "fluid.rebuild_lag=250");
  late.set("fluid.rebuild_predict=false");
  const World old = test::run(late, base + "_old", 1, "", &rec_old);
  const std::vector<RunWarning> w = stale_warnings(old);
  ASSERT_EQ(w.size(), 1u) << "largest " << rec_old.flow.adoption_edge_change_max;
  EXPECT_GT(w[0].value, w[0].level);
  EXPECT_DOUBLE_EQ(w[0].level, 0.2);
  EXPECT_GT(w[0].step, 250);
}
