#include "ecs/schedule.hpp"

#include "ecs/io/restart_state.hpp"
#include "ecs/world_fingerprint.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <set>

namespace densus {

const std::vector<std::string>& state_components() {
  static const std::vector<std::string> names = [] {  // the components of the restart table
    std::vector<std::string> n;
    for (const StateComponent& c : restart_state()) n.emplace_back(c.component);
    return n;
  }();
  return names;
}

bool known_component(std::string_view name) {
  const auto& names = component_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

Schedule Schedule::build(const Settings& s, std::span<const System* const> systems) {
  Schedule out;
  for (const System* sys : systems)
    for (const auto* list : {&sys->reads, &sys->writes})
      for (const Access& a : *list)
        if (!known_component(a.component))
          throw ScheduleError("system '" + std::string(sys->name) + "' declares '" + std::string(a.component) +
                              "', which is no component: not the name of a key of ecs/access.hpp (key::all)");
  std::set<std::string, std::less<>> known(state_components().begin(), state_components().end());
  for (const System* sys : systems) {
    if (!sys->enabled(s)) continue;
    for (const Access& a : sys->reads) {
      if (!a.applies(s) || known.count(a.component)) continue;
      throw ScheduleError("system '" + std::string(sys->name) + "' reads '" + std::string(a.component) +
                          "', which is neither state nor written by an enabled system before it");
    }
    for (const Access& a : sys->writes)
      if (a.applies(s)) known.emplace(a.component);
    out.systems_.push_back({sys, std::string(sys->name)});
  }
  return out;
}

const Cadence observe_steps{0, "observe (run.observe_interval)", [](const Settings& s) { return s.observe_interval; },
                            in_both};
const Cadence snapshot_steps{1, "snapshot (run.snapshot_interval)",
                             [](const Settings& s) { return s.snapshot_interval; }, in_shear};
const Cadence pairs_steps{2, "pairs (output.pairs_interval)", [](const Settings& s) { return s.pairs_interval; },
                          in_shear};

std::string Trigger::describe() const {
  std::string out = phases == in_both ? "" : phases == in_shear ? "shear" : "preparation";
  if (!on.empty()) {
    out += out.empty() ? "steps of " : ", steps of ";
    for (std::size_t k = 0; k < on.size(); ++k) out += (k ? " | " : "") + std::string(on[k]->name);
  }
  if (output) out += out.empty() ? "with a run file" : ", with a run file";
  return out.empty() ? "every step" : out;
}

namespace {
// The system run between two fingerprints of the world; a component it changed must be a declared write.
void run_checking_writes(const System& sys, World& w, Step& c) {
  const std::map<std::string, uint64_t> before = component_fingerprints(w);
  sys.run(w, c);
  for (const auto& [name, h] : component_fingerprints(w)) {
    const auto b = before.find(name);
    if (b != before.end() && b->second == h) continue;
    const bool declared = std::any_of(
        sys.writes.begin(), sys.writes.end(),
        [&, n = std::string_view(name)](const Access& a) { return a.component == n && a.applies(c.settings); });
    if (!declared)
      throw ScheduleError("system '" + std::string(sys.name) + "' changed '" + name + "' at step " +
                          std::to_string(w.step) + " without declaring it as a write");
  }
}
}  // namespace

void Schedule::run_once(World& w, Step& c) {
  using clock = std::chrono::steady_clock;
  // The pass's step and phase, and which cadences act on it: evaluated once, before any system runs.
  const int64_t n = w.step + 1;
  const uint8_t phase = w.phase == Phase::prepare ? in_prepare : in_shear;
  bool acts[cadence_count];
  for (const Cadence* k : {&observe_steps, &snapshot_steps, &pairs_steps}) {
    const int64_t every = k->interval(c.settings);
    acts[k->id] = (k->phases & phase) && every > 0 && n % every == 0;
  }
  for (auto& e : systems_) {
    const Trigger& t = e.system->when;
    if (!(t.phases & phase) || (t.output && !c.out)) continue;
    if (!t.on.empty()) {
      bool any = false;
      for (const Cadence* k : t.on) any = any || acts[k->id];
      if (!any) continue;
    }
    if (before_system) before_system(*e.system, w);
    const auto t0 = clock::now();
    if (check_writes)
      run_checking_writes(*e.system, w, c);
    else
      e.system->run(w, c);
    e.seconds += std::chrono::duration<double>(clock::now() - t0).count();
    ++e.calls;
  }
}

void Schedule::reset_timers() {
  for (auto& e : systems_) {
    e.seconds = 0;
    e.calls = 0;
  }
}

std::vector<std::string> Schedule::names() const {
  std::vector<std::string> out;
  for (const auto& e : systems_) out.push_back(e.name);
  return out;
}

std::map<std::string, double> Schedule::seconds() const {
  std::map<std::string, double> out;
  for (const auto& e : systems_) out[e.name] = e.seconds;
  return out;
}

std::map<std::string, long> Schedule::calls() const {
  std::map<std::string, long> out;
  for (const auto& e : systems_) out[e.name] = e.calls;
  return out;
}

std::string Schedule::table(double total) const {
  std::string out = "system               seconds      calls    us/call    share\n";
  double sum = 0;
  char line[160];
  for (const auto& e : systems_) {
    sum += e.seconds;
    std::snprintf(line, sizeof line, "%-18s %9.3f %10ld %10.2f %7.1f%%\n", e.name.c_str(), e.seconds, e.calls,
                  e.calls ? 1e6 * e.seconds / double(e.calls) : 0.0, total > 0 ? 100 * e.seconds / total : 0.0);
    out += line;
  }
  std::snprintf(line, sizeof line, "%-18s %9.3f %10s %10s %7.1f%%\n", "other", total - sum, "", "",
                total > 0 ? 100 * (total - sum) / total : 0.0);
  out += line;
  return out;
}

std::string Schedule::describe(const Settings& s) const {
  std::string out = "schedule (system [when it acts]: reads -> writes):\n";
  auto list = [&](const std::vector<Access>& v) {
    std::string l;
    for (const Access& a : v)
      if (a.applies(s)) l += (l.empty() ? "" : " ") + std::string(a.component);
    return l.empty() ? std::string("-") : l;
  };
  for (const auto& e : systems_)
    out += "  " + e.name + " [" + e.system->when.describe() + "]: " + list(e.system->reads) + " -> " +
           list(e.system->writes) + "\n";
  return out;
}

}  // namespace densus
