#include "ecs/schedule.hpp"

#include <cstdio>

namespace densus {

void Schedule::run_once() {
  using clock = std::chrono::steady_clock;
  for (auto& s : systems_) {
    const auto t0 = clock::now();
    s.run();
    s.seconds += std::chrono::duration<double>(clock::now() - t0).count();
    ++s.calls;
  }
}

void Schedule::reset_timers() {
  for (auto& s : systems_) {
    s.seconds = 0;
    s.calls = 0;
  }
}

std::vector<std::string> Schedule::names() const {
  std::vector<std::string> out;
  for (const auto& s : systems_) out.push_back(s.name);
  return out;
}

std::string Schedule::table(double total) const {
  std::string out = "system               seconds    share\n";
  double sum = 0;
  char line[128];
  for (const auto& s : systems_) {
    sum += s.seconds;
    std::snprintf(line, sizeof line, "%-18s %9.3f %7.1f%%\n", s.name.c_str(), s.seconds,
                  total > 0 ? 100 * s.seconds / total : 0.0);
    out += line;
  }
  std::snprintf(line, sizeof line, "%-18s %9.3f %7.1f%%\n", "other", total - sum,
                total > 0 ? 100 * (total - sum) / total : 0.0);
  out += line;
  return out;
}

}  // namespace densus
