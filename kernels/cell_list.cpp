#include "kernels/cell_list.hpp"

#include <algorithm>

#include "kernels/grain.hpp"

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


// The candidates of the periodic plate cell (>= 3 cells along x and z, bounded y): each cell against
// itself and its 13 forward neighbours (half the 27-cell stencil, so every pair of cells is searched once,
// and no test of b > a), on the cell-ordered coordinates as separate arrays; the minimum image is the
// stencil cell's fixed shift (0 or +-L). A pair found from either end gives the same bits: the
// difference is negated exactly and the reach adds the radii either way. The pairs found by the chunks
// of cells are then counted by their lower index and each index's partners sorted, so the list (in
// (i, j) order) does not depend on the chunking nor the thread count.
PairCandidates half_stencil_pairs(const Grid& g, const Box& box, std::span<const uint32_t> start,
                                  std::span<const uint32_t> members, std::span<const Vec3> cpos,
                                  std::span<const double> crad, double range_factor, double skin) {
  const std::size_t n = members.size();
  const int ncell = g.nx * g.ny * g.nz;
  std::vector<double> X(n), Y(n), Z(n);
  for (std::size_t m = 0; m < n; ++m) {
    X[m] = cpos[m].x;
    Y[m] = cpos[m].y;
    Z[m] = cpos[m].z;
  }
  constexpr int chunk_cells = 64;
  const std::size_t n_chunks = (std::size_t(ncell) + chunk_cells - 1) / chunk_cells;
  std::vector<std::vector<uint64_t>> parts(n_chunks);  // (lower index << 32 | upper index)
  parallel_ranges(n_chunks, 1, [&](std::size_t c0, std::size_t c1) {
    for (std::size_t ch = c0; ch < c1; ++ch) {
      std::vector<uint64_t>& out = parts[ch];
      out.reserve(std::size_t(start[std::min<std::size_t>(ncell, (ch + 1) * chunk_cells)] -
                              start[ch * chunk_cells]) * 3);
      const int cell_end = std::min<int>(ncell, int(ch + 1) * chunk_cells);
      for (int c = int(ch) * chunk_cells; c < cell_end; ++c) {
        const uint32_t a0 = start[c], a1 = start[c + 1];
        if (a0 == a1) continue;
        const int ix = c / (g.ny * g.nz), iy = (c / g.nz) % g.ny, iz = c % g.nz;
        // (dx, dy, dz) = (0, 0, 0): the cell's own pairs, then the 13 offsets after it in lexicographic order
        for (int o = 13; o < 27; ++o) {
          const int dx = o / 9 - 1, dy = (o / 3) % 3 - 1, dz = o % 3 - 1;
          const int jy = iy + dy;
          if (jy < 0 || jy >= g.ny) continue;
          const int jx0 = ix + dx, jz0 = iz + dz;
          const double sx = jx0 < 0 ? -box.Lx : (jx0 >= g.nx ? box.Lx : 0.0);
          const double sz = jz0 < 0 ? -box.Lz : (jz0 >= g.nz ? box.Lz : 0.0);
          const int cc = (((jx0 + g.nx) % g.nx) * g.ny + jy) * g.nz + (jz0 + g.nz) % g.nz;
          const uint32_t b1 = start[cc + 1];
          for (uint32_t ma = a0; ma < a1; ++ma) {
            const double xa = X[ma], ya = Y[ma], za = Z[ma], ra = crad[ma];
            for (uint32_t mb = (o == 13 ? ma + 1 : start[cc]); mb < b1; ++mb) {
              const double ddx = (X[mb] - xa) + sx, ddy = Y[mb] - ya, ddz = (Z[mb] - za) + sz;  // (b - a) + s
              const double reach = (ra + crad[mb]) * range_factor + skin;
              if (ddx * ddx + ddy * ddy + ddz * ddz < reach * reach) {
                const uint64_t a = members[ma], b = members[mb];
                out.push_back(a < b ? (a << 32 | b) : (b << 32 | a));
              }
            }
          }
        }
      }
    }
  });
  // counting sort by the lower index, then each index's partners in increasing order
  std::vector<uint32_t> offset(n + 1, 0);
  for (const auto& part : parts)
    for (uint64_t q : part) ++offset[(q >> 32) + 1];
  for (std::size_t k = 0; k < n; ++k) offset[k + 1] += offset[k];
  PairCandidates res;
  res.i.resize(offset[n]);
  res.j.resize(offset[n]);
  {
    std::vector<uint32_t> fill(offset.begin(), offset.end() - 1);
    for (const auto& part : parts)
      for (uint64_t q : part) res.j[fill[q >> 32]++] = uint32_t(q);
  }
  for (std::size_t k = 0; k < n; ++k) {
    std::fill(res.i.begin() + offset[k], res.i.begin() + offset[k + 1], uint32_t(k));
    std::sort(res.j.begin() + offset[k], res.j.begin() + offset[k + 1]);
  }
  return res;
}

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
  const bool le = box.sheared();
  if (le) {  // Lees-Edwards: the rows tile [0, Ly) and wrap (find_pairs keeps >= 3 rows)
    g.y0 = 0;
    g.ny = std::max(1, int(box.Ly / cell));
    g.cy = box.Ly / g.ny;
  }
  const int ncell = g.nx * g.ny * g.nz;

  // Counting sort of particles by cell: each cell lists its particles in increasing index.
  std::vector<int> cell_of(n);
  parallel_ranges(n, particle_grain_for(n), [&](std::size_t k0, std::size_t k1) {
    for (std::size_t k = k0; k < k1; ++k) cell_of[k] = g.cell_of(pos[k], box);
  });
  std::vector<uint32_t> start(ncell + 1, 0), members(n);
  for (std::size_t k = 0; k < n; ++k) ++start[cell_of[k] + 1];
  for (int c = 0; c < ncell; ++c) start[c + 1] += start[c];
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < n; ++k) members[fill[cell_of[k]]++] = uint32_t(k);
  }

  // The particles' wrapped positions and radii in cell order: a cell's members are read from
  // consecutive memory (equal to pos for positions already in the box, as the integrator keeps them).
  std::vector<Vec3> cpos(n);
  std::vector<double> crad(n);
  for (std::size_t m = 0; m < n; ++m) {
    cpos[m] = box.wrap(pos[members[m]]);
    crad[m] = radius[members[m]];
  }
  // With at least 3 cells per periodic axis each neighbour cell is one image of the box, so the
  // minimum image is a fixed shift per stencil cell (0 or +-L): added to the difference it gives
  // the same bits as Box::min_image wherever the pair is within reach.
  // Lees-Edwards pairs take Box::min_image itself (the image across y is sheared).
  const bool shifted = g.nx >= 3 && g.nz >= 3 && !le;
  if (shifted) return half_stencil_pairs(g, box, start, members, cpos, crad, range_factor, skin);

  // One pass over fixed chunks of particles (the chunking depends on n only), each listing its pairs
  // in (i, j) order into its own part; the parts are then joined in chunk order, so the output is the
  // same whatever the thread count, and every stencil is searched once (a count pass then a fill pass would
  // search each twice).
  constexpr std::size_t chunk = 256;
  const std::size_t n_chunks = (n + chunk - 1) / chunk;
  std::vector<PairCandidates> parts(n_chunks);
  parallel_ranges(n_chunks, 1, [&](std::size_t c0, std::size_t c1) {
    std::vector<uint32_t> js;
    for (std::size_t c = c0; c < c1; ++c) {
      PairCandidates& part = parts[c];
      part.i.reserve(chunk * 4);
      part.j.reserve(chunk * 4);
      for (std::size_t a = c * chunk; a < std::min(n, (c + 1) * chunk); ++a) {
        const Vec3 pa = box.wrap(pos[a]);
        const double ra = radius[a];
        const int cell_a = cell_of[a];
        const int ix = cell_a / (g.ny * g.nz), iy = (cell_a / g.nz) % g.ny, iz = cell_a % g.nz;
        // distinct neighbour columns along x and z (fewer than 3 cells on an axis: each once)
        int xs[3], zs[3], nxs = 0, nzs = 0;
        for (int d = -1; d <= 1; ++d) {
          const int x = (ix + d + g.nx) % g.nx, z = (iz + d + g.nz) % g.nz;
          if (std::find(xs, xs + nxs, x) == xs + nxs) xs[nxs++] = x;
          if (std::find(zs, zs + nzs, z) == zs + nzs) zs[nzs++] = z;
        }
        js.clear();
        // Lees-Edwards: the row above the top one is the bottom row's image at +Ly, shifted by +le_offset
        // along x, so a's neighbours there sit near x_a - le_offset (and near x_a + le_offset in the row
        // below the bottom one): three columns about that point, as cx >= the reach.
        int sheared_cols[2][3];
        if (le)
          for (int s = 0; s < 2; ++s) {
            const double xs_ = pa.x + (s == 0 ? box.le_offset : -box.le_offset);
            const int c0 = int(std::floor((xs_ - box.Lx * std::floor(xs_ / box.Lx)) / g.cx));
            for (int d = -1; d <= 1; ++d)  // fewer than 3 columns: all of them
              sheared_cols[s][d + 1] =
                  g.nx < 3 ? std::min(d + 1, g.nx - 1) : (std::min(c0, g.nx - 1) + d + g.nx) % g.nx;
          }
        const int y_lo = le ? iy - 1 : std::max(0, iy - 1), y_hi = le ? iy + 1 : std::min(g.ny - 1, iy + 1);
        for (int yy = y_lo; yy <= y_hi; ++yy) {
          const int y = (yy + g.ny) % g.ny;
          const int* cols = xs;
          int ncols = nxs;
          if (le && (yy < 0 || yy >= g.ny)) {  // across the sheared face (s = 0 below, 1 above)
            cols = sheared_cols[yy < 0 ? 0 : 1];
            ncols = std::min(3, g.nx);
          }
          for (int u = 0; u < ncols; ++u)
            for (int w = 0; w < nzs; ++w) {
              const int cc = (cols[u] * g.ny + y) * g.nz + zs[w];
              for (uint32_t m = start[cc]; m < start[cc + 1]; ++m) {
                const uint32_t b = members[m];
                if (b <= a) continue;
                const Vec3 d = box.min_image(cpos[m] - pa);
                const double reach = (ra + crad[m]) * range_factor + skin;
                if (norm2(d) < reach * reach) js.push_back(b);
              }
            }
        }
        std::sort(js.begin(), js.end());
        if (le) js.erase(std::unique(js.begin(), js.end()), js.end());  // fewer than 3 rows or columns (tests)
        for (uint32_t b : js) {
          part.i.push_back(uint32_t(a));
          part.j.push_back(b);
        }
      }
    }
  });
  PairCandidates out;
  std::size_t total = 0;
  for (const auto& part : parts) total += part.i.size();
  out.i.reserve(total);
  out.j.reserve(total);
  for (const auto& part : parts) {
    out.i.insert(out.i.end(), part.i.begin(), part.i.end());
    out.j.insert(out.j.end(), part.j.begin(), part.j.end());
  }
  return out;
}

