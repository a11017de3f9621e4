// The schedule: the scene decides which systems run, in the registry's order, and a system that reads
// what nobody wrote before it is refused at start-up with the system and the component named.
#include <gtest/gtest.h>

#include <algorithm>

#include "ecs/io/scene.hpp"
#include "ecs/schedule.hpp"
#include "ecs/settings.hpp"

using namespace densus;

namespace {
Settings settings_of(const char* text) { return derive_settings(load_scene_text(text, "s.toml")); }
namespace P = key::particles;
using Writer = View<Reads<P::pos>, Writes<P::f_fluid>>;
using Reader = View<Reads<P::f_fluid>, Writes<P::force>>;
using ClockRead = View<Reads<key::clock>, Writes<>>;
using ClockWrite = View<Reads<>, Writes<key::clock>>;
bool never(const Settings&) { return false; }
}  // namespace

TEST(Schedule, SceneChoosesTheSystemsInPipelineOrder) {
  const Settings dry = settings_of("[particles]\ncount = 10\n");
  EXPECT_EQ(Schedule::build(dry).names(), (std::vector<std::string>{"neighbours", "contact", "gather", "plates",
                                                                    "integrate", "guards", "observe", "snapshot"}));
  const Settings lub =
      settings_of("[particles]\ncount = 10\n[fluid]\nviscosity = 1.0\n[output]\npairs_interval = 10\n");
  EXPECT_EQ(Schedule::build(lub).names(),
            (std::vector<std::string>{"neighbours", "contact", "lubrication", "lub_power", "gather", "pair_rows",
                                      "plates", "integrate", "guards", "observe", "pair_export", "snapshot"}));
  // The energy books are a diagnostic the scene asks for (output.energy_budget).
  const Settings books = settings_of(
      "[particles]\ncount = 10\n[fluid]\nviscosity = 1.0\n[output]\npairs_interval = 10\nenergy_budget = true\n");
  EXPECT_EQ(
      Schedule::build(books).names(),
      (std::vector<std::string>{"neighbours", "contact", "lubrication", "lub_power", "gather", "pair_rows", "plates",
                                "energy_pre", "integrate", "energy", "guards", "observe", "pair_export", "snapshot"}));
  // check prints what each system touches; the gather reads lubrication forces only when they exist
  const std::string d = Schedule::build(dry).describe(dry), l = Schedule::build(lub).describe(lub);
  EXPECT_NE(d.find("gather [every step]: pairs.list"), std::string::npos) << d;
  // and when it acts (System::when): the cadences with their scene keys
  EXPECT_NE(l.find("pair_rows [shear, steps of pairs (output.pairs_interval), with a run file]"), std::string::npos)
      << l;
  EXPECT_NE(l.find("lub_power [shear, steps of pairs (output.pairs_interval) | observe (run.observe_interval) | "
                   "snapshot (run.snapshot_interval)]"),
            std::string::npos)
      << l;
  EXPECT_EQ(d.find("pairs.f_lub_normal"), std::string::npos) << d;
  EXPECT_NE(l.find("pairs.f_lub_normal"), std::string::npos) << l;
}

TEST(Schedule, ReadOfAnUnwrittenComponentIsRefused) {
  const Settings s = settings_of("[particles]\ncount = 10\n");
  const System writer = make_system<Writer>("writer", always, [](Writer, Step&) {});
  const System reader = make_system<Reader>("reader", always, [](Reader, Step&) {});
  const System* good[] = {&writer, &reader};
  EXPECT_EQ(Schedule::build(s, good).names().size(), 2u);
  const System* bad[] = {&reader, &writer};  // reads before anyone writes it
  try {
    Schedule::build(s, bad);
    FAIL() << "an unwritten read was accepted";
  } catch (const ScheduleError& e) {
    EXPECT_NE(std::string(e.what()).find("system 'reader' reads 'particles.f_fluid'"), std::string::npos) << e.what();
  }
  // A disabled writer does not count: its output is missing.
  const System off = make_system<Writer>("writer", never, [](Writer, Step&) {});
  const System* missing[] = {&off, &reader};
  EXPECT_THROW(Schedule::build(s, missing), ScheduleError);
}

// A declared name must be a component: a field of the particle or pair table, restart state or one of the
// step's components. The names come from the keys of ecs/access.hpp (a misspelt key does not compile); the
// keys' names are checked here against the component tables, in every registered system, enabled or not.
TEST(Schedule, EveryDeclaredNameIsAComponent) {
  EXPECT_FALSE(known_component("particles.position"));
  EXPECT_FALSE(known_component("fluid.pressures"));
  for (const std::string& c : state_components()) EXPECT_TRUE(known_component(c)) << c << ": restart state with no key";
  for (const System* sys : registered_systems())
    for (const auto* list : {&sys->reads, &sys->writes})
      for (const Access& a : *list) EXPECT_TRUE(known_component(a.component)) << sys->name << ": " << a.component;
  // The reorder's writes come from the particle table: every field is declared by neighbours.
  const System* nb = nullptr;
  for (const System* sys : registered_systems())
    if (sys->name == "neighbours") nb = sys;
  ASSERT_NE(nb, nullptr);
  for (const ParticleFieldInfo& f : particle_fields()) {
    const std::string name = std::string("particles.") + f.name;
    EXPECT_TRUE(std::any_of(nb->writes.begin(), nb->writes.end(), [&](const Access& a) { return a.component == name; }))
        << name;
  }
}

