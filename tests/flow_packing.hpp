// Random sphere packings between two plates in the bi-periodic box for the flow tests and benchmarks,
// without the run loop: uniform random centres, radii scaled to the target solid fraction, then Jacobi
// overlap removal (each overlapping pair pushed apart by half its overlap) until the largest overlap is
// below `tol` radii or the iteration cap is hit (remaining small overlaps are allowed by the flow code).
#pragma once
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "ecs/world.hpp"

namespace densus::testing {

struct Packing {
  Box box;
  std::vector<Vec3> pos;
  std::vector<double> radius;
  double y_bottom = 0, y_top = 1;
  double solid_volume() const {
    double v = 0;
    for (double r : radius) v += 4.0 / 3.0 * M_PI * r * r * r;
    return v;
  }
  double volume() const { return box.Lx * box.Lz * (y_top - y_bottom); }
};

inline Packing random_packing(int n, double phi, unsigned seed, double spread = 0.2, int iterations = 2000,
                              double tol = 1e-3) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Packing p;
  double vs = 0;
  for (int k = 0; k < n; ++k) {
    p.radius.push_back(1 + spread * (2 * u(rng) - 1));
    vs += 4.0 / 3.0 * M_PI * std::pow(p.radius.back(), 3);
  }
  const double L = std::cbrt(vs / phi);
  p.box.Lx = p.box.Lz = L;
  p.y_bottom = 0;
  p.y_top = L;
  for (int k = 0; k < n; ++k) {
    const double r = p.radius[std::size_t(k)];
    p.pos.push_back({L * u(rng), r + (L - 2 * r) * u(rng), L * u(rng)});
  }
  const double rmax = 1 + spread, cell = 2 * rmax;
  int nc = std::max(1, int(L / cell));
  if (nc < 3) nc = 1;  // fewer than 3 cells per side: one cell, all pairs (no double counting)
  const int reach = nc >= 3 ? 1 : 0;
  const double h = L / nc;
  std::vector<Vec3> push_by(static_cast<std::size_t>(n));
  std::vector<std::vector<int>> grid(std::size_t(nc * nc * nc));
  auto idx = [&](double v) { return std::clamp(int(v / h), 0, nc - 1); };
  for (int it = 0; it < iterations; ++it) {
    for (auto& g : grid) g.clear();
    for (int k = 0; k < n; ++k) {
      const Vec3 q = p.box.wrap(p.pos[std::size_t(k)]);
      p.pos[std::size_t(k)] = q;
      grid[std::size_t((idx(q.x) * nc + idx(q.y)) * nc + idx(q.z))].push_back(k);
    }
    std::fill(push_by.begin(), push_by.end(), Vec3{});
    double worst = 0;
    for (int k = 0; k < n; ++k) {
      const Vec3 q = p.pos[std::size_t(k)];
      const int cx = idx(q.x), cy = idx(q.y), cz = idx(q.z);
      for (int dx = -reach; dx <= reach; ++dx)
        for (int dy = -reach; dy <= reach; ++dy)
          for (int dz = -reach; dz <= reach; ++dz) {
            const int gy = cy + dy;
            if (gy < 0 || gy >= nc) continue;
            const int gx = ((cx + dx) % nc + nc) % nc, gz = ((cz + dz) % nc + nc) % nc;
            for (int j : grid[std::size_t((gx * nc + gy) * nc + gz)]) {
              if (j <= k) continue;
              const Vec3 d = p.box.min_image(p.pos[std::size_t(j)] - q);
              const double dist = norm(d), ov = p.radius[std::size_t(k)] + p.radius[std::size_t(j)] - dist;
              if (ov <= 0 || dist == 0) continue;
              worst = std::max(worst, ov);
              const Vec3 push = d * (0.5 * ov / dist);
              push_by[std::size_t(k)] -= push;
              push_by[std::size_t(j)] += push;
            }
          }
    }
    for (int k = 0; k < n; ++k) {
      Vec3& q = p.pos[std::size_t(k)];
      const double r = p.radius[std::size_t(k)];
      q += push_by[std::size_t(k)];
      q.y = std::clamp(q.y, p.y_bottom + r, p.y_top - r);
    }
    if (worst < tol) break;
  }
  return p;
}

// Simple cubic lattice of spheres of radius a and spacing l, n^3 sites, plates half a spacing from the
// outer layers; `jitter` (in units of l) displaces every centre uniformly at random.
inline Packing cubic_lattice(int n, double a, double l, double jitter, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Packing p;
  p.box.Lx = p.box.Lz = n * l;
  p.y_bottom = 0;
  p.y_top = n * l;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        p.pos.push_back({(i + 0.5) * l + jitter * l * u(rng), (j + 0.5) * l + jitter * l * u(rng),
                         (k + 0.5) * l + jitter * l * u(rng)});
        p.radius.push_back(a);
      }
  return p;
}

// Face-centred cubic lattice of spheres of radius a, conventional cell side c, n x n x n cells (4 spheres
// each), the plates max(c/4, 1.05 a) from the outer layers (bench/peers/packings.py builds the same lattice);
// `jitter` (in units of a) displaces every centre uniformly at random.
inline Packing fcc_lattice(int n, double a, double c, double jitter, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  const double y0 = std::max(0.25 * c, 1.05 * a);
  Packing p;
  p.box.Lx = p.box.Lz = n * c;
  p.y_bottom = 0;
  p.y_top = (n - 0.5) * c + 2 * y0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (const auto& b : basis) {
          p.pos.push_back({(i + b[0] + 0.25) * c + jitter * a * u(rng), y0 + (j + b[1]) * c + jitter * a * u(rng),
                           (k + b[2] + 0.25) * c + jitter * a * u(rng)});
          p.radius.push_back(a);
        }
  return p;
}

// Independent standard normal velocity components.
inline std::vector<Vec3> random_velocities(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::vector<Vec3> v(n);
  for (auto& x : v) x = {g(rng), g(rng), g(rng)};
  return v;
}

}  // namespace densus::testing
