#include "ecs/pore_flow_build.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "ecs/neighbour_rebuild.hpp"
#include "ecs/particle_order.hpp"
#include "ecs/run_error.hpp"
#include "flow/network_checks.hpp"
#include "flow/pore_flow.hpp"
#include "kernels/grain.hpp"

namespace densus {
namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The kept network is stale when a pore edge between two spheres changed by more than twice the rebuild
// displacement (the relative displacement the per-sphere tolerance allows); lubrication.rebuild_interval
// does not apply (the restart does not keep the build's step).
// This measures the mesh's own distortion, affine shear included, where the Verlet bound on the pair list
// (2 max|non-affine displacement| + strain * reach) over-estimates it: the pair list needs a bound over
// every pair within reach, the network only its edges. Depends only on the build inputs and the current
// positions, so a restart (which rebuilds the same network) decides the same.
namespace P = key::particles;
using Net = PoreNetworkView;

bool network_due(const Settings& set, Net v) {
  const auto& flow = v.get<key::fluid::network>().flow;
  if (!flow) return true;
  return flow->edge_change(v.get<P::pos>()) > 2 * set.tri_rebuild_displacement * set.radius_mean;
}

// A network is built from its inputs in particle-id order and then renumbered to the run's current order:
// the triangulation (hence the pores' numbering and every sum over them) depends on the order its points
// come in, and the Morton reorder renumbers the particles between a network's build and a restart that
// rebuilds it. So every build of the same positions gives the same network, bit for bit.
struct IdInputs {
  std::vector<uint32_t> by_id;  // by_id[k]: current index of the particle with the k-th smallest id (empty: identity)
  std::vector<Vec3> pos;
  std::vector<double> radius;
};
IdInputs id_inputs(Net v, const std::vector<Vec3>& pos) {
  IdInputs in;
  const auto& radius = v.get<P::radius>();
  in.by_id = id_order(v.get<P::id>());
  if (in.by_id.empty()) {
    in.pos = pos;
    in.radius = radius;
    return in;
  }
  in.pos.resize(pos.size());
  in.radius.resize(pos.size());
  for (std::size_t k = 0; k < pos.size(); ++k) {
    in.pos[k] = pos[in.by_id[k]];
    in.radius[k] = radius[in.by_id[k]];
  }
  return in;
}
// The built network, numbered by id rank, renumbered to the current indices.
void to_current_order(Net v) {
  const std::vector<uint32_t> by_id = id_order(v.get<P::id>());
  if (by_id.empty()) return;
  std::vector<uint32_t> order(by_id.size());  // order[current index] = id rank
  for (std::size_t k = 0; k < by_id.size(); ++k) order[by_id[k]] = uint32_t(k);
  v.get<key::fluid::network>().flow->permute_particles(order);
}

FlowParams flow_params(const Settings& set) {
  FlowParams fp = set.flow;
  fp.viscosity = set.viscosity;
  return fp;
}

void update_pore_vertices(RenumberView v) {
  const auto net_ref = v.get<key::fluid::network>();
  const PoreNetwork& net = net_ref.flow->network();
  net_ref.pore_vertices.resize(4 * net.size());
  for (std::size_t r = 0; r < net.size(); ++r)
    for (std::size_t k = 0; k < 4; ++k)
      net_ref.pore_vertices[4 * r + k] = net_ref.flow->mesh().vertex_particle[std::size_t(net.vertex[r][k])];
}

// What every network build is checked for, when it is put to use.
void use_build(const Settings& set, Net v, RunRecord& rec) {
  const auto f = v.get<key::fluid::network>();
  const auto clock = v.get<key::clock>();
  RunRecord::Flow& rf = rec.flow;
  const FlowBuildReport& r = f.flow->report();
  rf.seconds_triangulation += r.seconds_triangulation;
  rf.seconds_network += r.seconds_network;
  rf.seconds_factorisation += r.seconds_factorisation;
  ++rf.builds;
  rf.orders_carried += r.order_carried;
  rf.orders_refused += r.order_refreshed;
  // The factorisation (flow/pressure_solver.hpp). None succeeded: no pressure can be trusted. Accepted only
  // by the fallbacks (LDLt, then a diagonal shift): the matrix was singular or nearly so (a part of the
  // network without an imposed pressure, throats closed to zero); counted and said, and the pore_flow
  // system then checks every solve's mass balance.
  const SolverReport& s = r.solver;
  const std::string where = "shear step " + std::to_string(clock.step) + ": the pore network's pressure matrix (" +
                            std::to_string(r.unknowns) + " unknown pores, " + std::to_string(r.throats) + " throats)";
  if (!s.ok) throw RunError(where + " " + factorisation_failure(s));
  if (s.failed_row >= 0) {
    ++rf.fallback_factorisations;
    if (rf.first_fallback_step < 0) rf.first_fallback_step = clock.step;
    rf.worst_relative_shift = std::max(rf.worst_relative_shift, s.relative_shift);
    if (rf.fallback_factorisations <= 3)
      std::fprintf(stderr, "densus: warning: %s %s\n", where.c_str(), factorisation_fallback(s).c_str());
  }
  update_pore_vertices(v);
  const std::span<const int32_t> order = f.flow->build_order();  // saved in the restart: the same factor after one
  f.build_order.assign(order.begin(), order.end());
  // Stop with the cause rather than an overlap or a runaway later (flow/network_checks.hpp).
  const DragStiffness d =
      drag_stiffness(f.flow->network(), f.pore_vertices, v.get<P::mass>(), v.get<P::body>(), clock.dt);
  f.max_dt_D = d.max_dt_D;
  if (f.max_dt_D > drag_stiffness_limit)
    throw RunError("shear step " + std::to_string(clock.step) + ": the DEM-PFV drag on particle " +
                   std::to_string(v.get<P::id>()[d.worst]) + " is too stiff for the explicit step (dt D_fluid = " +
                   std::to_string(f.max_dt_D) + " > " + std::to_string(drag_stiffness_limit) +
                   ", nearly closed pores): lower time.step_factor (dt scales it linearly) or raise "
                   "fluid.conductance_floor");
  const PoreNetwork& net = f.flow->network();
  v.get<P::f_fluid>().assign(v.get<P::pos>().size(), Vec3{});
  v.get<key::fluid::pressure>().assign(net.size(), 0.0);
  v.get<key::fluid::volume>().assign(net.size(), 0.0);
}

// The lagged build on its own thread when the run has another one (PoreFlow::start_rebuild then runs the
// step's loops on the calling thread alone until the build is done, so the two do not share a core).
void start(const Settings& set, Net v) {
  const auto next = v.get<key::fluid::next_network>();
  const IdInputs in = id_inputs(v, next.pos);
  v.get<key::fluid::network>().flow->start_rebuild(v.get<key::box>(), in.pos, in.radius, next.y[0], next.y[1],
                                                   flow_params(set), worker_count() > 1);
}

}  // namespace

