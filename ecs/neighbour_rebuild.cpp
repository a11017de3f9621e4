#include "ecs/neighbour_rebuild.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "ecs/particle_order.hpp"
#include "ecs/run_error.hpp"
#include "flow/pore_flow.hpp"
#include "flow/triangulation.hpp"
#include "kernels/cell_list.hpp"

namespace densus {

// Pairs are listed while |l| < (a_i + a_j) * range + skin: contacts act from h < eps, the lubrication
// cut-off (if any) from h < cutoff a.
double pair_range(const Settings& set) { return 1 + 0.5 * std::max(set.contact.roughness, set.lub.cutoff); }

namespace {
// fluid.rebuild = "edges": the pore network (and the lubrication edges taken from its mesh) is kept across
// pair-list rebuilds until its own criterion fires.
bool kept_network(const Settings& set, const World& w) {
  return set.fluid_coupling && set.flow_rebuild_edges && w.phase == Phase::shear;
}

// The kept network is stale when a pore edge between two spheres changed by more than twice the rebuild
// displacement (the relative displacement the per-sphere tolerance allows); lubrication.rebuild_interval
// does not apply (the restart does not keep the build's step).
// This measures the mesh's own distortion, affine shear included, where the Verlet bound on the pair list
// (2 max|non-affine displacement| + strain * reach) over-estimates it: the pair list needs a bound over
// every pair within reach, the network only its edges. Depends only on the build inputs and the current
// positions, so a restart (which rebuilds the same network) decides the same.
bool network_due(const Settings& set, const World& w) {
  if (!w.fluid.flow) return true;
  return w.fluid.flow->edge_change(w.p.pos) > 2 * set.tri_rebuild_displacement * set.radius_mean;
}

// The plates' normal displacement since the build, read off one glued sphere of each (they move with their
// plate exactly: kernels/integrate.cpp), as y -> y + dy0 + eps (y - y0) on the reference positions; none
// without glued spheres. A function of the positions and the reference alone, so a restart decides the same.
void plate_normal_motion(const World& w, AffineMotion& a) {
  std::size_t glued[2] = {w.p.size(), w.p.size()};
  for (std::size_t k = 0; k < w.p.size() && (glued[0] == w.p.size() || glued[1] == w.p.size()); ++k)
    if (w.p.body[k] != uint8_t(Body::free) && glued[w.p.body[k] - 1] == w.p.size()) glued[w.p.body[k] - 1] = k;
  if (glued[0] == w.p.size() || glued[1] == w.p.size()) return;
  const double dy_bottom = w.p.pos[glued[0]].y - w.ref_pos[glued[0]].y;
  const double dy_top = w.p.pos[glued[1]].y - w.ref_pos[glued[1]].y;
  const double y_bottom = w.plates[0].y - dy_bottom, y_top = w.plates[1].y - dy_top;  // at the build
  if (!(y_top > y_bottom)) return;
  a.dy0 = dy_bottom;
  a.y0 = y_bottom;
  a.eps = (dy_top - dy_bottom) / (y_top - y_bottom);
}
}  // namespace

void restore_pore_flow(const Settings& set, World& w) {
  Fluid& f = w.fluid;
  if (f.flow || !set.fluid_coupling || w.phase != Phase::shear) return;
  if (f.build_pos.size() == w.p.size())
    rebuild_pore_flow(set, w, &f.build_pos, f.build_y);
  else
    rebuild_pore_flow(set, w);
}

void rebuild_neighbours(const Settings& set, World& w) {
  // A kept network (fluid.rebuild = "edges") is rebuilt only when its own criterion says so; the pair
  // list is rebuilt alone otherwise, with the kept mesh's edges (and without reordering: the mesh holds the
  // particle indices).
  const bool keep = kept_network(set, w) && !network_due(set, w);
  // Space-filling-curve order first (cells of one mean diameter), so the new list and the triangulation
  // are built on the new indices; the old pair state is remapped onto them for the carry-over.
  if (set.reorder && !keep) {
    const std::vector<uint32_t> order = space_order(w, 2 * set.radius_mean);
    if (!order.empty()) reorder_world(w, order);
  }
  auto cand = find_pairs(w.box, w.p.pos, w.p.radius, pair_range(set), set.skin * set.radius_mean);
  std::vector<uint8_t> edge;
  // Confinement is dry: no triangulation until the shear starts (begin_shear rebuilds).
  const bool triangulate = meshed(set) && w.phase == Phase::shear;
  if (triangulate) {
    const auto t0 = std::chrono::steady_clock::now();
    TriangulationEdges tri;
    if (set.fluid_coupling) {  // one kept triangulation serves the pores and the lubrication edges
      if (!keep) rebuild_pore_flow(set, w);
      if (set.triangulation) tri = mesh_edges(w.fluid.flow->mesh());
    } else {
      if (!w.mesh) w.mesh = std::make_shared<Triangulation>();
      w.mesh->build(w.box, w.p.pos, w.p.radius, w.plates[0].y, w.plates[1].y);
      tri = mesh_edges(w.mesh->mesh());
    }
    if (set.triangulation) merge_pair_lists(cand.i, cand.j, tri.i, tri.j, edge);
    w.triangulation_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!keep) ++w.triangulation_builds;
  }
  w.pairs.lubricated = set.lubrication;
  rebuild_pairs(w.pairs, std::move(cand.i), std::move(cand.j));
  if (set.lubrication) {
    if (triangulate && set.triangulation)
      w.pairs.edge = std::move(edge);
    else if (set.triangulation)
      std::fill(w.pairs.edge.begin(), w.pairs.edge.end(), uint8_t(0));
    else
      std::fill(w.pairs.edge.begin(), w.pairs.edge.end(), uint8_t(1));
  }
  w.index.build(w.pairs.i, w.pairs.j, w.p.size());
  w.ref_pos = w.p.pos;
  w.ref_box = w.box;
  w.ref_step = w.step;
  w.ref_strain = w.strain;
  ++w.neighbour_builds;
}