PairCandidates find_pairs(const Box& box, std::span<const Vec3> pos, std::span<const double> radius,
                          double range_factor, double skin) {
  double rmax = 0;
  for (double r : radius) rmax = std::max(rmax, r);
  const double cell = 2 * rmax * range_factor + skin;
  // With fewer than 3 cells along a periodic axis the minimum image could be missed by the
  // 27-cell stencil; such boxes are tiny, so the brute force is cheap there.
  if (box.Lx / cell < 3 || box.Lz / cell < 3 || (box.sheared() && box.Ly / cell < 3))
    return find_pairs_brute(box, pos, radius, range_factor, skin);
  return find_pairs_cells(box, pos, radius, range_factor, skin);
}

double max_displacement(const Box& box, std::span<const Vec3> pos, std::span<const Vec3> ref) {
  return std::sqrt(fixed_reduce(
      pos.size(), reduce_grain, 0.0,
      [&](std::size_t b, std::size_t e, double m) {
        for (std::size_t k = b; k < e; ++k) m = std::max(m, norm2(box.min_image(pos[k] - ref[k])));
        return m;
      },
      [](double a, double b) { return std::max(a, b); }));
}

double max_nonaffine_displacement(const Box& box, std::span<const Vec3> pos, std::span<const Vec3> ref,
                                  const AffineMotion& a) {
  return std::sqrt(fixed_reduce(
      pos.size(), reduce_grain, 0.0,
      [&](std::size_t b, std::size_t e, double m) {
        for (std::size_t k = b; k < e; ++k) {
          Vec3 d = box.min_image(pos[k] - ref[k]);
          d.x -= a.strain * (ref[k].y - a.y_mid);
          d.y -= a.dy0 + a.eps * (ref[k].y - a.y0);
          m = std::max(m, norm2(box.min_image(d)));
        }
        return m;
      },
      [](double a, double b) { return std::max(a, b); }));
}

}  // namespace densus
