#include "kernels/cell_list.hpp"

#include <algorithm>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

namespace densus {
namespace {

struct Grid {
  int nx, ny, nz;
  double y0, cx, cy, cz;
  int cell_of(const Vec3& p, const Box& box) const {
    const Vec3 w = box.wrap(p);
    int ix = std::min(nx - 1, std::max(0, int(w.x / cx)));
    int iy = std::min(ny - 1, std::max(0, int((w.y - y0) / cy)));
    int iz = std::min(nz - 1, std::max(0, int(w.z / cz)));
    return (ix * ny + iy) * nz + iz;
  }
};

}  // namespace

PairCandidates find_pairs_brute(const Box& box, std::span<const Vec3> pos, std::span<const double> radius,
                                double range_factor, double skin) {
  PairCandidates out;
  const std::size_t n = pos.size();
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      const double reach = (radius[a] + radius[b]) * range_factor + skin;
      if (norm2(box.min_image(pos[b] - pos[a])) < reach * reach) {
        out.i.push_back(uint32_t(a));
        out.j.push_back(uint32_t(b));
      }
    }
  return out;
}

PairCandidates find_pairs_cells(const Box& box, std::span<const Vec3> pos, std::span<const double> radius,
                                double range_factor, double skin) {
  const std::size_t n = pos.size();
  double rmax = 0, ylo = 1e300, yhi = -1e300;
  for (std::size_t k = 0; k < n; ++k) {
    rmax = std::max(rmax, radius[k]);
    ylo = std::min(ylo, pos[k].y);
    yhi = std::max(yhi, pos[k].y);
  }
  const double cell = 2 * rmax * range_factor + skin;
  Grid g;
  g.nx = std::max(1, int(box.Lx / cell));
  g.nz = std::max(1, int(box.Lz / cell));
  g.y0 = ylo;
  g.ny = std::max(1, std::min(int((yhi - ylo) / cell), 1 << 16));
  g.cx = box.Lx / g.nx;
  g.cz = box.Lz / g.nz;
  g.cy = std::max((yhi - ylo) / g.ny, cell);
  const int ncell = g.nx * g.ny * g.nz;

  // Counting sort of particles by cell: each cell lists its particles in increasing index.
  std::vector<int> cell_of(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t k) { cell_of[k] = g.cell_of(pos[k], box); });
  std::vector<uint32_t> start(ncell + 1, 0), members(n);
  for (std::size_t k = 0; k < n; ++k) ++start[cell_of[k] + 1];
  for (int c = 0; c < ncell; ++c) start[c + 1] += start[c];
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < n; ++k) members[fill[cell_of[k]]++] = uint32_t(k);
  }

  // Visit the 27 neighbour cells of particle a (distinct cells only) and call f(b) for b > a.
  auto visit = [&](std::size_t a, auto&& f) {
    const int c = cell_of[a];
    const int ix = c / (g.ny * g.nz), iy = (c / g.nz) % g.ny, iz = c % g.nz;
    int xs[3], zs[3], nxs = 0, nzs = 0;
    for (int d = -1; d <= 1; ++d) {
      const int x = (ix + d + g.nx) % g.nx, z = (iz + d + g.nz) % g.nz;
      if (std::find(xs, xs + nxs, x) == xs + nxs) xs[nxs++] = x;
      if (std::find(zs, zs + nzs, z) == zs + nzs) zs[nzs++] = z;
    }
    for (int u = 0; u < nxs; ++u)
      for (int y = std::max(0, iy - 1); y <= std::min(g.ny - 1, iy + 1); ++y)
        for (int w = 0; w < nzs; ++w) {
          const int cc = (xs[u] * g.ny + y) * g.nz + zs[w];
          for (uint32_t m = start[cc]; m < start[cc + 1]; ++m) {
            const uint32_t b = members[m];
            if (b <= a) continue;
            const double reach = (radius[a] + radius[b]) * range_factor + skin;
            if (norm2(box.min_image(pos[b] - pos[a])) < reach * reach) f(b);
          }
        }
  };

  // Two passes (count, then fill) so the output order is fixed whatever the thread count.
  std::vector<uint32_t> count(n + 1, 0);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t a) {
    uint32_t c = 0;
    visit(a, [&](uint32_t) { ++c; });
    count[a + 1] = c;
  });
  for (std::size_t a = 0; a < n; ++a) count[a + 1] += count[a];
  PairCandidates out;
  out.i.resize(count[n]);
  out.j.resize(count[n]);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t a) {
    uint32_t at = count[a];
    visit(a, [&](uint32_t b) {
      out.i[at] = uint32_t(a);
      out.j[at++] = b;
    });
    std::sort(out.j.begin() + count[a], out.j.begin() + count[a + 1]);
  });
  return out;
}

PairCandidates find_pairs(const Box& box, std::span<const Vec3> pos, std::span<const double> radius,
                          double range_factor, double skin) {
  double rmax = 0;
  for (double r : radius) rmax = std::max(rmax, r);
  const double cell = 2 * rmax * range_factor + skin;
  // With fewer than 3 cells along a periodic axis the minimum image could be missed by the
  // 27-cell stencil; such boxes are tiny, so the brute force is cheap there.
  if (box.Lx / cell < 3 || box.Lz / cell < 3) return find_pairs_brute(box, pos, radius, range_factor, skin);
  return find_pairs_cells(box, pos, radius, range_factor, skin);
}

double max_displacement(const Box& box, std::span<const Vec3> pos, std::span<const Vec3> ref) {
  return std::sqrt(tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, pos.size(), 1024), 0.0,
      [&](const tbb::blocked_range<std::size_t>& r, double m) {
        for (std::size_t k = r.begin(); k < r.end(); ++k) m = std::max(m, norm2(box.min_image(pos[k] - ref[k])));
        return m;
      },
      [](double a, double b) { return std::max(a, b); }));
}

double max_nonaffine_displacement(const Box& box, std::span<const Vec3> pos, std::span<const Vec3> ref,
                                  double y_bottom, double y_top, double strain) {
  const double ymid = 0.5 * (y_bottom + y_top);
  return std::sqrt(tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, pos.size(), 1024), 0.0,
      [&](const tbb::blocked_range<std::size_t>& r, double m) {
        for (std::size_t k = r.begin(); k < r.end(); ++k) {
          Vec3 d = box.min_image(pos[k] - ref[k]);
          d.x -= strain * (ref[k].y - ymid);
          m = std::max(m, norm2(box.min_image(d)));
        }
        return m;
      },
      [](double a, double b) { return std::max(a, b); }));
}

}  // namespace densus