void rebuild_pore_flow(const Settings& set, World& w, const std::vector<Vec3>* build_pos, const double* build_y) {
  // The network follows the particles from the build positions (flow/pore_network.hpp vertex_positions).
  Fluid& f = w.fluid;
  if (!f.flow) f.flow = std::make_shared<PoreFlow>();
  FlowParams fp = set.flow;
  fp.viscosity = set.viscosity;
  if (build_pos) {
    f.build_pos = *build_pos;
    f.build_y[0] = build_y[0];
    f.build_y[1] = build_y[1];
  } else {
    f.build_pos = w.p.pos;
    f.build_y[0] = w.plates[0].y;
    f.build_y[1] = w.plates[1].y;
  }
  f.flow->rebuild(w.box, f.build_pos, w.p.radius, f.build_y[0], f.build_y[1], fp);
  const FlowBuildReport& r = f.flow->report();
  f.seconds_triangulation += r.seconds_triangulation;
  f.seconds_network += r.seconds_network;
  f.seconds_factorisation += r.seconds_factorisation;
  ++f.builds;
  f.force.assign(w.p.size(), Vec3{});
  const PoreNetwork& net = f.flow->network();
  f.pore_vertices.resize(4 * net.size());
  for (std::size_t r = 0; r < net.size(); ++r)
    for (std::size_t k = 0; k < 4; ++k)
      f.pore_vertices[4 * r + k] = f.flow->mesh().vertex_particle[std::size_t(net.vertex[r][k])];
  // Drag rate of each sphere from its pores, each treated as closed but for its own throats:
  // a pore's pressure answers a unit vertex velocity u with p = u . v / sum K, whose force is u p.
  std::vector<double> ksum(net.size(), 0.0), D(w.p.size(), 0.0);
  for (std::size_t t = 0; t < net.conductance.size(); ++t) {
    ksum[std::size_t(net.throat_a[t])] += net.conductance[t];
    ksum[std::size_t(net.throat_b[t])] += net.conductance[t];
  }
  for (std::size_t r = 0; r < net.size(); ++r)
    for (std::size_t k = 0; k < 4; ++k) {
      const int32_t q = f.pore_vertices[4 * r + k];
      if (q >= 0 && ksum[r] > 0) D[std::size_t(q)] += norm2(net.force_vec[r][k]) / ksum[r];
    }
  f.max_dt_D = 0;
  std::size_t worst = 0;
  for (std::size_t q = 0; q < D.size(); ++q)
    if (w.p.body[q] == uint8_t(Body::free) && w.dt * D[q] / w.p.mass[q] > f.max_dt_D) {
      f.max_dt_D = w.dt * D[q] / w.p.mass[q];
      worst = q;
    }
  // The explicit update of a sphere's drag alone diverges beyond dt D = 2 (v' = v (1 - dt D)), but D here is
  // the sphere's own pores only: neighbours sharing those pores stiffen the coupled drag, and the measured
  // limit on this estimate is about 0.4 (bench/RESULTS.md, stability map II: 0.36 and 0.42 ran, 0.43, 0.84
  // and 1.68 diverged within 10-40 steps). Stop with the cause rather than an overlap or a runaway later.
  constexpr double limit = 0.4;
  if (f.max_dt_D > limit)
    throw RunError("shear step " + std::to_string(w.step) + ": the DEM-PFV drag on particle " +
                   std::to_string(w.p.id[worst]) + " is too stiff for the explicit step (dt D_fluid = " +
                   std::to_string(f.max_dt_D) + " > " + std::to_string(limit) +
                   ", nearly closed pores): lower time.step_factor (dt scales it linearly) or raise "
                   "fluid.conductance_floor");
  f.pressure.assign(net.size(), 0.0);
  f.volume.assign(net.size(), 0.0);
}