// The pore network (and the lubrication edges taken from its mesh) is kept across pair-list rebuilds until
// its own criterion fires.
bool kept_network(const Settings& set, Phase phase) {
  return set.fluid_coupling && set.flow_rebuild_edges && phase == Phase::shear;
}

namespace {
// What is due this step (the network exists): "displacement" mode builds with the pair list; "edges" mode
// by its own criterion, starting a lagged build at once, else building on a step the pair list is due.
NetworkAction network_action(const Settings& set, Net v) {
  const auto clock = v.get<key::clock>();
  const auto next = v.get<key::fluid::next_network>();
  if (!kept_network(set, clock.phase)) return rebuild_due(set, v) ? NetworkAction::build : NetworkAction::keep;
  if (next.step >= 0) return clock.step >= next.step ? NetworkAction::adopt : NetworkAction::keep;
  if (!network_due(set, v)) return NetworkAction::keep;
  if (set.flow_rebuild_lag > 0) return NetworkAction::start;
  return rebuild_due(set, v) ? NetworkAction::build : NetworkAction::keep;
}
}  // namespace

namespace {
// The network from the current positions and plates, or from given build inputs (a restart rebuilds the
// network it saved).
void rebuild_pore_flow(const Settings& set, Net v, RunRecord& rec, const std::vector<Vec3>* build_pos = nullptr,
                       const double* build_y = nullptr, const std::vector<int32_t>* order = nullptr) {
  // The network follows the particles from the build positions (flow/pore_network.hpp vertex_positions).
  const auto f = v.get<key::fluid::network>();
  const auto& plates = v.get<key::plates>();
  if (!f.flow) f.flow = std::make_shared<PoreFlow>();
  if (build_pos) {
    if (build_pos != &f.build_pos) f.build_pos = *build_pos;
    f.build_y[0] = build_y[0];
    f.build_y[1] = build_y[1];
  } else {
    f.build_pos = v.get<P::pos>();
    f.build_y[0] = plates[0].y;
    f.build_y[1] = plates[1].y;
  }
  const IdInputs in = id_inputs(v, f.build_pos);
  f.flow->rebuild(v.get<key::box>(), in.pos, in.radius, f.build_y[0], f.build_y[1], flow_params(set), order);
  to_current_order(v);
  use_build(set, v, rec);
}

// A lagged build, adopted at step + L (fluid.rebuild_lag), from the positions predicted for that step,
// x + L dt v and the plates' y + L dt v_y (fluid.rebuild_predict), or from the current ones. The prediction
// carries the shear and the plates' motion over the lag, which the current positions miss by L steps: the
// adopted network fits the packing it serves, and the edge criterion, measured from its build positions,
// counts only what the prediction missed (O((L dt)^2 |a|) and the velocities' decorrelation over the lag).
// N = 1000, lag 50, the mean edge change at adoption in mean radii: 0.018 against 0.19 with lubrication
// (18 builds in 2000 steps against 32); 0.30 against 0.34 with contacts alone, whose velocities decorrelate
// within the lag (bench/results/pore_flow.md).
void start_pore_flow(const Settings& set, Net v) {
  const auto next = v.get<key::fluid::next_network>();
  const auto& plates = v.get<key::plates>();
  const auto clock = v.get<key::clock>();
  const double ahead = set.flow_rebuild_predict ? double(set.flow_rebuild_lag) * clock.dt : 0.0;
  const auto& pos = v.get<P::pos>();
  const auto& vel = v.get<P::vel>();
  next.pos = pos;
  for (int b = 0; b < 2; ++b) next.y[b] = plates[b].y;
  if (ahead > 0) {
    for (int b = 0; b < 2; ++b) next.y[b] += ahead * plates[b].vel.y;
    // A sphere's centre stays between the predicted plates (the triangulation's plates are spheres around
    // them): only a velocity far beyond the shear's could carry it out, and the guards stop such a run.
    for (std::size_t k = 0; k < pos.size(); ++k) {
      next.pos[k] += ahead * vel[k];
      next.pos[k].y = std::clamp(next.pos[k].y, next.y[0], next.y[1]);
    }
  }
  next.step = clock.step + set.flow_rebuild_lag;
  start(set, v);
}

// A lagged network adopted with its edges already changed past the rebuild criterion is staler than the
// criterion allows (the next build starts at once, but this one serves the next L steps): said once in the log
// and listed in summary.json run_warnings (ecs/components/run_warnings.hpp), with what to change. Without
// lubrication the velocities decorrelate within a lag of 50 (contacts + flow at N = 1000: 0.30 mean radii
// against 0.2).
void warn_stale(const Settings& set, Net v, double stale) {
  const double level = 2 * set.tri_rebuild_displacement;
  if (!(stale > level)) return;
  RunHealth& h = v.get<key::health>();
  if (h.recorded("stale_network")) return;  // said once
  const auto clock = v.get<key::clock>();
  RunWarning x;
  x.kind = "stale_network";
  x.phase = "shear";  // lagged builds run in the shear phase only
  x.step = clock.step;
  x.value = stale;
  x.level = level;
  std::ostringstream m;
  m.precision(3);
  m << "shear step " << clock.step << ": the lagged pore network adopted now has pore edges changed by " << stale
    << " mean radii since its build, above the rebuild criterion's " << level
    << " (2 lubrication.rebuild_displacement): it is staler than the criterion allows for the next "
    << set.flow_rebuild_lag << " steps; lower fluid.rebuild_lag"
    << (set.flow_rebuild_predict ? "" : " or set fluid.rebuild_predict = true");
  x.message = m.str();
  h.warnings.push_back(std::move(x));
}

// The lagged build replaces the current network (waiting for it if its thread has not finished).
void adopt_pore_flow(const Settings& set, Net v, RunRecord& rec) {
  const auto f = v.get<key::fluid::network>();
  const auto next = v.get<key::fluid::next_network>();
  const auto t0 = std::chrono::steady_clock::now();
  f.flow->adopt_rebuild();
  rec.flow.seconds_wait += since(t0);
  to_current_order(v);
  f.build_pos.swap(next.pos);
  f.build_y[0] = next.y[0];
  f.build_y[1] = next.y[1];
  next.pos.clear();
  next.step = -1;
  use_build(set, v, rec);
  const double stale = f.flow->edge_change(v.get<P::pos>()) / set.radius_mean;
  ++rec.flow.adoptions;
  rec.flow.adoption_edge_change_sum += stale;
  rec.flow.adoption_edge_change_max = std::max(rec.flow.adoption_edge_change_max, stale);
  warn_stale(set, v, stale);
}

// A restart keeps the network's build inputs (and those of a lagged build under way), not the network:
// rebuild it from them (same mesh, same factor) when it is missing.
void restore_pore_flow(const Settings& set, Net v, RunRecord& rec) {
  const auto f = v.get<key::fluid::network>();
  const auto next = v.get<key::fluid::next_network>();
  const std::size_t n = v.get<P::pos>().size();
  if (f.flow || !set.fluid_coupling || v.get<key::clock>().phase != Phase::shear) return;
  if (f.build_pos.size() == n) {
    rebuild_pore_flow(set, v, rec, &f.build_pos, f.build_y, &f.build_order);
  } else {
    rebuild_pore_flow(set, v, rec);
  }
  if (next.step >= 0 && next.pos.size() == n) start(set, v);
}

}  // namespace

