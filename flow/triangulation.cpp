#include "flow/triangulation.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Spatial_sort_traits_adapter_3.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>

#include <algorithm>
#include <numeric>
#include <tuple>

namespace densus {
namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb0 = CGAL::Regular_triangulation_vertex_base_3<K>;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<int32_t, K, Vb0>;  // info: index of the point
using Cb0 = CGAL::Regular_triangulation_cell_base_3<K>;
using Cb = CGAL::Triangulation_cell_base_with_info_3<int32_t, K, Cb0>;  // info: finite cell index or -1
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using Rt = CGAL::Regular_triangulation_3<K, Tds>;
using WP = K::Weighted_point_3;
using P = K::Point_3;
// Plate sphere radius in box lengths. Its sagitta L^2 / 2R makes the plate's star depend on where the box
// sits relative to the sphere's centre; at 1e3 (sagitta 5e-4 L) translated packings flipped plate cells,
// at 1e6 none was seen. The exact predicates keep such magnitudes safe; the geometry uses the planes.
constexpr double kPlateRadius = 1e6;

// The periodic identity of a vertex as one ordered integer: (particle, sx, sz, sy) in lexicographic order,
// plates after all particles (shifts lie in [-4, 4]).
uint64_t vertex_order(const TriMesh& m, std::size_t v) {
  const int64_t p = m.vertex_particle[v];
  const uint64_t q = uint64_t(p >= 0 ? p : int64_t(m.particles) - p);
  return q * 729 + uint64_t(m.vertex_sx[v] + 4) * 81 + uint64_t(m.vertex_sz[v] + 4) * 9 + uint64_t(m.vertex_sy[v] + 4);
}

// Open-addressing table from a cell's periodic key to the real cell holding it (each real pore's key is
// unique). Replaces a sort of every cell's key: a third of the build's own instructions went there.
class TwinTable {
 public:
  using Key = std::array<uint64_t, 4>;
  void reset(std::size_t n) {
    std::size_t cap = 16;
    while (cap < 2 * n) cap *= 2;
    slot_.assign(cap, -1);
  }
  void insert(const std::vector<Key>& keys, int32_t c) {
    for (std::size_t s = hash(keys[std::size_t(c)]);; ++s) {
      int32_t& e = slot_[s & (slot_.size() - 1)];
      if (e < 0) return void(e = c);
    }
  }
  int32_t find(const std::vector<Key>& keys, const Key& k) const {
    for (std::size_t s = hash(k);; ++s) {
      const int32_t e = slot_[s & (slot_.size() - 1)];
      if (e < 0 || keys[std::size_t(e)] == k) return e;
    }
  }

 private:
  static std::size_t hash(const Key& k) {
    uint64_t x = 0x9e3779b97f4a7c15ull;
    for (uint64_t v : k) x = (x ^ v) * 0xff51afd7ed558ccdull, x ^= x >> 32;
    return std::size_t(x);
  }
  std::vector<int32_t> slot_;
};

// Fills cell_twin / cell_sx / cell_sz / real_cells. The key of a cell is its sorted vertex identities with
// the shifts taken relative to the smallest one: all images of one pore share it, and the smallest vertex's
// shift is the image's offset from the real pore (whose smallest vertex has shift zero).
void find_twins(TriMesh& m, std::vector<uint64_t>& order, std::vector<TwinTable::Key>& keys, TwinTable& table) {
  const std::size_t nc = m.cell_vertex.size(), nv = m.vertex_particle.size();
  order.resize(nv);
  for (std::size_t v = 0; v < nv; ++v) order[v] = vertex_order(m, v);
  keys.resize(nc);
  m.cell_sx.resize(nc);
  m.cell_sz.resize(nc);
  m.cell_sy.resize(nc);
  std::size_t real = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    std::array<uint32_t, 4> v;
    for (int j = 0; j < 4; ++j) v[std::size_t(j)] = uint32_t(m.cell_vertex[c][std::size_t(j)]);
    std::sort(v.begin(), v.end(), [&](uint32_t a, uint32_t b) { return order[a] < order[b]; });
    const int sx = m.vertex_sx[v[0]], sz = m.vertex_sz[v[0]], sy = m.vertex_sy[v[0]];
    m.cell_sx[c] = int8_t(sx);
    m.cell_sz[c] = int8_t(sz);
    m.cell_sy[c] = int8_t(sy);
    real += sx == 0 && sz == 0 && sy == 0;
    for (int j = 0; j < 4; ++j) {
      const std::size_t u = v[std::size_t(j)];
      const uint64_t p = order[u] / 729;
      // Relative shifts lie in [-4, 4] (Lees-Edwards images' x periods are counted from the sheared image);
      // the plates are the same vertex in every image (no shift).
      keys[c][std::size_t(j)] = p >= m.particles ? p * 729
                                                 : p * 729 + uint64_t(m.vertex_sx[u] - sx + 4) * 81 +
                                                       uint64_t(m.vertex_sy[u] - sy + 4) * 9 +
                                                       uint64_t(m.vertex_sz[u] - sz + 4);
    }
  }
  table.reset(real);
  m.real_cells.clear();
  for (std::size_t c = 0; c < nc; ++c)
    if (m.cell_sx[c] == 0 && m.cell_sz[c] == 0 && m.cell_sy[c] == 0) {
      table.insert(keys, int32_t(c));
      m.real_cells.push_back(int32_t(c));
    }
  m.cell_twin.resize(nc);
  for (std::size_t c = 0; c < nc; ++c) m.cell_twin[c] = table.find(keys, keys[c]);
  m.broken_facets = 0;
  for (int32_t c : m.real_cells)
    for (int32_t nb : m.cell_neighbour[std::size_t(c)]) m.broken_facets += nb < 0 || m.cell_twin[std::size_t(nb)] < 0;
}
}  // namespace