// A view converts to a view of fewer components (what a helper declares), and the declarations the schedule
// reads are the view's: a group declares its members, If<> carries its condition.
TEST(Schedule, ViewsDeclareWhatTheyReach) {
  World w;
  w.p.resize(3);
  using Big = View<Reads<key::box, If<lubricated, key::pairs::f_lub_normal>>, Writes<key::particle_table>>;
  using Small = View<Reads<P::id>, Writes<P::vel>>;
  const Big big(w);
  const Small small = big;  // every read of Small readable in Big, every write writable
  small.get<P::vel>()[1].x = 2;
  EXPECT_EQ(w.p.vel[1].x, 2);
  static_assert(std::is_const_v<std::remove_reference_t<decltype(small.get<P::id>())>>, "a read is const");
  static_assert(!std::is_const_v<std::remove_reference_t<decltype(small.get<P::vel>())>>, "a write is not");
  static_assert(std::is_const_v<std::remove_reference_t<decltype(big.get<key::box>())>>, "a read is const");
  const std::vector<Access> writes = Big::writes<Access>();
  ASSERT_EQ(writes.size(), particle_fields().size());
  for (std::size_t k = 0; k < writes.size(); ++k)
    EXPECT_EQ(writes[k].component, std::string("particles.") + particle_fields()[k].name);
  const std::vector<Access> reads = Big::reads<Access>();
  ASSERT_EQ(reads.size(), 2u);
  EXPECT_EQ(reads[1].component, "pairs.f_lub_normal");
  Settings s;
  s.lubrication = false;
  EXPECT_TRUE(reads[0].applies(s));
  EXPECT_FALSE(reads[1].applies(s));
}

TEST(Schedule, RunTimesEverySystem) {
  const Settings s = settings_of("[particles]\ncount = 10\n");
  static int runs = 0;
  using V = View<Reads<P::pos>, Writes<>>;
  const System counter = make_system<V>("counter", always, [](V, Step&) { ++runs; });
  const System* one[] = {&counter};
  Schedule sched = Schedule::build(s, one);
  World w;
  Workspace work;
  RunRecord record;
  Step c{s, work, record};
  for (int k = 0; k < 5; ++k) sched.run_once(w, c);
  EXPECT_EQ(runs, 5);
  EXPECT_EQ(sched.systems()[0].calls, 5);
  EXPECT_GE(sched.systems()[0].seconds, 0.0);
  EXPECT_NE(sched.table(1.0).find("counter"), std::string::npos);
}

// The schedule evaluates each system's trigger once per pass, for the step the pass completes (world.step + 1
// at its start): a cadence acts on the multiples of its interval, in its phases; a phase mask keeps a system
// out of the other phase; `output` needs a run file.
TEST(Schedule, TriggersActOnTheirStepsAndPhases) {
  const Settings s = settings_of("[particles]\ncount = 10\n[run]\nobserve_interval = 3\nsnapshot_interval = 4\n");
  static std::vector<int64_t> every, observed, guarded, shear_only, written;
  for (auto* v : {&every, &observed, &guarded, &shear_only, &written}) v->clear();
  // the step a system sees: +1 before the integrator's advance (here: a system that advances the step)
  const System a = make_system<ClockRead>("every", always,
                                          [](ClockRead v, Step&) { every.push_back(v.get<key::clock>().step + 1); });
  const System b = make_system<ClockRead>("observed", always,
                                          [](ClockRead v, Step&) { observed.push_back(v.get<key::clock>().step + 1); },
                                          {in_both, {&observe_steps}});
  const System adv =
      make_system<ClockWrite>("advance", always, [](ClockWrite v, Step&) { ++v.get<key::clock>().step; });
  const System d =
      make_system<ClockRead>("guarded", always, [](ClockRead v, Step&) { guarded.push_back(v.get<key::clock>().step); },
                             {in_both, {&observe_steps, &snapshot_steps}});
  const System e = make_system<ClockRead>(
      "shear_only", always, [](ClockRead v, Step&) { shear_only.push_back(v.get<key::clock>().step); }, {in_shear});
  const System f = make_system<ClockRead>(
      "written", always, [](ClockRead v, Step&) { written.push_back(v.get<key::clock>().step); }, {in_shear, {}, true});
  const System* all[] = {&a, &b, &adv, &d, &e, &f};
  Schedule sched = Schedule::build(s, all);
  World w;
  Workspace work;
  RunRecord record;
  Step c{s, work, record};
  for (int k = 0; k < 6; ++k) sched.run_once(w, c);  // preparation, steps 1-6
  w.phase = Phase::shear;
  w.step = 0;
  for (int k = 0; k < 8; ++k) sched.run_once(w, c);  // shear, steps 1-8 (no run file)
  EXPECT_EQ(every.size(), 14u);
  EXPECT_EQ(observed, (std::vector<int64_t>{3, 6, 3, 6}));
  // observe steps in both phases, snapshot steps (4, 8) in the shear only
  EXPECT_EQ(guarded, (std::vector<int64_t>{3, 6, 3, 4, 6, 8}));
  EXPECT_EQ(shear_only, (std::vector<int64_t>{1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_TRUE(written.empty());
  EXPECT_EQ(sched.systems()[1].calls, 4);  // a system that did not act is not counted
}
