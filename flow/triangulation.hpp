// Regular (weighted Delaunay, weights a_k^2) triangulation of the sphere centres in the bi-periodic cell
// (model.md section 5): periodic images of the spheres near the x and z faces close the mesh, and each
// plate enters as one fictitious sphere of very large radius whose surface lies on the plate plane.
// CGAL stays inside triangulation.cpp (slow to compile); this is the whole interface.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "ecs/world.hpp"

namespace densus {

struct TriangulationEdges {
  std::vector<uint32_t> i, j;  // sphere-sphere edges mapped to real particles, i < j, sorted, each once
  std::size_t vertices = 0;    // points inserted (real spheres, images and plates)
};

TriangulationEdges triangulation_edges(const Box& box, std::span<const Vec3> pos, std::span<const double> radius,
                                       double y_bottom, double y_top);

}  // namespace densus
