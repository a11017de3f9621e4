// A singular pore network makes the run stop loudly (ecs/pore_flow_build.cpp, ecs/systems/pore_flow.cpp):
// the pressure solver reports where its first factorisation failed and which fallback it accepted, and a
// run whose network has an isolated pore, or a part without an imposed pressure, stops at the first solve
// that does not balance the volume rates, naming the step and what to change, with run.h5, summary.json and
// restart.h5 intact. The networks are made singular by the test-only hook of flow/pore_network.hpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ecs/io/snapshot.hpp"
#include "ecs/io/scene.hpp"
#include "ecs/run_error.hpp"
#include "ecs/simulation.hpp"
#include "flow/pore_network.hpp"
#include "flow/pressure_solver.hpp"
#include "tests/scratch.hpp"
#include "tests/thrown.hpp"

using namespace densus;
namespace fs = std::filesystem;

// A 3-unknown Laplacian with an imposed pressure on unknown 0's side and unknown 2 isolated (row and
// column zero): the positive-definite attempt fails at 2, LDLt fails, a shifted LLt is accepted.
TEST(FlowFailures, SolverReportsTheFailedRowAndTheShift) {
  const std::vector<int32_t> row = {0, 1, 1}, col = {0, 0, 1};
  const std::vector<double> val = {2.0, -1.0, 1.0};  // unknowns 0 and 1; unknown 2 has no entry at all
  PressureSolver s;
  const SolverReport r = s.factorize(3, row, col, val);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.failed_row, 2);
  EXPECT_EQ(r.method, "shifted LLt");
  EXPECT_GT(r.relative_shift, 0.0);
  EXPECT_LE(r.relative_shift, 1e-2);
  // A well-posed system is accepted on the first attempt, with no shift.
  const std::vector<int32_t> row2 = {0, 1, 1}, col2 = {0, 0, 1};
  const std::vector<double> val2 = {2.0, -1.0, 2.0};
  PressureSolver t;
  const SolverReport q = t.factorize(2, row2, col2, val2);
  EXPECT_TRUE(q.ok);
  EXPECT_EQ(q.failed_row, -1);
  EXPECT_EQ(q.relative_shift, 0.0);
}

namespace {
nlohmann::json summary(const fs::path& d) {
  std::ifstream in(d / "summary.json");
  return nlohmann::json::parse(in);
}

// A coupled shear run whose networks, from the second build on, have throats closed by `close`.
void run_with_closed_throats(const std::string& name, bool pair) {
  const fs::path d = scratch_dir(name);
  fs::remove_all(d);
  const char* text =
      "[particles]\ncount = 300\nseed = 11\n[shear]\ninertial_number = 0.14\n"
      "[fluid]\nviscous_number = 0.2\ncoupling = true\nalpha = 100.0\nrebuild = \"edges\"\n"
      "[lubrication]\npairs = \"triangulation\"\nrebuild_displacement = 0.05\n"
      "[run]\nsteps = 2000\nobserve_interval = 20\nsnapshot_interval = 20\n[output]\nprogress = false\n";
  struct Hook {
    int builds = 0;
    ~Hook() { network_fault_hook = nullptr; }
  } hook;
  network_fault_hook = [&hook, pair](PoreNetwork& net) {
    if (++hook.builds < 2) return;
    // The first throat between two pores of unknown pressure: close pore a (and b, keeping a-b, for `pair`).
    std::size_t t0 = 0;
    while (t0 < net.conductance.size() &&
           (net.dirichlet[std::size_t(net.throat_a[t0])] >= 0 || net.dirichlet[std::size_t(net.throat_b[t0])] >= 0 ||
            net.throat_a[t0] == net.throat_b[t0]))
      ++t0;
    ASSERT_LT(t0, net.conductance.size());
    const int32_t a = net.throat_a[t0], b = net.throat_b[t0];
    for (std::size_t t = 0; t < net.conductance.size(); ++t) {
      const bool touches = net.throat_a[t] == a || net.throat_b[t] == a ||
                           (pair && (net.throat_a[t] == b || net.throat_b[t] == b));
      if (touches && !(pair && t == t0)) net.conductance[t] = 0;
    }
  };
  RunOptions opt;
  opt.out_dir = d.string();
  opt.threads = 1;
  opt.quiet = true;
  Simulation sim(load_scene_text(text, name + ".toml"), opt);
  const auto e = thrown<RunError>([&] { sim.run(); });
  ASSERT_TRUE(e) << "a singular pressure matrix went unnoticed";
  ASSERT_GE(hook.builds, 2);
  const std::string what = e->what();
  EXPECT_NE(what.find("shear step "), std::string::npos) << what;
  EXPECT_NE(what.find("do not balance the volume rates"), std::string::npos) << what;
  EXPECT_NE(what.find("shifted LLt"), std::string::npos) << what;
  EXPECT_NE(what.find("fluid.conductance_floor"), std::string::npos) << what;
  const auto j = summary(d);
  EXPECT_EQ(j.at("status"), "failed");
  EXPECT_NE(j.at("error").get<std::string>().find("do not balance"), std::string::npos);
  World back;
  ASSERT_NO_THROW(load_restart(d.string(), back));
  EXPECT_GT(back.step, 0) << "the run went past its first build before the closed throats";
  EXPECT_EQ(back.p.size(), 300u);
  fs::remove_all(d);
}
}  // namespace

TEST(FlowFailures, IsolatedPoreStopsTheRun) { run_with_closed_throats("flow_isolated", false); }

TEST(FlowFailures, PartWithoutImposedPressureStopsTheRun) { run_with_closed_throats("flow_component", true); }
