// The schedule: the ordered systems a scene enables, each timed (the end-of-run breakdown table).
#pragma once
#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace densus {

class Schedule {
 public:
  struct System {
    std::string name;
    std::function<void()> run;
    double seconds = 0;
    long calls = 0;
  };
  void clear() { systems_.clear(); }
  void add(std::string name, std::function<void()> run) { systems_.push_back({std::move(name), std::move(run)}); }
  void run_once();
  void reset_timers();
  const std::vector<System>& systems() const { return systems_; }
  std::vector<std::string> names() const;
  // LAMMPS-style breakdown: system, seconds, share of total.
  std::string table(double total_seconds) const;

 private:
  std::vector<System> systems_;
};

}  // namespace densus