void update_pore_network(const Settings& set, PoreNetworkView v, RunRecord& rec) {
  auto& action = v.get<key::fluid::mesh_action>();
  const auto f = v.get<key::fluid::network>();
  const auto clock = v.get<key::clock>();
  action = NetworkAction::keep;
  if (!set.fluid_coupling || clock.phase != Phase::shear) return;
  const auto t0 = std::chrono::steady_clock::now();
  if (!f.flow) {
    // The first network of the shear (built now, and the pair list with it), or a restart's (rebuilt from
    // the inputs it saved, with the pair list it saved; then what is due this step).
    const bool saved = f.build_pos.size() == v.get<P::pos>().size();
    restore_pore_flow(set, v, rec);
    if (!saved) {
      action = NetworkAction::build;
      ++rec.triangulation_builds;
      rec.triangulation_seconds += since(t0);
      return;
    }
  }
  action = network_action(set, v);
  if (action == NetworkAction::build) rebuild_pore_flow(set, v, rec);
  if (action == NetworkAction::start) start_pore_flow(set, v);
  if (action == NetworkAction::adopt) adopt_pore_flow(set, v, rec);
  if (action == NetworkAction::build || action == NetworkAction::adopt) ++rec.triangulation_builds;
  if (action != NetworkAction::keep) rec.triangulation_seconds += since(t0);
}

void renumber_pore_flow(RenumberView v, std::span<const uint32_t> order) {
  const auto f = v.get<key::fluid::network>();
  if (!f.flow) return;
  f.flow->permute_particles(order);
  update_pore_vertices(v);
}

}  // namespace densus
