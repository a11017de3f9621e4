#include "kernels/packing.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace densus {

std::vector<double> random_radii(uint64_t seed, std::size_t n, double rmin, double rmax) {
  SplitMix64 rng(seed * 2 + 1);
  std::vector<double> r(n);
  for (auto& x : r) x = rmin + (rmax - rmin) * rng.uniform();
  return r;
}

std::vector<Vec3> random_loose_packing(uint64_t seed, const std::vector<double>& radii, const Box& box, double y0,
                                       double y1, const std::function<void()>& poll) {
  const std::size_t n = radii.size();
  const double rmax = *std::max_element(radii.begin(), radii.end());
  const double cell = 2 * rmax;
  const int nx = std::max(1, int(box.Lx / cell)), nz = std::max(1, int(box.Lz / cell));
  const int ny = std::max(1, int((y1 - y0) / cell));
  const double cx = box.Lx / nx, cz = box.Lz / nz, cy = (y1 - y0) / ny;
  std::vector<std::vector<uint32_t>> grid(std::size_t(nx) * ny * nz);
  auto cell_index = [&](int ix, int iy, int iz) { return (std::size_t(ix) * ny + iy) * nz + iz; };

  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return radii[a] > radii[b]; });

  SplitMix64 rng(seed * 2 + 2);
  std::vector<Vec3> pos(n);
  std::size_t done = 0;
  for (std::size_t k : order) {
    if (poll && (++done & 4095) == 0) poll();
    const double r = radii[k];
    bool placed = false;
    for (int attempt = 0; attempt < 200000 && !placed; ++attempt) {
      const Vec3 p{box.Lx * rng.uniform(), y0 + r + (y1 - y0 - 2 * r) * rng.uniform(), box.Lz * rng.uniform()};
      const int ix = std::min(nx - 1, int(p.x / cx)), iy = std::min(ny - 1, int((p.y - y0) / cy)),
                iz = std::min(nz - 1, int(p.z / cz));
      bool free = true;
      for (int dx = -1; dx <= 1 && free; ++dx)
        for (int dy = -1; dy <= 1 && free; ++dy)
          for (int dz = -1; dz <= 1 && free; ++dz) {
            const int y = iy + dy;
            if (y < 0 || y >= ny) continue;
            for (uint32_t o : grid[cell_index((ix + dx + nx) % nx, y, (iz + dz + nz) % nz)]) {
              const double reach = r + radii[o];
              if (norm2(box.min_image(pos[o] - p)) < reach * reach) {
                free = false;
                break;
              }
            }
          }
      if (free) {
        pos[k] = p;
        grid[cell_index(ix, iy, iz)].push_back(uint32_t(k));
        placed = true;
      }
    }
    if (!placed)
      throw std::runtime_error("random packing: could not place sphere " + std::to_string(k) +
                               " (box too full; lower particles.initial_solid_fraction)");
  }
  return pos;
}

}  // namespace densus
