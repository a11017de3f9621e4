// HDF5: the H5MD layout, the snapshot round trip and the summary contract.
#include <gtest/gtest.h>

#include "tests/scratch.hpp"

#include <filesystem>
#include <memory>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ecs/io/h5.hpp"
#include "ecs/io/scene.hpp"
#include "ecs/simulation.hpp"
#include "ecs/io/snapshot.hpp"

using namespace densus;

namespace {
const char* small_scene =
    "[particles]\ncount = 150\nseed = 3\n[run]\nsteps = 600\nobserve_interval = 50\nsnapshot_interval = 300\n"
    "average_from_strain = 0.0\n[shear]\ninertial_number = 0.05\n[output]\nprogress = false\npairs_interval = 200\n";
}

// The small scene, run to its end in a fresh directory.
std::unique_ptr<Simulation> run_small(const std::string& dir) {
  std::filesystem::remove_all(dir);
  RunOptions opt;
  opt.out_dir = dir;
  opt.quiet = true;
  auto sim = std::make_unique<Simulation>(load_scene_text(small_scene, "small.toml"), opt);
  sim->run();
  return sim;
}

TEST(IO, SnapshotRoundTripAndH5mdLayout) {
  const std::string dir = scratch_dir("io");
  const auto run = run_small(dir);
  const Simulation& sim = *run;
  const World& w = sim.world();

  World back;
  const RestartData r = load_restart(dir + "/run.h5", back);
  EXPECT_EQ(back.step, w.step);
  EXPECT_EQ(back.time, w.time);
  EXPECT_EQ(back.strain, w.strain);
  ASSERT_EQ(back.p.size(), w.p.size());
  for (std::size_t k = 0; k < w.p.size(); ++k) {
    ASSERT_EQ(back.p.pos[k], w.p.pos[k]);
    ASSERT_EQ(back.p.vel[k], w.p.vel[k]);
    ASSERT_EQ(back.p.omega[k], w.p.omega[k]);
    ASSERT_EQ(back.p.radius[k], w.p.radius[k]);
    ASSERT_EQ(back.p.body[k], w.p.body[k]);
  }
  ASSERT_EQ(back.pairs.i, w.pairs.i);
  for (std::size_t q = 0; q < w.pairs.size(); ++q) ASSERT_EQ(back.pairs.spring[q], w.pairs.spring[q]);
  EXPECT_EQ(back.plates[1].y, w.plates[1].y);
  EXPECT_EQ(back.plates[1].vel, w.plates[1].vel);
  // Observables: one row per 50 steps from step 0 to 600.
  EXPECT_EQ(r.observed_steps.size(), 13u);
  EXPECT_EQ(r.observables.at("mu").size(), 13u);
  EXPECT_EQ(r.observables.at("mu").back(), sim.observables()["mu"].back());

  auto f = h5::open_file(dir + "/run.h5");
  for (const char* path : {"/h5md", "/h5md/author", "/h5md/creator", "/parameters", "/particles/grains/position/value",
                           "/particles/grains/position/step", "/particles/grains/position/time",
                           "/particles/grains/box/edges/value", "/observables/T_x/value", "/observables/phi/step"})
    EXPECT_TRUE(h5::exists(f.id(), path)) << path;
  std::vector<hsize_t> dims;
  h5::read_double(f.id(), "/particles/grains/position/value", &dims);
  ASSERT_EQ(dims.size(), 3u);
  EXPECT_EQ(dims[0], 3u);  // frames at steps 0, 300, 600
  EXPECT_EQ(dims[1], 150u);
  EXPECT_EQ(dims[2], 3u);
  // Per-pair microstructure: frames at steps 200, 400, 600 with consistent rows.
  EXPECT_TRUE(h5::exists(f.id(), "/pairs/000002/f_contact"));
  EXPECT_FALSE(h5::exists(f.id(), "/pairs/000003"));
  {
    auto g = h5::group(f.id(), "/pairs/000002");
    EXPECT_EQ(h5::attr_int(g.id(), "step"), 600);
    std::vector<hsize_t> d1, d2;
    const auto gap = h5::read_double(g.id(), "gap", &d1);
    const auto fc = h5::read_double(g.id(), "f_contact", &d2);
    const auto contact = h5::read_int(g.id(), "contact");
    const auto id_j = h5::read_int(g.id(), "id_j");  // < 0: a plate row (docs/pairs-format.md)
    const auto body = h5::read_int(g.id(), "body");  // > 0 on a plate row: a glued sphere's holding row
    ASSERT_GT(d1[0], 0u);
    EXPECT_EQ(d2[0], d1[0]);
    long contacts = 0;
    for (std::size_t k = 0; k < gap.size(); ++k) {
      if (id_j[k] >= 0) contacts += contact[k];
      // A glued sphere's holding row carries the plate's hold at any gap within the glue range.
      if (contact[k] && !(id_j[k] < 0 && body[k] > 0)) {
        EXPECT_LT(gap[k], 0.035 * 0.035);  // h < eps <= roughness * largest radius
      }
    }
    long in_world = 0;
    for (uint8_t c : w.pairs.contact) in_world += c;
    EXPECT_EQ(contacts, in_world);  // dry: every exported sphere pair is a contact, and every contact is exported
  }
  const Scene stored = load_scene_text(read_scene_toml(dir + "/run.h5"), "stored");
  EXPECT_EQ(stored.integer("particles.count"), 150);

  // summary.json, parsed: the contract's keys with the values of this run.
  std::ifstream js(dir + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(js);
  for (const char* key :
       {"scene",         "particles",    "steps",    "dt",          "wall_seconds",    "particle_steps_per_second",
        "threads",       "strain",       "Iv",       "I",           "normal_stress",   "shear_rate",
        "viscosity",     "mu",           "mu_err",   "phi",         "phi_err",         "mu_contact",
        "mu_lub_normal", "mu_lub_shear", "mu_fluid", "mu_inertial", "sigma_xy_over_Tx"})
    EXPECT_TRUE(j.contains(key)) << key;
  const Settings& set = sim.settings();
  EXPECT_EQ(j["scene"], "small");
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["particles"], 150);
  EXPECT_EQ(j["steps"], 600);
  EXPECT_GE(j["threads"].get<int>(), 1);
  EXPECT_EQ(j["dt"].get<double>(), set.dt);
  EXPECT_EQ(j["shear_rate"].get<double>(), set.shear_rate);
  EXPECT_EQ(j["normal_stress"].get<double>(), 750.0);
  EXPECT_EQ(j["viscosity"].get<double>(), 0.0);
  EXPECT_EQ(j["strain"].get<double>(), sim.observables()["strain"].back());
  // V / H(t) dt summed: the servo moves H by well under 1 % over the run
  EXPECT_NEAR(j["strain"].get<double>(), set.shear_rate * set.dt * 600, 0.01 * set.shear_rate * set.dt * 600);
  EXPECT_TRUE(j["mu_lub_normal"].is_null());  // dry: not computed, not zero
  EXPECT_TRUE(j["mu_fluid"].is_null());
  EXPECT_GT(j["wall_seconds"].get<double>(), 0.0);
  // mu: 13 observed rows (average_from_strain = 0) in run.blocks = 10 blocks of one or two rows: the mean of
  // all 13 rows, the count average_samples reports, with a finite positive error bar.
  const auto& mu = sim.observables()["mu"];
  ASSERT_EQ(mu.size(), 13u);
  double mean = 0;
  for (std::size_t k = 0; k < 13; ++k) mean += mu[k] / 13;
  EXPECT_EQ(j["average_samples"], 13);
  EXPECT_NEAR(j["mu"].get<double>(), mean, 1e-12 * std::abs(mean) + 1e-15);
  EXPECT_GT(j["mu_err"].get<double>(), 0.0);
  // 13 samples are too few to call the window steady, and summary.json says so.
  EXPECT_EQ(j["steady"], false);
  EXPECT_NE(j["steady_reason"].get<std::string>().find("holds 13 samples of mu, fewer than the 50"), std::string::npos)
      << j["steady_reason"];
  EXPECT_GT(j["phi"].get<double>(), 0.3);
  EXPECT_LT(j["phi"].get<double>(), 0.74);
  for (const auto& e : sim.schedule().systems()) EXPECT_TRUE(j.contains("time_" + e.name)) << e.name;
}

