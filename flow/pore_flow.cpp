#include "flow/pore_flow.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "kernels/grain.hpp"

namespace densus {
namespace {
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

struct PoreFlow::Build {
  FlowInputs in;
  Triangulation tri;
  PoreNetwork net;
  PressureSolver solver;
  FluidForceCache cache;
  FlowBuildReport report;
  PressureSystem system;
  PoreOrder hint;                // the last network's order, set before the build (empty: METIS orders)
  std::vector<int32_t> given;    // the order this build gave CHOLMOD (empty: METIS's)
  bool restored = false;         // `given` was set by a restart, not carried
  PoreOrder order;               // this build's keys, factor order and reference fill, the next build's hint
  std::vector<int32_t> unknown;  // pore -> unknown (-1: imposed pressure)
  std::vector<double> p_fixed;   // imposed pressures (Dirichlet pores)
  std::vector<double> b_static;  // right-hand side from imposed pressures and the gradient
  std::vector<std::array<int32_t, 2>> sphere_edges;  // the pores' sphere-sphere edges, each once (edge_change)
};

namespace {
// A whole network build from its inputs: a function of `b.in` alone (the same bits on any thread that runs
// it), reusing b's storage (the CGAL triangulation keeps its allocations between builds).
void build(PoreFlow::Build& b) {
  const FlowInputs& in = b.in;
  const FlowParams& params = in.params;
  b.report = FlowBuildReport{};
  auto t0 = std::chrono::steady_clock::now();
  b.tri.build(in.box, in.pos, in.radius, in.y_bottom, in.y_top);
  const TriMesh& m = b.tri.mesh();
  b.report.seconds_triangulation = since(t0);
  t0 = std::chrono::steady_clock::now();
  b.net = build_pore_network(m, in.radius, params);
  b.cache.build(b.net, m, params.gradient);
  b.report.seconds_network = since(t0);
  b.report.vertices = m.vertex_particle.size();
  b.report.hidden = m.hidden;
  b.report.cells = m.cell_vertex.size();
  b.report.pores = b.net.size();
  b.report.throats = b.net.conductance.size();
  b.report.network = b.net.stats;

  // Unknowns: pores without an imposed pressure. Dirichlet pressure: the plate's value plus the gradient
  // at the pore's sphere centroid, so every image sees p + G . offset.
  const PoreNetwork& net = b.net;
  const std::size_t np = net.size();
  const Vec3 G = params.gradient;
  b.unknown.assign(np, -1);
  b.p_fixed.assign(np, 0);
  bool any_fixed = false;
  for (std::size_t r = 0; r < np; ++r) any_fixed |= net.dirichlet[r] >= 0;
  int32_t nu = 0;
  for (std::size_t r = 0; r < np; ++r) {
    const int d = net.dirichlet[r];
    if (!any_fixed && r == 0) {
      b.report.pinned_pore = 0;
      continue;
    }
    if (d < 0) {
      b.unknown[r] = nu++;
      continue;
    }
    Vec3 c;  // centroid of the pore's spheres
    int ns = 0;
    for (int k = 0; k < 4; ++k)
      if (net.plate[r][std::size_t(k)] < 0) c += m.vertex_pos[std::size_t(net.vertex[r][std::size_t(k)])], ++ns;
    c = c / double(std::max(ns, 1));
    b.p_fixed[r] = params.bc[d].value + G.x * c.x + G.z * c.z;
  }
  b.report.unknowns = std::size_t(nu);
  b.b_static.assign(std::size_t(nu), 0);
  b.system = PressureSystem{};
  b.system.n = std::size_t(nu);
  std::vector<int32_t>& row = b.system.row;
  std::vector<int32_t>& col = b.system.col;
  std::vector<double>& val = b.system.value;
  for (std::size_t t = 0; t < net.conductance.size(); ++t) {
    const auto pa = std::size_t(net.throat_a[t]), pb = std::size_t(net.throat_b[t]);
    if (pa == pb) continue;  // a pore facing its own image: the two sides cancel
    const double K = net.conductance[t], gs = G.x * net.throat_offset[t].x + G.z * net.throat_offset[t].z;
    const int32_t ua = b.unknown[pa], ub = b.unknown[pb];
    // Pore a: K (p_a - p_b - gs); pore b: K (p_b - p_a + gs); balance sum K (p_i - p_j) = -dV_i.
    if (ua >= 0) {
      row.push_back(ua), col.push_back(ua), val.push_back(K);
      b.b_static[std::size_t(ua)] += ub >= 0 ? K * gs : K * (b.p_fixed[pb] + gs);
    }
    if (ub >= 0) {
      row.push_back(ub), col.push_back(ub), val.push_back(K);
      b.b_static[std::size_t(ub)] += ua >= 0 ? -K * gs : K * (b.p_fixed[pa] - gs);
    }
    if (ua >= 0 && ub >= 0) row.push_back(std::max(ua, ub)), col.push_back(std::min(ua, ub)), val.push_back(-K);
  }
  t0 = std::chrono::steady_clock::now();
  // Each unknown's pore by its four vertices (the inputs are in particle-id order: stable keys).
  b.order.key.assign(params.carry_order ? std::size_t(nu) : 0, {});
  for (std::size_t r = 0; r < np && params.carry_order; ++r)
    if (b.unknown[r] >= 0) {
      PoreKey& k = b.order.key[std::size_t(b.unknown[r])];
      for (std::size_t i = 0; i < 4; ++i) k[i] = m.vertex_particle[std::size_t(net.vertex[r][i])];
      std::sort(k.begin(), k.end());
    }
  // The order: a restart's; or carried from the last network (when that one left an order to carry, below),
  // and METIS's instead when the carried one's fill exceeds METIS's by more than kRefill (one build after
  // METIS it is 1.15-1.45 times); else METIS's.
  constexpr double kRefill = 0.5;
  if (!b.restored) {
    b.given.clear();
    if (params.carry_order && !b.hint.order.empty()) b.given = carried_order(b.hint, b.order.key, row, col);
  }
  // The carried order's fill is known from its symbolic analysis, before the numeric factorisation is paid.
  const double max_nonzeros = b.restored || b.given.empty() ? 0 : (1 + kRefill) * b.hint.fill * nu;
  b.report.solver = b.solver.factorize(std::size_t(nu), row, col, val, b.given, max_nonzeros);
  b.report.order_carried = !b.given.empty() && b.report.solver.ordering == CHOLMOD_GIVEN_ORDER;
  if (b.report.solver.over_fill) {
    b.report.solver = b.solver.factorize(std::size_t(nu), row, col, val);  // not carried: METIS's order
    b.report.order_refreshed = true;
  }
  if (!b.report.order_carried) b.given.clear();
  // The next build may carry this one's order only when METIS made it (a carried order carried again grows
  // the fill build after build: 1.16, 1.68, 1.99, 2.33 times METIS's at N = 1000) into a simplicial factor
  // (CHOLMOD's choice below 250 flops per nonzero of L, N = 1000: there the ordering is half the
  // factorisation; a supernodal factor's numeric part pays more for the extra fill than the ordering costs,
  // N = 8000: 1.3-1.6 against 0.8 s per build).
  const bool carriable =
      params.carry_order && !b.report.order_carried && b.report.solver.method == "simplicial LLt" && nu > 0;
  b.order.order = carriable ? b.solver.order() : std::vector<int32_t>{};
  b.order.parent = carriable ? elimination_tree(b.order.order, row, col) : std::vector<int32_t>{};
  b.order.fill = carriable ? b.report.solver.factor_nonzeros / nu : 0;
  b.restored = false;
  b.report.seconds_factorisation = since(t0);
  // The pores' edges between two spheres, each once (about 6 000 against 36 000 pore slots at N = 1000).
  b.sphere_edges.clear();
  for (std::size_t r = 0; r < np; ++r)
    for (std::size_t i = 0; i < 4; ++i)
      for (std::size_t j = i + 1; j < 4; ++j)
        if (net.plate[r][i] < 0 && net.plate[r][j] < 0)
          b.sphere_edges.push_back(
              {std::min(net.vertex[r][i], net.vertex[r][j]), std::max(net.vertex[r][i], net.vertex[r][j])});
  std::sort(b.sphere_edges.begin(), b.sphere_edges.end());
  b.sphere_edges.erase(std::unique(b.sphere_edges.begin(), b.sphere_edges.end()), b.sphere_edges.end());
}

FlowInputs inputs(const Box& box, std::span<const Vec3> pos, std::span<const double> radius, double y_bottom,
                  double y_top, const FlowParams& params) {
  FlowInputs in;
  in.box = box;
  in.pos.assign(pos.begin(), pos.end());
  in.radius.assign(radius.begin(), radius.end());
  in.y_bottom = y_bottom;
  in.y_top = y_top;
  in.params = params;
  return in;
}
}  // namespace

PoreFlow::PoreFlow() : cur_(std::make_unique<Build>()) {}

void PoreFlow::forces(std::span<Vec3> out, Vec3 plate_force[2]) const { cur().cache.apply(p_, out, plate_force); }
Mat3 PoreFlow::virial() const { return fluid_virial(cur().net, xv_, wall_, p_); }
const PoreNetwork& PoreFlow::network() const { return cur().net; }
const TriMesh& PoreFlow::mesh() const { return cur().tri.mesh(); }
const FlowBuildReport& PoreFlow::report() const { return cur().report; }
const PressureSystem& PoreFlow::system() const { return cur().system; }
std::span<const Vec3> PoreFlow::build_positions() const { return cur().in.pos; }
double PoreFlow::build_y_bottom() const { return cur().in.y_bottom; }
double PoreFlow::build_y_top() const { return cur().in.y_top; }

PoreFlow::PoreFlow(PoreFlow&&) noexcept = default;
PoreFlow& PoreFlow::operator=(PoreFlow&&) noexcept = default;

// A build still running owns only its own inputs and storage; it is waited for (the future's destructor
// would block anyway) so that no thread outlives the object that started it.
PoreFlow::~PoreFlow() {
  if (pending_.valid()) {
    pending_.wait();
    thread_cap = 0;
  }
}

void PoreFlow::adopt(std::unique_ptr<Build> b) {
  spare_ = std::move(cur_);
  cur_ = std::move(b);
  const std::size_t np = cur_->net.size(), nu = cur_->system.n;
  p_.assign(np, 0);
  for (std::size_t r = 0; r < np; ++r)
    if (cur_->unknown[r] < 0) p_[r] = cur_->p_fixed[r];
  volume_.assign(np, 0);
  rate_.assign(np, 0);
  b_.assign(nu, 0);
  x_.assign(nu, 0);
  vertex_positions(cur_->tri.mesh(), cur_->in.pos, xv_);
  wall_[0] = cur_->in.y_bottom;
  wall_[1] = cur_->in.y_top;
}

void PoreFlow::rebuild(const Box& box, std::span<const Vec3> pos, std::span<const double> radius, double y_bottom,
                       double y_top, const FlowParams& params, const std::vector<int32_t>* restored) {
  if (pending_.valid()) {
    spare_ = pending_.get();
    thread_cap = 0;
  }
  ready_.reset();
  pending_in_.reset();
  std::unique_ptr<Build> b = spare_ ? std::move(spare_) : std::make_unique<Build>();
  b->in = inputs(box, pos, radius, y_bottom, y_top, params);
  b->hint = cur_ ? cur_->order : PoreOrder{};
  b->restored = restored != nullptr;
  if (restored) b->given = *restored;
  build(*b);
  adopt(std::move(b));
}

std::span<const int32_t> PoreFlow::build_order() const {
  return cur_ ? std::span<const int32_t>(cur_->given) : std::span<const int32_t>();
}

void PoreFlow::start_rebuild(const Box& box, std::span<const Vec3> pos, std::span<const double> radius, double y_bottom,
                             double y_top, const FlowParams& params, bool background) {
  if (rebuild_pending()) adopt_rebuild();
  std::unique_ptr<Build> b = spare_ ? std::move(spare_) : std::make_unique<Build>();
  b->in = inputs(box, pos, radius, y_bottom, y_top, params);
  pending_in_ = std::make_unique<FlowInputs>(b->in);
  b->hint = cur_ ? cur_->order : PoreOrder{};  // a copy: the thread reads nothing of the current network
  b->restored = false;
  if (!background) {
    build(*b);
    ready_ = std::move(b);
    return;
  }
  // The thread owns the build until it returns it; nothing else touches `b` meanwhile. The build is serial
  // (CGAL, the network, CHOLMOD with one BLAS thread), so the run's loops keep to the calling thread while it
  // runs, and take both again as soon as it is done (not at the adoption, up to the lag's steps later): the
  // two threads get a core each.
  pending_ = std::async(std::launch::async, [b = std::move(b)]() mutable {
    build(*b);
    thread_cap = 0;
    return std::move(b);
  });
  thread_cap = 1;
}

void PoreFlow::adopt_rebuild() {
  if (pending_.valid()) {
    ready_ = pending_.get();
    thread_cap = 0;
  }
  if (!ready_) return;
  pending_in_.reset();
  adopt(std::move(ready_));
}

void PoreFlow::permute_particles(std::span<const uint32_t> order) {
  Build& b = *cur_;
  std::vector<int32_t> new_of_old(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) new_of_old[order[k]] = int32_t(k);
  TriMesh& m = b.tri.mutable_mesh();
  for (int32_t& q : m.vertex_particle)
    if (q >= 0) q = new_of_old[std::size_t(q)];
  for (auto& src : b.net.source)
    for (int32_t& q : src)
      if (q >= 0) q = new_of_old[std::size_t(q)];
  std::vector<Vec3> pos(order.size());
  std::vector<double> rad(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) pos[k] = b.in.pos[order[k]], rad[k] = b.in.radius[order[k]];
  b.in.pos.swap(pos);
  b.in.radius.swap(rad);
  b.cache.build(b.net, m, b.in.params.gradient);
}

void PoreFlow::solve(std::span<const Vec3> pos, std::span<const Vec3> vel, double y_bottom, double y_top,
                     const Vec3 plate_vel[2]) {
  const Build& c = cur();
  const TriMesh& m = c.tri.mesh();
  wall_[0] = y_bottom;
  wall_[1] = y_top;
  vertex_positions(m, pos, xv_);
  pore_volume_rates(c.net, m, xv_, wall_, vel, plate_vel, volume_, rate_);
  for (std::size_t r = 0; r < c.net.size(); ++r)
    if (c.unknown[r] >= 0) b_[std::size_t(c.unknown[r])] = c.b_static[std::size_t(c.unknown[r])] - rate_[r];
  c.solver.solve(b_, x_);
  for (std::size_t r = 0; r < c.net.size(); ++r)
    if (c.unknown[r] >= 0) p_[r] = x_[std::size_t(c.unknown[r])];
}

double PoreFlow::edge_change(std::span<const Vec3> pos) {
  const TriMesh& m = cur().tri.mesh();
  if (cur().sphere_edges.empty()) return 0;
  vertex_positions(m, pos, xv_check_);
  double worst = 0;
  for (const auto& e : cur().sphere_edges) {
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
    const auto& pl = cur().net.plate[r];
    if (pl[0] != 0 && pl[1] != 0 && pl[2] != 0 && pl[3] != 0) continue;
    s += std::abs(volume_[r]) * p_[r];
    w += std::abs(volume_[r]);
  }
  return w > 0 ? s / w : 0;
}

std::vector<double> PoreFlow::throat_flux() const {
  std::vector<double> q(cur().net.conductance.size());
  const Vec3 G = cur().in.params.gradient;
  for (std::size_t t = 0; t < q.size(); ++t) {
    const double gs = G.x * cur().net.throat_offset[t].x + G.z * cur().net.throat_offset[t].z;
    q[t] = cur().net.conductance[t] *
           (p_[std::size_t(cur().net.throat_a[t])] - p_[std::size_t(cur().net.throat_b[t])] - gs);
  }
  return q;
}

double PoreFlow::plate_flux(int b) const {
  const auto q = throat_flux();
  double s = 0;
  for (std::size_t t = 0; t < q.size(); ++t) {
    const int da = cur().net.dirichlet[std::size_t(cur().net.throat_a[t])],
              db = cur().net.dirichlet[std::size_t(cur().net.throat_b[t])];
    if (da < 0 && db == b) s += q[t];
    if (db < 0 && da == b) s -= q[t];
  }
  return s;
}

PoreFlow::Balance PoreFlow::balance() const {
  Balance out;
  const std::size_t np = cur().net.size();
  if (np == 0) return out;
  const auto q = throat_flux();
  std::vector<double> net_out(np, 0);
  double boundary = 0;  // out of the unknown pores into imposed-pressure ones
  for (std::size_t t = 0; t < q.size(); ++t) {
    const auto a = std::size_t(cur().net.throat_a[t]), b = std::size_t(cur().net.throat_b[t]);
    net_out[a] += q[t];
    net_out[b] -= q[t];
    if (cur().unknown[a] >= 0 && cur().unknown[b] < 0) boundary += q[t];
    if (cur().unknown[b] >= 0 && cur().unknown[a] < 0) boundary -= q[t];
  }
  double scale = 0, total = 0, worst = 0;
  for (std::size_t r = 0; r < np; ++r) {
    scale += std::abs(rate_[r]);
    if (cur().unknown[r] < 0) continue;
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
