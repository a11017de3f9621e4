// Helpers of the tests that run whole simulations and compare them bit for bit (test_determinism,
// test_particle_order): a run to its end, a bitwise vector comparison, and small parallel grains.
#pragma once
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "ecs/io/scene.hpp"
#include "ecs/simulation.hpp"
#include "kernels/grain.hpp"

namespace densus::test {

// `record`: the run's counts and clocks (builds, fallbacks), when the test wants them.
inline World run(const Scene& s, const std::string& dir, int threads, const std::string& restart = "",
                 RunRecord* record = nullptr) {
  std::filesystem::remove_all(dir);
  RunOptions opt;
  opt.out_dir = dir;
  opt.threads = threads;
  opt.quiet = true;
  opt.restart = restart;
  Simulation sim(s, opt);
  sim.run();
  if (record) *record = sim.record();
  return sim.world();
}

template <class T>
inline bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Chunks small enough that every parallel kernel of a run of `w` splits into at least four.
struct SmallGrains {
  std::size_t pair = pair_grain, particle = particle_grain, reduce = reduce_grain;
  SmallGrains() {
    pair_grain = 64;
    particle_grain = 32;
    reduce_grain = 64;
  }
  ~SmallGrains() {
    pair_grain = pair;
    particle_grain = particle;
    reduce_grain = reduce;
  }
  static void expect_four_chunks(const World& w) {
    EXPECT_GE(w.p.size() / particle_grain, 4u);
    EXPECT_GE(w.pairs.size() / pair_grain, 4u);
  }
};

}  // namespace densus::test