TEST(IO, ParticlesFromH5mdAndCsv) {
  const std::string dir = scratch_dir("io_in");
  const auto run = run_small(dir);
  const Simulation& first = *run;
  // Start a new run from the last frame of the first: same spheres, same box.
  Simulation next(
      load_scene_text("[particles]\nfile = \"" + dir + "/run.h5\"\n[prepare]\nenabled = false\n", "from_h5.toml"),
      RunOptions{});
  next.setup_particles();
  const World& a = first.world();
  const World& b = next.world();
  ASSERT_EQ(b.p.size(), a.p.size());
  EXPECT_EQ(b.box.Lx, a.box.Lx);
  EXPECT_EQ(b.plates[1].y, a.plates[1].y - a.plates[0].y);
  for (std::size_t k = 0; k < a.p.size(); ++k) {  // frames are in id order (particles may be reordered)
    const std::size_t r = std::size_t(a.p.id[k]);
    ASSERT_EQ(b.p.pos[r], a.p.pos[k]);
    ASSERT_EQ(b.p.vel[r], a.p.vel[k]);
    ASSERT_EQ(b.p.radius[r], a.p.radius[k]);
  }
  // An H5MD file goes through the same checks as any explicit particle: a zero radius is refused.
  {
    auto f = h5::create_file(dir + "/bad.h5");
    const double pos[3] = {0.1, 0.2, 0.3}, rad[1] = {0.0};
    h5::write(h5::group(f.id(), "/particles/grains/position").id(), "value", {1, 1, 3}, pos);
    h5::write(h5::group(f.id(), "/particles/grains/radius").id(), "value", {1, 1}, rad);
  }
  try {
    Simulation bad(load_scene_text("[particles]\nfile = \"" + dir + "/bad.h5\"\n[box]\nlength_x = 1.0\nheight = 1.0\n",
                                   "bad_h5.toml"),
                   RunOptions{});
    bad.setup_particles();
    FAIL() << "a zero radius from an HDF5 file was accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.h5: sphere 0: radius must be > 0"), std::string::npos) << e.what();
  }
  // CSV with a header line, a comment and a bad row.
  const std::string csv = dir + "/p.csv";
  std::ofstream(csv) << "x,y,z,r\n# two spheres\n0.1,0.2,0.3,0.05\n0.3,0.2,0.3,0.05,1,0,0\n";
  Simulation c(
      load_scene_text("[particles]\nfile = \"" + csv + "\"\n[box]\nlength_x = 1.0\nheight = 1.0\n", "csv.toml"),
      RunOptions{});
  c.setup_particles();
  EXPECT_EQ(c.world().p.size(), 2u);
  EXPECT_EQ(c.world().p.vel[1].x, 1.0);
  std::ofstream(csv) << "0.1,0.2,0.3,0.05\n0.3,0.2,zz,0.05\n";
  try {
    Simulation d(
        load_scene_text("[particles]\nfile = \"" + csv + "\"\n[box]\nlength_x = 1.0\nheight = 1.0\n", "csv.toml"),
        RunOptions{});
    d.setup_particles();
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("p.csv:2"), std::string::npos) << e.what();
  }
}
