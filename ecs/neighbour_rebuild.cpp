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

void rebuild_neighbours(const Settings& set, World& w, RunRecord& rec) {
  // In a coupled shear the pore_network system has acted first (ecs/pore_flow_build.hpp): the pair list
  // takes the lubrication edges of the network's mesh. A kept network (fluid.rebuild = "edges") that was not
  // rebuilt or started this step holds the particle indices as they are: no reorder then.
  const bool coupled = set.fluid_coupling && w.phase == Phase::shear;
  const bool keep = kept_network(set, w) &&
                    (w.fluid.action == NetworkAction::keep || w.fluid.action == NetworkAction::adopt);
  // Space-filling-curve order first (cells of one mean diameter), so the new list and the triangulation
  // are built on the new indices; the old pair state is remapped onto them for the carry-over, and the
  // network renumbered with the particles.
  if (set.reorder && !keep) {
    const std::vector<uint32_t> order = space_order(w, 2 * set.radius_mean);
    if (!order.empty()) {
      reorder_world(w, order);
      if (coupled) renumber_pore_flow(w, order);
    }
  }
  auto cand = find_pairs(w.box, w.p.pos, w.p.radius, pair_range(set), set.skin * set.radius_mean);
  std::vector<uint8_t> edge;
  // Confinement is dry: no triangulation until the shear starts (begin_shear rebuilds).
  const bool triangulate = meshed(set) && w.phase == Phase::shear;
  if (triangulate) {
    const auto t0 = std::chrono::steady_clock::now();
    TriangulationEdges tri;
    if (set.fluid_coupling) {  // one kept triangulation serves the pores and the lubrication edges
      if (set.triangulation) tri = mesh_edges(w.fluid.flow->mesh());
    } else {
      if (!w.mesh) w.mesh = std::make_shared<Triangulation>();
      w.mesh->build(w.box, w.p.pos, w.p.radius, w.plates[0].y, w.plates[1].y);
      tri = mesh_edges(w.mesh->mesh());
      ++rec.triangulation_builds;
    }
    if (set.triangulation) merge_pair_lists(cand.i, cand.j, tri.i, tri.j, edge);
    rec.triangulation_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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

bool rebuild_due(const Settings& set, const World& w) {
  if (w.ref_pos.size() != w.p.size()) return true;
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