// The CGAL triangulation and the build's scratch arrays, kept between rebuilds (a rebuild every few tens of
// steps otherwise paid for fresh pages: the kernel's page faults were 8 % of a build's time).
struct Triangulation::Impl {
  Rt rt;
  std::vector<WP> pts;
  std::vector<P> bare;
  std::vector<std::size_t> order;
  std::vector<uint64_t> vertex_order;
  std::vector<TwinTable::Key> keys;
  TwinTable table;
};

Triangulation::Triangulation() : impl_(std::make_unique<Impl>()) {}
Triangulation::~Triangulation() = default;
Triangulation::Triangulation(Triangulation&&) noexcept = default;
Triangulation& Triangulation::operator=(Triangulation&&) noexcept = default;

void Triangulation::build(const Box& box, std::span<const Vec3> pos, std::span<const double> radius, double y_bottom,
                          double y_top) {
  double rmax = 0;
  for (double r : radius) rmax = std::max(rmax, r);
  // Images within `margin` of a periodic face close the mesh. The star of every cell next to a real one
  // must be the periodic one, which is checked (every facet of a real pore has a real twin across);
  // a loose packing whose pores reach further gets a wider margin (up to half the box).
  const double widest = 0.5 * std::min(box.Lx, box.sheared() ? std::min(box.Lz, box.Ly) : box.Lz);
  double margin = std::min(4.5 * rmax, widest);
  for (;;) {
    build_with_margin(box, pos, radius, y_bottom, y_top, margin);
    if (mesh_.broken_facets == 0 || margin >= widest) break;
    margin = std::min(1.5 * margin, widest);
  }
}

void Triangulation::build_with_margin(const Box& box, std::span<const Vec3> pos, std::span<const double> radius,
                                      double y_bottom, double y_top, double margin) {
  const std::size_t n = pos.size();
  TriMesh& m = mesh_;
  for (auto* v : {&m.vertex_particle, &m.cell_twin, &m.real_cells}) v->clear();
  for (auto* v : {&m.vertex_sx, &m.vertex_sz, &m.vertex_sy, &m.cell_sx, &m.cell_sz, &m.cell_sy}) v->clear();
  m.vertex_pos.clear();
  m.cell_vertex.clear();
  m.cell_neighbour.clear();
  m.hidden = m.broken_facets = 0;
  m.box = box;
  m.y_bottom = y_bottom;
  m.y_top = y_top;
  m.particles = n;
  m.margin = margin;
  std::vector<WP>& pts = impl_->pts;
  pts.clear();
  pts.reserve(n * 2 + 2);
  auto add = [&](Vec3 p, double w, int32_t particle, int sx, int sz, int sy = 0) {
    pts.emplace_back(P(p.x, p.y, p.z), w);
    m.vertex_pos.push_back(p);
    m.vertex_particle.push_back(particle);
    m.vertex_sx.push_back(int8_t(sx));
    m.vertex_sz.push_back(int8_t(sz));
    m.vertex_sy.push_back(int8_t(sy));
  };
  if (box.sheared()) {
    // Lees-Edwards: the images across y are those of the sheared lattice, at (sx Lx + sy le_offset, sy Ly,
    // sz Lz); with them all around, no plate closes the mesh (the hull lies in the images' margin).
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 p = box.wrap(pos[k]);
      const double w = radius[k] * radius[k];
      for (int sy = -1; sy <= 1; ++sy) {
        const double y = p.y + sy * box.Ly, x0 = p.x + sy * box.le_offset;
        if (sy != 0 && !(y > -margin && y < box.Ly + margin)) continue;
        for (int sx = -2; sx <= 2; ++sx)
          for (int sz = -1; sz <= 1; ++sz) {
            const double x = x0 + sx * box.Lx, z = p.z + sz * box.Lz;
            const bool near = x > -margin && x < box.Lx + margin && z > -margin && z < box.Lz + margin;
            if ((sx == 0 && sz == 0 && sy == 0) || near) add({x, y, z}, w, int32_t(k), sx, sz, sy);
          }
      }
    }
  }
  for (std::size_t k = 0; k < n && !box.sheared(); ++k) {
    const Vec3 p = box.wrap(pos[k]);
    const double w = radius[k] * radius[k];
    for (int sx = -1; sx <= 1; ++sx)
      for (int sz = -1; sz <= 1; ++sz) {
        const double x = p.x + sx * box.Lx, z = p.z + sz * box.Lz;
        const bool near = x > -margin && x < box.Lx + margin && z > -margin && z < box.Lz + margin;
        if ((sx == 0 && sz == 0) || near) add({x, p.y, z}, w, int32_t(k), sx, sz);
      }
  }
  // Plates: spheres of radius R >> L touching the plate planes from outside. Only their combinatorics is
  // used: the pore network works with the exact planes.
  const double R = kPlateRadius * std::max(box.Lx, box.Lz);
  if (!box.sheared()) {
    add({0.5 * box.Lx, y_bottom - R, 0.5 * box.Lz}, R * R, kBottomPlate, 0, 0);
    add({0.5 * box.Lx, y_top + R, 0.5 * box.Lz}, R * R, kTopPlate, 0, 0);
  }

  // Spatial sort (Hilbert order) of the point indices, then insertion located from the last cell.
  std::vector<P>& bare = impl_->bare;
  bare.clear();
  for (const auto& wp : pts) bare.push_back(wp.point());
  std::vector<std::size_t>& order = impl_->order;
  order.resize(pts.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  using Pmap = CGAL::Pointer_property_map<P>::const_type;
  CGAL::spatial_sort(order.begin(), order.end(),
                     CGAL::Spatial_sort_traits_adapter_3<K, Pmap>(CGAL::make_property_map(std::as_const(bare))));
  Rt& rt = impl_->rt;
  rt.clear();
  Rt::Cell_handle hint;
  for (std::size_t q : order) {
    const auto v = rt.insert(pts[q], hint);
    if (v != Rt::Vertex_handle()) {
      v->info() = int32_t(q);
      hint = v->cell();
    }
  }
  m.hidden = pts.size() - rt.number_of_vertices();

  int32_t nc = 0;
  for (auto c = rt.all_cells_begin(); c != rt.all_cells_end(); ++c) c->info() = rt.is_infinite(c) ? -1 : nc++;
  m.cell_vertex.resize(std::size_t(nc));
  m.cell_neighbour.resize(std::size_t(nc));
  for (auto c = rt.finite_cells_begin(); c != rt.finite_cells_end(); ++c) {
    const auto id = std::size_t(c->info());
    for (int j = 0; j < 4; ++j) {
      m.cell_vertex[id][std::size_t(j)] = c->vertex(j)->info();
      m.cell_neighbour[id][std::size_t(j)] = c->neighbor(j)->info();
    }
  }
  find_twins(m, impl_->vertex_order, impl_->keys, impl_->table);
}

