// Every system writes only what it declares: the reference scenes (dry, lubricated, coupled with a lagged
// network, Lees-Edwards) run with Schedule::check_writes, which fingerprints every component of the World
// around each system (ecs/world_fingerprint.hpp) and fails naming the system and the component it changed
// undeclared. The runs are short but pass through rebuilds, reorders, observations, snapshots and /pairs
// frames; and a system that writes what it did not declare is caught.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "ecs/io/scene.hpp"
#include "ecs/schedule.hpp"
#include "ecs/simulation.hpp"
#include "ecs/world_fingerprint.hpp"
#include "run_helpers.hpp"

using namespace densus;

namespace {
struct CheckWrites {
  CheckWrites() { Schedule::check_writes = true; }
  ~CheckWrites() { Schedule::check_writes = false; }
};

RunRecord run_checked(const std::string& scene, std::initializer_list<const char*> sets, const std::string& name) {
  Scene s = load_scene_file(std::string(DENSUS_SOURCE_DIR) + "/scenes/" + scene);
  for (const char* kv :
       {"particles.count=150", "run.strain=0.05", "run.average_from_strain=0.01", "run.target_mu_rel_err=0",
        "run.observe_interval=20", "run.snapshot_interval=50", "neighbours.skin=0.05"})
    s.set(kv);
  for (const char* kv : sets) s.set(kv);
  const CheckWrites on;
  RunRecord rec;
  try {
    const World w =
        test::run(s, (std::filesystem::temp_directory_path() / ("densus_writes_" + name)).string(), 2, "", &rec);
    EXPECT_GE(w.neighbour_builds, 3) << scene;  // the checked steps include rebuilds (and their reorders)
    EXPECT_GE(w.step, 100) << scene;
  } catch (const ScheduleError& e) {
    ADD_FAILURE() << scene << ": " << e.what();
  }
  return rec;
}
}  // namespace

TEST(DeclaredWrites, DryScene) { run_checked("shear_dry.toml", {"output.pairs_interval=50"}, "dry"); }
TEST(DeclaredWrites, LubricatedScene) { run_checked("shear_lub.toml", {"output.pairs_interval=50"}, "lub"); }
TEST(DeclaredWrites, CoupledSceneWithALaggedNetwork) {
  const RunRecord rec =
      run_checked("shear_pfv.toml", {"fluid.rebuild_lag=10", "lubrication.rebuild_displacement=0.02"}, "pfv");
  EXPECT_GE(rec.flow.builds, 3);  // the first network and lagged ones started and adopted
}
TEST(DeclaredWrites, LeesEdwards) { run_checked("shear_lub.toml", {"shear.boundary=\"lees_edwards\""}, "le"); }

// The fingerprints cover every key of ecs/access.hpp but the run file's groups (no World member), and no other
// name: a new component gets its key and its fingerprint, or this fails.
TEST(DeclaredWrites, EveryKeyIsFingerprinted) {
  std::set<std::string> keys, prints;
  for (std::string_view n : component_names())
    if (!n.starts_with("run.h5:")) keys.emplace(n);
  for (const auto& [n, h] : component_fingerprints(World{})) prints.insert(n);
  EXPECT_EQ(keys, prints);
}

TEST(DeclaredWrites, AnUndeclaredWriteIsCaught) {
  const Scene s = load_scene_text("[particles]\ncount = 10\n", "s.toml");
  const Settings set = derive_settings(s);
  World w;
  w.p.resize(10);
  Workspace work;
  RunRecord rec;
  Step c{set, work, rec};
  // A key finer than its data: "box" and "box.lees_edwards" are the same Box, so a view that may write the box
  // reaches L_y too; the fingerprints tell the two apart.
  using Sneaky = View<Reads<>, Writes<key::box>>;
  const System sneaky = make_system<Sneaky>("sneaky", always, [](Sneaky v, Step&) { v.get<key::box>().Ly += 1; });
  const System* one[] = {&sneaky};
  Schedule sched = Schedule::build(set, one);
  const CheckWrites on;
  try {
    sched.run_once(w, c);
    FAIL() << "an undeclared write was not caught";
  } catch (const ScheduleError& e) {
    EXPECT_NE(std::string(e.what()).find("'sneaky' changed 'box.lees_edwards'"), std::string::npos) << e.what();
  }
}
