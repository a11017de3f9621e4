#include "ecs/thread_trial.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace densus {
namespace {
constexpr double kBlockSeconds = 0.1;  // a block of steps lasts about this long
constexpr int kRounds = 3;             // blocks per candidate; the median counts
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}
}  // namespace

ThreadTrial::ThreadTrial(int cores) {
  for (int t = 1; t < cores; t *= 2) candidates_.push_back(t);
  if (cores > 1) candidates_.push_back(cores);
  active_ = candidates_.size() > 1;
  chosen_ = cores;
  if (active_) block_t0_ = clock::now();
}

void ThreadTrial::set(int threads) {
  control_.reset();
  control_.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
}

void ThreadTrial::before_step() {
  if (!active_ || steps_in_block_ != 0) return;
  set(candidates_[current_]);
  block_t0_ = clock::now();
}

void ThreadTrial::after_step() {
  if (!active_ || ++steps_in_block_ < block_steps_) return;
  const double per_step = std::chrono::duration<double>(clock::now() - block_t0_).count() / double(block_steps_);
  steps_in_block_ = 0;
  if (!calibrated_) {  // the warm-up block (on the first candidate) sets the block length and is not counted
    block_steps_ = std::clamp(long(std::ceil(kBlockSeconds / std::max(per_step, 1e-9))), 10L, 20000L);
    calibrated_ = true;
    return;
  }
  blocks_[candidates_[current_]].push_back(per_step);
  if (++current_ < candidates_.size()) return;
  current_ = 0;
  if (++rounds_ < kRounds) return;
  for (const auto& [t, v] : blocks_) result_[t] = median(v);
  chosen_ = candidates_.front();
  for (const auto& [t, s] : result_)
    if (s < result_.at(chosen_)) chosen_ = t;
  set(chosen_);
  active_ = false;
}

std::string ThreadTrial::describe() const {
  std::string s = "threads: " + std::to_string(chosen_) + " (measured over the first steps:";
  char buf[64];
  for (const auto& [t, sec] : result_) {
    std::snprintf(buf, sizeof buf, " %.4g ms per step on %d", 1e3 * sec, t);
    s += buf;
  }
  return s + ")";
}

}  // namespace densus