TriangulationEdges mesh_edges(const TriMesh& m) {
  TriangulationEdges out;
  out.vertices = m.vertex_particle.size();
  // Every edge of a finite cell with at least one real sphere end: exactly the finite adjacency of the
  // real vertices. Image-image edges are never needed (and near the outer hull not periodic). An edge is
  // met once per cell around it (about 5), so the visits are bucketed by their smaller particle (a counting
  // sort) and each short bucket sorted and made unique: the same sorted list as one sort of every visit,
  // which cost as much as a fifth of the build.
  const std::size_t n = m.particles;
  std::vector<uint32_t> start(n + 2, 0), visit;
  auto each_edge = [&](auto&& f) {
    for (const auto& cv : m.cell_vertex)
      for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b) {
          const auto va = std::size_t(cv[std::size_t(a)]), vb = std::size_t(cv[std::size_t(b)]);
          const int32_t pa = m.vertex_particle[va], pb = m.vertex_particle[vb];
          if (pa < 0 || pb < 0) continue;  // sphere-plate edges: the glued layers carry the plates
          const bool ra = m.vertex_sx[va] == 0 && m.vertex_sz[va] == 0 && m.vertex_sy[va] == 0;
          const bool rb = m.vertex_sx[vb] == 0 && m.vertex_sz[vb] == 0 && m.vertex_sy[vb] == 0;
          if (!ra && !rb) continue;
          if (pa == pb) continue;  // a sphere and its own image (tiny boxes)
          f(uint32_t(std::min(pa, pb)), uint32_t(std::max(pa, pb)));
        }
  };
  each_edge([&](uint32_t a, uint32_t) { ++start[a + 2]; });
  for (std::size_t k = 2; k < n + 2; ++k) start[k] += start[k - 1];
  visit.resize(start[n + 1]);
  each_edge([&](uint32_t a, uint32_t b) { visit[start[a + 1]++] = b; });
  out.i.reserve(visit.size() / 4);
  out.j.reserve(visit.size() / 4);
  for (std::size_t a = 0; a < n; ++a) {
    const auto first = visit.begin() + start[a], last = visit.begin() + start[a + 1];
    std::sort(first, last);
    for (auto q = first; q != last; ++q)
      if (q == first || *q != *(q - 1)) {
        out.i.push_back(uint32_t(a));
        out.j.push_back(*q);
      }
  }
  return out;
}

TriangulationEdges triangulation_edges(const Box& box, std::span<const Vec3> pos, std::span<const double> radius,
                                       double y_bottom, double y_top) {
  Triangulation t;
  t.build(box, pos, radius, y_bottom, y_top);
  return mesh_edges(t.mesh());
}

}  // namespace densus
