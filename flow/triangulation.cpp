#include "flow/triangulation.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>

namespace densus {
namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb0 = CGAL::Regular_triangulation_vertex_base_3<K>;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<int64_t, K, Vb0>;
using Cb = CGAL::Regular_triangulation_cell_base_3<K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using Rt = CGAL::Regular_triangulation_3<K, Tds>;
using WP = K::Weighted_point_3;
using P = K::Point_3;

// info = particle index + n * image (image 0 is the real sphere); plates are -1 and -2.
}  // namespace

TriangulationEdges triangulation_edges(const Box& box, std::span<const Vec3> pos, std::span<const double> radius,
                                       double y_bottom, double y_top) {
  const int64_t n = int64_t(pos.size());
  double rmax = 0;
  for (double r : radius) rmax = std::max(rmax, r);
  // Images within this distance of a periodic face: several diameters, so that the star of every real
  // sphere is the one of the periodic triangulation.
  const double margin = std::min(4 * rmax, 0.5 * std::min(box.Lx, box.Lz));
  std::vector<std::pair<WP, int64_t>> pts;
  pts.reserve(std::size_t(n) * 2 + 2);
  for (int64_t k = 0; k < n; ++k) {
    const Vec3 p = box.wrap(pos[k]);
    const double w = radius[k] * radius[k];
    int image = 0;
    for (int sx = -1; sx <= 1; ++sx)
      for (int sz = -1; sz <= 1; ++sz) {
        const double x = p.x + sx * box.Lx, z = p.z + sz * box.Lz;
        const bool near = x > -margin && x < box.Lx + margin && z > -margin && z < box.Lz + margin;
        if (sx == 0 && sz == 0)
          pts.push_back({WP(P(x, p.y, z), w), k});
        else if (near)
          pts.push_back({WP(P(x, p.y, z), w), k + n * (++image)});
      }
  }
  // Plates: spheres of radius R >> L touching the plate planes from outside (sagitta L^2 / 2R ~ L/2000).
  const double R = 1000 * std::max(box.Lx, box.Lz);
  pts.push_back({WP(P(0.5 * box.Lx, y_bottom - R, 0.5 * box.Lz), R * R), -1});
  pts.push_back({WP(P(0.5 * box.Lx, y_top + R, 0.5 * box.Lz), R * R), -2});

  Rt rt(pts.begin(), pts.end());
  TriangulationEdges out;
  out.vertices = pts.size();
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  edges.reserve(std::size_t(n) * 8);
  // The edges that touch a real sphere, from the adjacency of the real vertices (cheaper than CGAL's
  // edge iterator, which walks cells to report each edge once). Image-image edges are never needed.
  std::vector<Rt::Vertex_handle> adjacent;
  for (auto v = rt.finite_vertices_begin(); v != rt.finite_vertices_end(); ++v) {
    const int64_t a = v->info();
    if (a < 0 || a >= n) continue;
    adjacent.clear();
    rt.finite_adjacent_vertices(v, std::back_inserter(adjacent));
    for (const auto& u : adjacent) {
      const int64_t b = u->info();
      if (b < 0) continue;           // sphere-plate edges: the glued layers carry the plates
      if (b < n && b < a) continue;  // a real-real edge is reported from its lower end
      const uint32_t pa = uint32_t(a), pb = uint32_t(b % n);
      if (pa == pb) continue;  // a sphere and its own image (tiny boxes)
      edges.emplace_back(std::min(pa, pb), std::max(pa, pb));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  out.i.reserve(edges.size());
  out.j.reserve(edges.size());
  for (const auto& [a, b] : edges) {
    out.i.push_back(a);
    out.j.push_back(b);
  }
  return out;
}

}  // namespace densus
