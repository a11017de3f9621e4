// Regular (weighted Delaunay, weights a_k^2) triangulation of the sphere centres in the bi-periodic cell
// (docs/pore_flow.md section 0): periodic images of the spheres near the x and z faces close the mesh, and each
// plate enters as one fictitious sphere of very large radius whose surface lies on the plate plane
// (never periodic in y). The triangulation is kept between rebuilds as plain arrays (TriMesh) for the
// lubrication pair extraction and the pore network. CGAL stays inside triangulation.cpp (pimpl).
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "ecs/components/box.hpp"

namespace densus {

// Vertex particle index of the two plates.
inline constexpr int32_t kBottomPlate = -1, kTopPlate = -2;

// The kept triangulation, CGAL-free. Vertices are the inserted points (real spheres, their images and the
// two plates); a sphere hidden by its neighbours (possible in a regular triangulation) has no cell.
struct TriMesh {
  // Per vertex: particle index (or kBottomPlate / kTopPlate), image shift in periods along x and z (0 for
  // the real sphere and the plates) and position at build time (image positions are the wrapped position
  // plus the shift times the period).
  std::vector<int32_t> vertex_particle;
  std::vector<int8_t> vertex_sx, vertex_sz;
  // Lees-Edwards (box.sheared()): the image's period along y; its x shift is then sx Lx + sy le_offset. No
  // plates are inserted and every vertex is a sphere or an image of one (0 in the plate cell).
  std::vector<int8_t> vertex_sy;
  std::vector<Vec3> vertex_pos;
  // Per finite cell: its 4 vertices, positively oriented (CGAL's convention), and the cell across the facet
  // opposite vertex j (-1 across the convex hull).
  std::vector<std::array<int32_t, 4>> cell_vertex;
  std::vector<std::array<int32_t, 4>> cell_neighbour;
  // Periodic bookkeeping. A cell is real when the lexicographically smallest (particle, sx, sz) of its
  // vertices (plates count after all particles) has shift (0, 0): an exact integer rule, so each periodic
  // pore is real exactly once. cell_twin[c] is the real cell of which c is an image (c itself if real, -1
  // for cells near the outer hull that have no real twin); the image lies at twin + (sx Lx, 0, sz Lz).
  std::vector<int32_t> cell_twin;
  std::vector<int8_t> cell_sx, cell_sz, cell_sy;
  std::vector<int32_t> real_cells;  // the real cells, in increasing cell index
  std::size_t hidden = 0;           // inserted spheres without a vertex (hidden by larger neighbours)
  std::size_t broken_facets = 0;    // facets of real cells without a real twin across (0 unless margin capped)
  double margin = 0;                // images were inserted within this distance of the periodic faces
  std::size_t particles = 0;        // number of real particles
  Box box;
  double y_bottom = 0, y_top = 0;
  bool is_plate(int32_t v) const { return vertex_particle[std::size_t(v)] < 0; }
};

// Owns the CGAL triangulation (reused between rebuilds) and the plain-array mesh extracted from it.
class Triangulation {
 public:
  Triangulation();
  ~Triangulation();
  Triangulation(Triangulation&&) noexcept;
  Triangulation& operator=(Triangulation&&) noexcept;
  // Rebuilds from scratch: spatially sorted insertion (CGAL spatial_sort), each point located from the
  // previous one's cell (insertion hint). Positions need not be wrapped.
  void build(const Box& box, std::span<const Vec3> pos, std::span<const double> radius, double y_bottom, double y_top);
  const TriMesh& mesh() const { return mesh_; }
  // For renumbering the particles of a kept mesh (PoreFlow::permute_particles): vertex_particle only.
  TriMesh& mutable_mesh() { return mesh_; }

 private:
  void build_with_margin(const Box& box, std::span<const Vec3> pos, std::span<const double> radius, double y_bottom,
                         double y_top, double margin);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  TriMesh mesh_;
};

struct TriangulationEdges {
  std::vector<uint32_t> i, j;  // sphere-sphere edges mapped to real particles, i < j, sorted, each once
  std::size_t vertices = 0;    // points inserted (real spheres, images and plates)
};

// The sphere-sphere edges of a kept mesh that touch a real sphere (sphere-plate edges excluded).
TriangulationEdges mesh_edges(const TriMesh& mesh);

// One-shot form for the lubrication pair extraction: build, then mesh_edges.
TriangulationEdges triangulation_edges(const Box& box, std::span<const Vec3> pos, std::span<const double> radius,
                                       double y_bottom, double y_top);

}  // namespace densus
