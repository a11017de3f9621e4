#include "flow/pore_network.hpp"


#include <algorithm>
#include <cmath>

#include "flow/fluid_forces.hpp"
#include "kernels/grain.hpp"

namespace densus {
namespace {
SlotPlates cell_plates(const TriMesh& m, const std::array<int32_t, 4>& cv) {
  SlotPlates p;
  for (int k = 0; k < 4; ++k) {
    const int32_t q = m.vertex_particle[std::size_t(cv[std::size_t(k)])];
    p[std::size_t(k)] = q == kBottomPlate ? 0 : (q == kTopPlate ? 1 : -1);
  }
  return p;
}
std::array<double, 4> cell_radii(const TriMesh& m, const std::array<int32_t, 4>& cv, std::span<const double> radius) {
  std::array<double, 4> r{};
  for (int k = 0; k < 4; ++k) {
    const int32_t q = m.vertex_particle[std::size_t(cv[std::size_t(k)])];
    r[std::size_t(k)] = q >= 0 ? radius[std::size_t(q)] : 0;
  }
  return r;
}
std::array<Vec3, 4> cell_points(const std::array<int32_t, 4>& cv, std::span<const Vec3> xv) {
  std::array<Vec3, 4> x;
  for (int k = 0; k < 4; ++k) x[std::size_t(k)] = xv[std::size_t(cv[std::size_t(k)])];
  return x;
}
// The canonical side of a throat (a, b, offset): lower pore first, a pore facing its own image by the
// lexicographically positive offset. Exactly one of the two sides is canonical.
bool canonical(std::size_t a, std::size_t b, int sx, int sz) {
  if (a != b) return a < b;
  return sx > 0 || (sx == 0 && sz > 0);
}
}  // namespace

void vertex_positions(const TriMesh& m, std::span<const Vec3> pos, std::vector<Vec3>& out) {
  out.resize(m.vertex_pos.size());
  for (std::size_t v = 0; v < out.size(); ++v) {
    const int32_t q = m.vertex_particle[v];
    if (q < 0) {
      out[v] = m.vertex_pos[v];
      continue;
    }
    const Vec3 shift{m.vertex_sx[v] * m.box.Lx, 0, m.vertex_sz[v] * m.box.Lz};
    out[v] = m.vertex_pos[v] + m.box.min_image(pos[std::size_t(q)] - (m.vertex_pos[v] - shift));
  }
}

std::array<Vec3, 4> pore_points(const PoreNetwork& net, std::size_t pore, std::span<const Vec3> xv) {
  return cell_points(net.vertex[pore], xv);
}

std::function<void(PoreNetwork&)> network_fault_hook;

PoreNetwork build_pore_network(const TriMesh& m, std::span<const double> radius, const FlowParams& fp) {
  PoreNetwork net;
  const double wall[2] = {m.y_bottom, m.y_top};
  const std::size_t np = m.real_cells.size();
  net.pore_of_cell.assign(m.cell_vertex.size(), -1);
  for (std::size_t r = 0; r < np; ++r) net.pore_of_cell[std::size_t(m.real_cells[r])] = int32_t(r);
  for (std::size_t c = 0; c < m.cell_vertex.size(); ++c)
    if (m.cell_twin[c] >= 0) net.pore_of_cell[c] = net.pore_of_cell[std::size_t(m.cell_twin[c])];
  net.cell = m.real_cells;
  net.vertex.resize(np);
  net.plate.resize(np);
  net.source.resize(np);
  net.dirichlet.assign(np, -1);
  net.volume.resize(np);
  net.fluid_volume.resize(np);
  net.centre.resize(np);
  net.force_vec.assign(np, {});
  double rmean = 0;
  for (double r : radius) rmean += r;
  rmean /= std::max<std::size_t>(radius.size(), 1);
  const double min_length = fp.min_length * rmean;

  // Power centres of every cell a real pore touches, each in the cell's own coordinates.
  std::vector<Vec3> centre(m.cell_vertex.size());
  std::vector<uint8_t> have(m.cell_vertex.size(), 0);
  auto centre_of = [&](std::size_t c) {
    if (!have[c]) {
      const auto& cv = m.cell_vertex[c];
      centre[c] = power_centre(cell_points(cv, m.vertex_pos), cell_radii(m, cv, radius), cell_plates(m, cv), wall);
      have[c] = 1;
    }
    return centre[c];
  };

  std::vector<double> kraw;
  for (std::size_t r = 0; r < np; ++r) {
    const auto c = std::size_t(net.cell[r]);
    const auto& cv = m.cell_vertex[c];
    net.vertex[r] = cv;
    const SlotPlates pl = cell_plates(m, cv);
    net.plate[r] = pl;
    for (int k = 0; k < 4; ++k)
      net.source[r][std::size_t(k)] =
          pl[std::size_t(k)] >= 0 ? -1 - pl[std::size_t(k)] : m.vertex_particle[std::size_t(cv[std::size_t(k)])];
    const auto x = cell_points(cv, m.vertex_pos);
    const auto rad = cell_radii(m, cv, radius);
    int nplates = 0;
    for (int k = 0; k < 4; ++k) {
      const int p = pl[std::size_t(k)];
      if (p < 0) continue;
      ++nplates;
      if (fp.bc[p].pressure && net.dirichlet[r] < 0) net.dirichlet[r] = p;
    }
    net.stats.two_plate_pores += nplates > 1;
    net.volume[r] = cell_volume(x, pl, wall, nullptr);
    net.fluid_volume[r] = cell_fluid_volume(x, rad, pl, wall, net.volume[r]);
    net.centre[r] = centre_of(c);
    for (int j = 0; j < 4; ++j) {
      const int32_t n = m.cell_neighbour[c][std::size_t(j)];
      if (n < 0 || m.cell_twin[std::size_t(n)] < 0) {
        ++net.stats.broken_facets;
        continue;
      }
      const ThroatGeometry g = throat_geometry(x, rad, pl, wall, j, net.centre[r], centre_of(std::size_t(n)));
      add_facet_forces(g, pl, j, net.force_vec[r], fp.viscous_drag);
      const auto b = std::size_t(net.pore_of_cell[std::size_t(n)]);
      const int sx = m.cell_sx[std::size_t(n)], sz = m.cell_sz[std::size_t(n)];
      if (!canonical(r, b, sx, sz)) continue;
      double L = g.length;
      if (!(L >= min_length)) {
        L = min_length;
        ++net.stats.floored_length;
      }
      const double Af = std::max(g.fluid_area, 0.0);
      double K = fp.alpha * Af * g.hydraulic_radius * g.hydraulic_radius / (2 * fp.viscosity * L);
      if (!std::isfinite(K)) K = 0;
      net.throat_a.push_back(int32_t(r));
      net.throat_b.push_back(int32_t(b));
      net.throat_offset.push_back({sx * m.box.Lx, 0, sz * m.box.Lz});
      net.fluid_area.push_back(Af);
      net.hydraulic_radius.push_back(g.hydraulic_radius);
      net.length.push_back(L);
      kraw.push_back(K);
    }
  }
  // Clamp to [lo, hi] x median of the positive values: a throat of zero area (two plate corners, swallowed
  // by overlaps) keeps a small conductance, and a zero length a large but finite one.
  std::vector<double> pos;
  for (double k : kraw)
    if (k > 0) pos.push_back(k);
  double median = 0;
  if (!pos.empty()) {
    std::nth_element(pos.begin(), pos.begin() + std::ptrdiff_t(pos.size() / 2), pos.end());
    median = pos[pos.size() / 2];
  }
  net.stats.median_conductance = median;
  net.conductance = kraw;
  if (median > 0) {
    for (double& k : net.conductance) {
      if (k < fp.clamp_lo * median) {
        k = fp.clamp_lo * median;
        ++net.stats.clamped_low;
      } else if (k > fp.clamp_hi * median) {
        k = fp.clamp_hi * median;
        ++net.stats.clamped_high;
      }
    }
  }
  if (network_fault_hook) network_fault_hook(net);
  return net;
}

void pore_volume_rates(const PoreNetwork& net, const TriMesh&, std::span<const Vec3> xv, const double wall[2],
                       std::span<const Vec3> vel, const Vec3 plate_vel[2], std::span<double> volume,
                       std::span<double> rate) {
  // Per pore independent: parallel, the same bits on any thread count. Sphere-only pores (most of them):
  // V = d1 . (d2 x d3) / 6 with d_i = x_i - x_0, and dV/dt = (w1 . (d2 x d3) + w2 . (d3 x d1) + w3 . (d1 x d2)) / 6
  // with w_i = v_i - v_0 (the same E v as cell_volume's gradients, in three cross products).
  parallel_ranges(net.size(), pair_grain_for(net.size()), [&](std::size_t begin, std::size_t end) {
    for (std::size_t r = begin; r != end; ++r) {
      const auto& cv = net.vertex[r];
      const auto& src = net.source[r];
      if ((src[0] | src[1] | src[2] | src[3]) >= 0) {
        const Vec3& x0 = xv[std::size_t(cv[0])];
        const Vec3 d1 = xv[std::size_t(cv[1])] - x0, d2 = xv[std::size_t(cv[2])] - x0, d3 = xv[std::size_t(cv[3])] - x0;
        const Vec3& v0 = vel[std::size_t(src[0])];
        const Vec3 w1 = vel[std::size_t(src[1])] - v0, w2 = vel[std::size_t(src[2])] - v0,
                   w3 = vel[std::size_t(src[3])] - v0;
        const Vec3 c23 = cross(d2, d3);
        volume[r] = dot(d1, c23) / 6.0;
        rate[r] = (dot(w1, c23) + dot(w2, cross(d3, d1)) + dot(w3, cross(d1, d2))) / 6.0;
        continue;
      }
      std::array<Vec3, 4> grad;
      volume[r] = cell_volume(cell_points(cv, xv), net.plate[r], wall, &grad);
      double dv = 0;
      for (int k = 0; k < 4; ++k) {
        const int32_t q = src[std::size_t(k)];
        dv += dot(grad[std::size_t(k)], q >= 0 ? vel[std::size_t(q)] : plate_vel[-1 - q]);
      }
      rate[r] = dv;
    }
  });
}

}  // namespace densus
