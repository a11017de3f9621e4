// The run's thread count when the user leaves it to the run (--threads 0 / run.threads = 0, the default):
// measured, not guessed. A second core does not always pay: at N = 1000 the dry step's loops are a few
// microseconds each, and on a small virtual machine a second thread can make the whole run slower. Results
// are the same bits on any thread count, so the first steps of the shear try each candidate count in turn
// (interleaved blocks of steps of about a tenth of a second each, three rounds) and the run goes on with the
// one whose median block was fastest. The trial's steps are steps of the run.
#pragma once
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <tbb/global_control.h>

namespace densus {

class ThreadTrial {
 public:
  // Candidates 1, 2, 4, ... up to `cores` (and `cores` itself); no trial for one core.
  explicit ThreadTrial(int cores);
  bool active() const { return active_; }
  // Before each step of the trial: sets the thread count of the next step.
  void before_step();
  // After each step: times the block; when the trial ends, keeps the fastest count set.
  void after_step();
  int chosen() const { return chosen_; }
  // Median wall seconds per step of each candidate (empty before the end of the trial).
  const std::map<int, double>& seconds_per_step() const { return result_; }
  // One line for the log: the choice and the measurements.
  std::string describe() const;

 private:
  using clock = std::chrono::steady_clock;
  void set(int threads);
  std::vector<int> candidates_;
  std::map<int, std::vector<double>> blocks_;  // seconds per step of each block
  std::map<int, double> result_;
  std::optional<tbb::global_control> control_;
  bool active_ = false;
  int chosen_ = 0;
  std::size_t current_ = 0;  // candidate of the running block
  int rounds_ = 0;           // completed rounds over all candidates
  long block_steps_ = 10, steps_in_block_ = 0;
  bool calibrated_ = false;  // block length fixed after the first (warm-up) block
  clock::time_point block_t0_;
};

}  // namespace densus
