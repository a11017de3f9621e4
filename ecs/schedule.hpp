// The schedule: the systems a scene enables, in pipeline order, each declaring the components it reads
// and writes. Building it checks that every read is state (kept between steps, saved in /restart) or
// written by an earlier system; running it times every system (the end-of-run breakdown table).
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "ecs/settings.hpp"
#include "ecs/run_record.hpp"
#include "ecs/workspace.hpp"
#include "ecs/access.hpp"
#include "ecs/world.hpp"

namespace densus {

class RunFile;

// What a system runs with besides its view of the world: the settings, the systems' scratch
// (ecs/workspace.hpp), the run's record (counts and clocks) and the run file (null outside a run).
struct Step {
  const Settings& settings;
  Workspace& work;
  RunRecord& record;  // what the run counts and times (ecs/run_record.hpp)
  RunFile* out = nullptr;
};

// A component a system reads or writes ("particles.pos", "pairs.f_contact", ...), optionally only
// when `when(settings)` holds (a term the scene may disable).
struct Access {
  std::string_view component;
  bool (*when)(const Settings&) = nullptr;
  Access(const char* c, bool (*w)(const Settings&) = nullptr) : component(c), when(w) {}
  Access(std::string_view c, bool (*w)(const Settings&) = nullptr) : component(c), when(w) {}
  bool applies(const Settings& s) const { return !when || when(s); }
};

// When a system acts (System::when), evaluated by the schedule once per step before the step's first system,
// so that no system tests an interval or the phase to know whether to run. The step number n is that of the
// step the pass completes: world.step + 1 at the start of the pass (integrate advances world.step), the same
// for the systems before and after integrate.
enum PhaseMask : uint8_t { in_prepare = 1, in_shear = 2, in_both = 3 };
// A run's cadence: the steps n with n % interval(settings) == 0, in the given phases (interval <= 0: never).
struct Cadence {
  int id;                 // index into the pass's evaluated cadences (observe, snapshot, pairs)
  std::string_view name;  // as `densus check` prints it, with the scene key: "observe (run.observe_interval)"
  int64_t (*interval)(const Settings&);
  uint8_t phases;
};
extern const Cadence observe_steps;   // run.observe_interval, both phases: observables, guard checks
extern const Cadence snapshot_steps;  // run.snapshot_interval, shear: frames and the restart state
extern const Cadence pairs_steps;     // output.pairs_interval, shear: /pairs frames
inline constexpr int cadence_count = 3;
struct Trigger {
  uint8_t phases = in_both;
  // Empty: every step of those phases. Else the steps where any of these acts ("on the steps another system
  // acts": the film power is wanted where /pairs, the observables or a guard check read it).
  std::vector<const Cadence*> on = {};
  bool output = false;  // only in a run with a run file (Step::out)
  std::string describe() const;
};

// A system: one file in ecs/systems/, registered by one line in ecs/systems/registry.cpp, made by make_system
// from its view type (ecs/access.hpp): the body reaches the world only through that view, and the declared
// reads and writes the schedule checks are read off the same type, so the two cannot differ.
class System;
template <class V>
System make_system(std::string_view name, bool (*enabled)(const Settings&), void (*body)(V, Step&), Trigger when = {});

class System {
 public:
  std::string_view name;
  std::vector<Access> reads, writes;
  bool (*enabled)(const Settings&) = nullptr;
  Trigger when;  // every step of both phases unless it says otherwise
  void run(World& w, Step& s) const { invoke_(body_, w, s); }

 private:
  using Body = void (*)();
  System() = default;
  void (*invoke_)(Body, World&, Step&) = nullptr;
  Body body_ = nullptr;
  template <class V>
  friend System make_system(std::string_view, bool (*)(const Settings&), void (*)(V, Step&), Trigger);
};

// The system `name` whose body runs on a View V (ecs/access.hpp) when `enabled` and its trigger hold.
template <class V>
System make_system(std::string_view name, bool (*enabled)(const Settings&), void (*body)(V, Step&), Trigger when) {
  System s;
  s.name = name;
  s.reads = V::template reads<Access>();
  s.writes = V::template writes<Access>();
  s.enabled = enabled;
  s.when = std::move(when);
  // the body's type is restored before the call (a round trip through another function pointer type)
  s.body_ = reinterpret_cast<System::Body>(body);
  s.invoke_ = [](System::Body b, World& w, Step& st) { reinterpret_cast<void (*)(V, Step&)>(b)(V(w), st); };
  return s;
}

// Every system, in pipeline order (ecs/systems/registry.cpp).
std::span<const System* const> registered_systems();
// Whether a name is a component: the name of a key of ecs/access.hpp (key::all). Schedule::build refuses a
// declaration of anything else.
bool known_component(std::string_view name);
// Components that hold state from one step to the next (the restart table, ecs/io/restart_state.hpp): a read of
// them needs no earlier writer.
const std::vector<std::string>& state_components();

struct ScheduleError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Schedule {
 public:
  struct Entry {
    const System* system;
    std::string name;
    double seconds = 0;
    long calls = 0;
  };
  Schedule() = default;
  // The enabled systems in the given order; a ScheduleError names the system and the component when a
  // read is neither state nor written before it.
  static Schedule build(const Settings& s, std::span<const System* const> systems = registered_systems());
  void run_once(World& w, Step& s);
  void reset_timers();
  const std::vector<Entry>& systems() const { return systems_; }
  std::vector<std::string> names() const;
  std::map<std::string, double> seconds() const;
  std::map<std::string, long> calls() const;
  // LAMMPS-style breakdown: system, seconds, calls, us/call, share of total.
  std::string table(double total_seconds) const;
  // `densus check`: system, when it acts, reads, writes (the accesses that apply to these settings).
  std::string describe(const Settings& s) const;
  // Tests: fingerprint the world's components around every system (ecs/world_fingerprint.hpp) and throw a
  // ScheduleError naming the system and the component when it changed one it did not declare as a write.
  static inline bool check_writes = false;
  // Tests: called with the world before every system runs (fault injection: a test corrupts one value the way a
  // sign or lever error in a kernel would and asserts that the production guards stop the run). Empty in every
  // run of the densus binary.
  static inline std::function<void(const System&, World&)> before_system;

 private:
  std::vector<Entry> systems_;
};

}  // namespace densus