bool rebuild_due(const Settings& set, const World& w) {
  if (w.ref_pos.size() != w.p.size()) return true;
  if (kept_network(set, w) && network_due(set, w)) return true;
  double limit = 0.5 * set.skin * set.radius_mean;
  if (meshed(set) && w.phase == Phase::shear && !kept_network(set, w)) {
    limit = std::min(limit, set.tri_rebuild_displacement * set.radius_mean);
    if (set.tri_rebuild_interval > 0 && w.step - w.ref_step >= set.tri_rebuild_interval) return true;
  }
  // Lees-Edwards: a pair across the y faces also moves by the change of the image shift (L_y, servoed, and
  // the x offset) beyond what the sheared displacements of the spheres account for: its relative
  // displacement gets at most `slack` on top of the bound below.
  double slack = 0;
  if (w.box.sheared())
    slack =
        std::abs(w.box.Ly - w.ref_box.Ly) +
        std::abs(Box::image(w.box.le_offset - w.ref_box.le_offset - (w.strain - w.ref_strain) * w.box.Ly, w.box.Lx));
  if (w.phase == Phase::prepare || w.plate_speed == 0)
    return 2 * max_displacement(w.box, w.p.pos, w.ref_pos) + slack > 2 * limit;
  // Under shear, the affine flow moves neighbours apart only by its gradient times (r_j - r_i): a pair list
  // built with skin s stays complete while 2 max|non-affine displacement| + |grad| reach < s (triangle
  // inequality on the relative displacement; it holds for any affine field subtracted, the closer to the
  // flow the later the rebuild), and so does the triangulation's tolerance. The field: the shear along x,
  // and the plates' normal motion along y (the servo's breathing moves the top spheres by the whole change
  // of the gap: 13 % fewer rebuilds on the settling 8000-sphere benchmark stack, bench/RESULTS.md "Neighbour
  // build and large-N order").
  AffineMotion a;
  a.strain = w.strain - w.ref_strain;
  a.y_mid = 0.5 * (w.plates[0].y + w.plates[1].y);
  if (!w.box.sheared()) plate_normal_motion(w, a);
  const double reach = 2 * set.radius_max * pair_range(set) + set.skin * set.radius_mean;
  const double na = max_nonaffine_displacement(w.box, w.p.pos, w.ref_pos, a);
  return 2 * na + std::hypot(a.strain, a.eps) * reach + slack > 2 * limit;
}

}  // namespace densus
