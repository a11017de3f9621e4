#include "flow/pore_flow.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace densus {
namespace {
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

void PoreFlow::rebuild(const Box& box, std::span<const Vec3> pos, std::span<const double> radius, double y_bottom,
                       double y_top, const FlowParams& params) {
  params_ = params;
  report_ = FlowBuildReport{};
  build_pos_.assign(pos.begin(), pos.end());
  auto t0 = std::chrono::steady_clock::now();
  tri_.build(box, pos, radius, y_bottom, y_top);
  const TriMesh& m = tri_.mesh();
  report_.seconds_triangulation = since(t0);
  t0 = std::chrono::steady_clock::now();
  net_ = build_pore_network(m, radius, params);
  cache_.build(net_, m, params.gradient);
  report_.seconds_network = since(t0);
  report_.vertices = m.vertex_particle.size();
  report_.hidden = m.hidden;
  report_.cells = m.cell_vertex.size();
  report_.pores = net_.size();
  report_.throats = net_.conductance.size();
  report_.network = net_.stats;

  // Unknowns: pores without an imposed pressure. Dirichlet pressure: the plate's value plus the gradient
  // at the pore's sphere centroid, so every image sees p + G . offset.
  const std::size_t np = net_.size();
  const Vec3 G = params.gradient;
  unknown_.assign(np, -1);
  p_fixed_.assign(np, 0);
  bool any_fixed = false;
  for (std::size_t r = 0; r < np; ++r) any_fixed |= net_.dirichlet[r] >= 0;
  int32_t nu = 0;
  for (std::size_t r = 0; r < np; ++r) {
    const int d = net_.dirichlet[r];
    if (!any_fixed && r == 0) {
      report_.pinned_pore = 0;
      continue;
    }
    if (d < 0) {
      unknown_[r] = nu++;
      continue;
    }
    Vec3 c;  // centroid of the pore's spheres
    int ns = 0;
    for (int k = 0; k < 4; ++k)
      if (net_.plate[r][std::size_t(k)] < 0) c += m.vertex_pos[std::size_t(net_.vertex[r][std::size_t(k)])], ++ns;
    c = c / double(std::max(ns, 1));
    p_fixed_[r] = params.bc[d].value + G.x * c.x + G.z * c.z;
  }
  report_.unknowns = std::size_t(nu);
  b_static_.assign(std::size_t(nu), 0);
  system_ = PressureSystem{};
  system_.n = std::size_t(nu);
  std::vector<int32_t>& row = system_.row;
  std::vector<int32_t>& col = system_.col;
  std::vector<double>& val = system_.value;
  for (std::size_t t = 0; t < net_.conductance.size(); ++t) {
    const auto a = std::size_t(net_.throat_a[t]), b = std::size_t(net_.throat_b[t]);
    if (a == b) continue;  // a pore facing its own image: the two sides cancel
    const double K = net_.conductance[t], gs = G.x * net_.throat_offset[t].x + G.z * net_.throat_offset[t].z;
    const int32_t ua = unknown_[a], ub = unknown_[b];
    // Pore a: K (p_a - p_b - gs); pore b: K (p_b - p_a + gs); balance sum K (p_i - p_j) = -dV_i.
    if (ua >= 0) {
      row.push_back(ua), col.push_back(ua), val.push_back(K);
      b_static_[std::size_t(ua)] += ub >= 0 ? K * gs : K * (p_fixed_[b] + gs);
    }
    if (ub >= 0) {
      row.push_back(ub), col.push_back(ub), val.push_back(K);
      b_static_[std::size_t(ub)] += ua >= 0 ? -K * gs : K * (p_fixed_[a] - gs);
    }
    if (ua >= 0 && ub >= 0) row.push_back(std::max(ua, ub)), col.push_back(std::min(ua, ub)), val.push_back(-K);
  }
  t0 = std::chrono::steady_clock::now();
  report_.solver = solver_.factorize(std::size_t(nu), row, col, val);
  report_.seconds_factorisation = since(t0);
  p_.assign(np, 0);
  for (std::size_t r = 0; r < np; ++r)
    if (unknown_[r] < 0) p_[r] = p_fixed_[r];
  volume_.assign(np, 0);
  rate_.assign(np, 0);
  b_.assign(std::size_t(nu), 0);
  x_.assign(std::size_t(nu), 0);
  vertex_positions(m, pos, xv_);
  wall_[0] = y_bottom;
  wall_[1] = y_top;
  // The pores' edges between two spheres, each once (about 6 000 against 36 000 pore slots at N = 1000).
  sphere_edges_.clear();
  for (std::size_t r = 0; r < np; ++r)
    for (std::size_t a = 0; a < 4; ++a)
      for (std::size_t b = a + 1; b < 4; ++b)
        if (net_.plate[r][a] < 0 && net_.plate[r][b] < 0)
          sphere_edges_.push_back(
              {std::min(net_.vertex[r][a], net_.vertex[r][b]), std::max(net_.vertex[r][a], net_.vertex[r][b])});
  std::sort(sphere_edges_.begin(), sphere_edges_.end());
  sphere_edges_.erase(std::unique(sphere_edges_.begin(), sphere_edges_.end()), sphere_edges_.end());
}

void PoreFlow::solve(std::span<const Vec3> pos, std::span<const Vec3> vel, double y_bottom, double y_top,
                     const Vec3 plate_vel[2]) {
  const TriMesh& m = tri_.mesh();
  wall_[0] = y_bottom;
  wall_[1] = y_top;
  vertex_positions(m, pos, xv_);
  pore_volume_rates(net_, m, xv_, wall_, vel, plate_vel, volume_, rate_);
  for (std::size_t r = 0; r < net_.size(); ++r)
    if (unknown_[r] >= 0) b_[std::size_t(unknown_[r])] = b_static_[std::size_t(unknown_[r])] - rate_[r];
  solver_.solve(b_, x_);
  for (std::size_t r = 0; r < net_.size(); ++r)
    if (unknown_[r] >= 0) p_[r] = x_[std::size_t(unknown_[r])];
}

double PoreFlow::edge_change(std::span<const Vec3> pos) {
  const TriMesh& m = tri_.mesh();
  if (sphere_edges_.empty()) return 0;
  vertex_positions(m, pos, xv_check_);
  double worst = 0;
  for (const auto& e : sphere_edges_) {
    const auto va = std::size_t(e[0]), vb = std::size_t(e[1]);
    worst = std::max(worst, norm2((xv_check_[vb] - xv_check_[va]) - (m.vertex_pos[vb] - m.vertex_pos[va])));
  }
  return std::sqrt(worst);
}

double PoreFlow::mean_pressure() const {
  double s = 0, w = 0;
  for (std::size_t r = 0; r < p_.size(); ++r) {
    s += std::abs(volume_[r]) * p_[r];
    w += std::abs(volume_[r]);
  }
  return w > 0 ? s / w : 0;
}

double PoreFlow::bottom_pressure() const {
  double s = 0, w = 0;
  for (std::size_t r = 0; r < p_.size(); ++r) {
    const auto& pl = net_.plate[r];
    if (pl[0] != 0 && pl[1] != 0 && pl[2] != 0 && pl[3] != 0) continue;
    s += std::abs(volume_[r]) * p_[r];
    w += std::abs(volume_[r]);
  }
  return w > 0 ? s / w : 0;
}

std::vector<double> PoreFlow::throat_flux() const {
  std::vector<double> q(net_.conductance.size());
  const Vec3 G = params_.gradient;
  for (std::size_t t = 0; t < q.size(); ++t) {
    const double gs = G.x * net_.throat_offset[t].x + G.z * net_.throat_offset[t].z;
    q[t] = net_.conductance[t] * (p_[std::size_t(net_.throat_a[t])] - p_[std::size_t(net_.throat_b[t])] - gs);
  }
  return q;
}

double PoreFlow::plate_flux(int b) const {
  const auto q = throat_flux();
  double s = 0;
  for (std::size_t t = 0; t < q.size(); ++t) {
    const int da = net_.dirichlet[std::size_t(net_.throat_a[t])], db = net_.dirichlet[std::size_t(net_.throat_b[t])];
    if (da < 0 && db == b) s += q[t];
    if (db < 0 && da == b) s -= q[t];
  }
  return s;
}

PoreFlow::Balance PoreFlow::balance() const {
  Balance out;
  const std::size_t np = net_.size();
  if (np == 0) return out;
  const auto q = throat_flux();
  std::vector<double> net_out(np, 0);
  double boundary = 0;  // out of the unknown pores into imposed-pressure ones
  for (std::size_t t = 0; t < q.size(); ++t) {
    const auto a = std::size_t(net_.throat_a[t]), b = std::size_t(net_.throat_b[t]);
    net_out[a] += q[t];
    net_out[b] -= q[t];
    if (unknown_[a] >= 0 && unknown_[b] < 0) boundary += q[t];
    if (unknown_[b] >= 0 && unknown_[a] < 0) boundary -= q[t];
  }
  double scale = 0, total = 0, worst = 0;
  for (std::size_t r = 0; r < np; ++r) {
    scale += std::abs(rate_[r]);
    if (unknown_[r] < 0) continue;
    total += rate_[r];
    worst = std::max(worst, std::abs(net_out[r] + rate_[r]));
  }
  if (scale > 0) {
    out.pore = worst / (scale / double(np));
    out.total = std::abs(total + boundary) / scale;
  }
  return out;
}

}  // namespace densus
