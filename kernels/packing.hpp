// Seeded, reproducible random loose packing of polydisperse spheres (random sequential addition,
// largest first) in the box [0, Lx) x [y0, y1] x [0, Lz), periodic in x and z.
#pragma once
#include <functional>
#include <cstdint>
#include <vector>

#include "ecs/components/box.hpp"

namespace densus {

// Counter-free, portable generator: SplitMix64 (Steele, Lea & Flood 2014). The standard library's
// distributions are implementation-defined, so we draw uniforms ourselves.
struct SplitMix64 {
  uint64_t s;
  explicit SplitMix64(uint64_t seed) : s(seed) {}
  uint64_t next() {
    uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }
};

std::vector<double> random_radii(uint64_t seed, std::size_t n, double rmin, double rmax);

// Places the spheres without overlap; throws std::runtime_error if the box is too full. `poll` (may be empty)
// is called after every 4096 spheres placed: a caller stops a long placement by throwing from it.
std::vector<Vec3> random_loose_packing(uint64_t seed, const std::vector<double>& radii, const Box& box, double y0,
                                       double y1, const std::function<void()>& poll = {});

}  // namespace densus
