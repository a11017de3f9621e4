// The restart table (ecs/io/restart_state.hpp) against the restart files runs write: every name in
// restart.h5:/restart (datasets and attributes) belongs to a state component of the table that applies to the
// run, and every such component's names are there (a lagged network build in flight at the save included).
// Dry, lubricated (triangulation), coupled with a lagged network, and Lees-Edwards runs.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <set>
#include <string>

#include "ecs/io/restart_state.hpp"
#include "ecs/io/scene.hpp"
#include "ecs/schedule.hpp"
#include "ecs/simulation.hpp"
#include "tests/scratch.hpp"

using namespace densus;

namespace {

const char* scene_text =
    "[particles]\ncount = 200\nseed = 5\n[shear]\ninertial_number = 0.05\n"
    "[run]\nsteps = 300\nobserve_interval = 100\nsnapshot_interval = 300\n[output]\nprogress = false\n";

herr_t collect(hid_t, const char* name, const H5L_info_t*, void* out) {
  static_cast<std::set<std::string>*>(out)->insert(name);
  return 0;
}
herr_t collect_attr(hid_t, const char* name, const H5A_info_t*, void* out) {
  static_cast<std::set<std::string>*>(out)->insert(name);
  return 0;
}

std::set<std::string> saved_names(const std::string& file) {
  std::set<std::string> names;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << file;
  if (f < 0) return names;
  const hid_t g = H5Gopen2(f, "/restart", H5P_DEFAULT);
  EXPECT_GE(g, 0) << file << ": no /restart";
  if (g >= 0) {
    H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &names);
    H5Aiterate2(g, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_attr, &names);
    H5Gclose(g);
  }
  H5Fclose(f);
  return names;
}

// Runs the scene and checks its restart file against the table; `in_flight`: a lagged build must be saved.
void expect_table_matches(const std::string& name, std::initializer_list<const char*> sets, bool in_flight = false,
                          const char* text = scene_text) {
  Scene scene = load_scene_text(text, name + ".toml");
  for (const char* s : sets) scene.set(s);
  RunOptions opt;
  opt.out_dir = scratch_dir("state_" + name);
  std::filesystem::remove_all(opt.out_dir);
  opt.threads = 1;
  opt.quiet = true;
  Simulation sim(scene, opt);
  sim.run();
  const Settings& s = sim.settings();
  const std::set<std::string> saved = saved_names(opt.out_dir + "/restart.h5");
  ASSERT_FALSE(saved.empty());
  std::set<std::string> declared;
  for (const StateComponent& c : restart_state()) {
    if (!c.applies(s)) continue;
    for (std::string_view n : c.saved) {
      declared.emplace(n);
      if (!c.in_flight || in_flight)
        EXPECT_TRUE(saved.count(std::string(n))) << name << ": state " << c.component << " is not saved as " << n;
    }
  }
  for (const std::string& n : saved)
    EXPECT_TRUE(declared.count(n)) << name << ": /restart/" << n << " is saved but no state component declares it";
}

}  // namespace

TEST(RestartState, TableMatchesTheDryRestartFile) { expect_table_matches("dry", {}); }

TEST(RestartState, TableMatchesTheLubricatedRestartFile) {
  expect_table_matches("lub", {"fluid.viscous_number=0.2", "lubrication.pairs=triangulation"});
}

TEST(RestartState, TableMatchesTheCoupledRestartFileWithABuildInFlight) {
  // the lagged-network scene of test_pfv_coupling.cpp, whose save at step 280 falls while a build is under way
  const char* text =
      "[particles]\ncount = 300\nseed = 11\n[shear]\ninertial_number = 0.14\n"
      "[fluid]\nviscous_number = 0.2\ncoupling = true\nalpha = 100.0\nrebuild = \"edges\"\nrebuild_lag = 60\n"
      "[lubrication]\npairs = \"triangulation\"\nrebuild_displacement = 0.1\n"
      "[run]\nsteps = 280\nobserve_interval = 100\nsnapshot_interval = 300\n[output]\nprogress = false\n";
  expect_table_matches("pfv", {}, true, text);
}

TEST(RestartState, TableMatchesTheLeesEdwardsRestartFile) {
  expect_table_matches("le", {"shear.boundary=\"lees_edwards\"", "shear.inertial_number=0.1",
                              "fluid.viscous_number=0.1"});
}

TEST(RestartState, EveryStateComponentIsOnceInTheTable) {
  std::set<std::string> seen;
  for (const StateComponent& c : restart_state()) EXPECT_TRUE(seen.emplace(c.component).second) << c.component;
  EXPECT_EQ(state_components().size(), restart_state().size());
  EXPECT_TRUE(seen.count("pairs.spring"));  // a restart field of the pair table
}
