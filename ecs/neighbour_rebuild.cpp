#include "ecs/neighbour_rebuild.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "ecs/particle_order.hpp"
#include "ecs/pore_flow_build.hpp"
#include "flow/pore_flow.hpp"
#include "flow/triangulation.hpp"
#include "kernels/cell_list.hpp"

namespace densus {

// Pairs are listed while |l| < (a_i + a_j) * range + skin: contacts act from h < eps, the lubrication
// cut-off (if any) from h < cutoff a.
double pair_range(const Settings& set) { return 1 + 0.5 * std::max(set.contact.roughness, set.lub.cutoff); }

namespace {
// The plates' normal displacement since the build, read off one glued sphere of each (they move with their
// plate exactly: kernels/integrate.cpp), as y -> y + dy0 + eps (y - y0) on the reference positions; none
// without glued spheres. A function of the positions and the reference alone, so a restart decides the same.
void plate_normal_motion(RebuildDueView v, AffineMotion& a) {
  const auto& body = v.get<key::particles::body>();
  const auto& pos = v.get<key::particles::pos>();
  const auto& ref_pos = v.get<key::neighbour_reference>().pos;
  const auto& plates = v.get<key::plates>();
  const std::size_t n = pos.size();
  std::size_t glued[2] = {n, n};
  for (std::size_t k = 0; k < n && (glued[0] == n || glued[1] == n); ++k)
    if (body[k] != uint8_t(Body::free) && glued[body[k] - 1] == n) glued[body[k] - 1] = k;
  if (glued[0] == n || glued[1] == n) return;
  const double dy_bottom = pos[glued[0]].y - ref_pos[glued[0]].y;
  const double dy_top = pos[glued[1]].y - ref_pos[glued[1]].y;
  const double y_bottom = plates[0].y - dy_bottom, y_top = plates[1].y - dy_top;  // at the build
  if (!(y_top > y_bottom)) return;
  a.dy0 = dy_bottom;
  a.y0 = y_bottom;
  a.eps = (dy_top - dy_bottom) / (y_top - y_bottom);
}
}  // namespace

void rebuild_neighbours(const Settings& set, NeighbourView v, RunRecord& rec) {
  namespace P = key::particles;
  const auto clock = v.get<key::clock>();
  const Box& box = v.get<key::box>();
  const auto& plates = v.get<key::plates>();
  Pairs& pairs = v.get<key::pair_table>();
  // In a coupled shear the pore_network system has acted first (ecs/pore_flow_build.hpp): the pair list
  // takes the lubrication edges of the network's mesh. A kept network (fluid.rebuild = "edges") that was not
  // rebuilt or started this step holds the particle indices as they are: no reorder then.
  const bool coupled = set.fluid_coupling && clock.phase == Phase::shear;
  const bool keep = kept_network(set, clock.phase) && (v.get<key::fluid::mesh_action>() == NetworkAction::keep ||
                                                       v.get<key::fluid::mesh_action>() == NetworkAction::adopt);
  // Space-filling-curve order first (cells of one mean diameter), so the new list and the triangulation
  // are built on the new indices; the old pair state is remapped onto them for the carry-over, and the
  // network renumbered with the particles.
  if (set.reorder && !keep) {
    const std::vector<uint32_t> order = space_order(box, v.get<P::pos>(), 2 * set.radius_mean);
    if (!order.empty()) {
      reorder_world(v, order);
      if (coupled) renumber_pore_flow(v, order);
    }
  }
  const auto& pos = v.get<P::pos>();
  auto cand = find_pairs(box, pos, v.get<P::radius>(), pair_range(set), set.skin * set.radius_mean);
  std::vector<uint8_t> edge;
  // Confinement is dry: no triangulation until the shear starts (begin_shear rebuilds).
  const bool triangulate = meshed(set) && clock.phase == Phase::shear;
  if (triangulate) {
    const auto t0 = std::chrono::steady_clock::now();
    TriangulationEdges tri;
    if (set.fluid_coupling) {  // one kept triangulation serves the pores and the lubrication edges
      if (set.triangulation) tri = mesh_edges(v.get<key::fluid::network>().flow->mesh());
    } else {
      auto& mesh = v.get<key::mesh>();
      if (!mesh) mesh = std::make_shared<Triangulation>();
      mesh->build(box, pos, v.get<P::radius>(), plates[0].y, plates[1].y);
      tri = mesh_edges(mesh->mesh());
      ++rec.triangulation_builds;
    }
    if (set.triangulation) merge_pair_lists(cand.i, cand.j, tri.i, tri.j, edge);
    rec.triangulation_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  pairs.lubricated = set.lubrication;
  rebuild_pairs(pairs, std::move(cand.i), std::move(cand.j));
  if (set.lubrication) {
    if (triangulate && set.triangulation)
      pairs.edge = std::move(edge);
    else if (set.triangulation)
      std::fill(pairs.edge.begin(), pairs.edge.end(), uint8_t(0));
    else
      std::fill(pairs.edge.begin(), pairs.edge.end(), uint8_t(1));
  }
  v.get<key::pairs::index>().build(pairs.i, pairs.j, pos.size());
  const auto ref = v.get<key::neighbour_reference>();
  ref.pos = pos;
  ref.box = box;
  ref.step = clock.step;
  ref.strain = clock.strain;
  ++ref.builds;
}

bool rebuild_due(const Settings& set, RebuildDueView v) {
  const auto clock = v.get<key::clock>();
  const Box& box = v.get<key::box>();
  const auto& plates = v.get<key::plates>();
  const auto& pos = v.get<key::particles::pos>();
  const auto ref = v.get<key::neighbour_reference>();
  if (ref.pos.size() != pos.size()) return true;
  double limit = 0.5 * set.skin * set.radius_mean;
  if (meshed(set) && clock.phase == Phase::shear && !kept_network(set, clock.phase)) {
    limit = std::min(limit, set.tri_rebuild_displacement * set.radius_mean);
    if (set.tri_rebuild_interval > 0 && clock.step - ref.step >= set.tri_rebuild_interval) return true;
  }
  // Lees-Edwards: a pair across the y faces also moves by the change of the image shift (L_y, servoed, and
  // the x offset) beyond what the sheared displacements of the spheres account for: its relative
  // displacement gets at most `slack` on top of the bound below.
  double slack = 0;
  if (box.sheared())
    slack = std::abs(box.Ly - ref.box.Ly) +
            std::abs(Box::image(box.le_offset - ref.box.le_offset - (clock.strain - ref.strain) * box.Ly, box.Lx));
  if (clock.phase == Phase::prepare || clock.plate_speed == 0)
    return 2 * max_displacement(box, pos, ref.pos) + slack > 2 * limit;
  // Under shear, the affine flow moves neighbours apart only by its gradient times (r_j - r_i): a pair list
  // built with skin s stays complete while 2 max|non-affine displacement| + |grad| reach < s (triangle
  // inequality on the relative displacement; it holds for any affine field subtracted, the closer to the
  // flow the later the rebuild), and so does the triangulation's tolerance. The field: the shear along x,
  // and the plates' normal motion along y (the servo's breathing moves the top spheres by the whole change
  // of the gap: 13 % fewer rebuilds on the settling 8000-sphere benchmark stack, bench/RESULTS.md "Neighbour
  // build and large-N order").
  AffineMotion a;
  a.strain = clock.strain - ref.strain;
  a.y_mid = 0.5 * (plates[0].y + plates[1].y);
  if (!box.sheared()) plate_normal_motion(v, a);
  const double reach = 2 * set.radius_max * pair_range(set) + set.skin * set.radius_mean;
  const double na = max_nonaffine_displacement(box, pos, ref.pos, a);
  return 2 * na + std::hypot(a.strain, a.eps) * reach + slack > 2 * limit;
}

}  // namespace densus
