// Progress lines on stderr: refreshed in place on a terminal (every second), plain lines otherwise
// (every 10 s); silent with --quiet or output.progress = false.
#pragma once
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include "ecs/settings.hpp"
#include "ecs/world.hpp"

namespace densus {

class Progress {
 public:
  Progress(const Settings& s, bool quiet);
  void say(const std::string& line) const;  // a message (unless quiet)
  void expect_prepare_steps(int64_t n) { prepare_expected_ = n; }  // the estimate the ticks quote (0: none)
  void prepare_tick(const World& w);        // confinement: step (of about the expected), T_y, H
  void prepare_done(const World& w);
  void shear_start(const World& w);
  void shear_tick(const World& w);  // strain, step, particle-steps/s, ETA
  void shear_done();

 private:
  using clock = std::chrono::steady_clock;
  double fraction(const World& w) const;  // of the shear phase done
  const Settings& set_;
  bool quiet_, tty_;
  clock::time_point last_, t0_;
  int64_t step0_ = 0;
  double frac0_ = 0;
  int64_t prepare_expected_ = 0;
};

// A long part of a run with no steps of its own (the set-up of a large packing: 10^7 spheres take minutes):
// what it is doing and for how long, from a thread of its own, every second in place on a terminal and every
// 10 s as a line otherwise; at the end, how long it took when that was more than a second. Silent when quiet.
class Ticker {
 public:
  Ticker(std::string what, bool quiet);
  ~Ticker();
  void stage(const std::string& part);  // the part it is in now ("placing 10000000 spheres ...")

 private:
  using clock = std::chrono::steady_clock;
  void loop();
  std::string what_, part_;
  bool quiet_, tty_, stop_ = false, said_ = false;
  clock::time_point t0_;
  std::mutex m_;
  std::condition_variable cv_;
  std::thread thread_;
};

}  // namespace densus
