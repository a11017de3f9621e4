// Geometry of one pore (cell) and one throat (facet) of the DEM-PFV network (docs/pore_flow.md sections 0-2,
// Chareyre et al. 2012). Plain functions of the vertex positions; no CGAL. A plate vertex stands for the
// exact plane y = wall[plate]: its position is never used, only the plane.
#pragma once
#include <array>

#include "ecs/components/vec3.hpp"

namespace densus {

// Per cell slot: -1 for a sphere, 0 for the bottom plate, 1 for the top plate.
using SlotPlates = std::array<int, 4>;

// Solid angle of triangle (a, b, c) seen from o (Van Oosterom & Strackee 1983), with atan2 so that angles
// above pi (negative denominator) come out right; in [0, 2 pi], 0 for degenerate triangles.
double solid_angle(const Vec3& o, const Vec3& a, const Vec3& b, const Vec3& c);

// The triangle opposite slot k, ordered so that (a, b, c, k) is an even permutation of (0, 1, 2, 3).
inline constexpr int kOpposite[4][3] = {{1, 3, 2}, {0, 2, 3}, {0, 3, 1}, {0, 1, 2}};

// Signed volume of the cell and its gradient with respect to each slot's position (grad[k]: dV/dx_k; for a
// plate slot only grad[k].y, the derivative with respect to the plate's y), so that
// dV/dt = sum_k grad[k] . v_k exactly (one row of E). Sphere-only cells: the centre tetrahedron, V =
// det(x1-x0, x2-x0, x3-x0)/6 (positive for CGAL's orientation). One plate vertex: the prism between the
// opposite triangle and the plate plane, V = -(n_y/2)(ybar - w), n = (b-a) x (c-a), which has the sign of
// the tetrahedron with the plate's far centre, so the real cells tile the slab Lx Lz (y_top - y_bottom)
// exactly (signed). Two plate vertices (a gap joining the plates; none in a dense packing): V = 0.
double cell_volume(const std::array<Vec3, 4>& x, const SlotPlates& plate, const double wall[2],
                   std::array<Vec3, 4>* grad);

// Stand-in position of a plate slot: the centroid of the cell's spheres projected on the plate plane.
Vec3 plate_proxy(const std::array<Vec3, 4>& x, const SlotPlates& plate, int slot, const double wall[2]);

// Power centre (weighted circumcentre) of the cell: equal power distance |x - c_k|^2 - r_k^2 to every sphere;
// with one plate it lies on the plate plane (the limit of the huge plate sphere). Degenerate cells (flat,
// |det| < 1e-10 of the scale cubed) and two-plate cells fall back to the centroid of the sphere vertices.
Vec3 power_centre(const std::array<Vec3, 4>& x, const std::array<double, 4>& r, const SlotPlates& plate,
                  const double wall[2]);

// Fluid volume of the cell: |V| minus the sphere sectors r^3 Omega/3 (Omega: solid angle of the opposite
// triangle; for a prism the plate slot is replaced by its proxy), clamped at zero.
double cell_fluid_volume(const std::array<Vec3, 4>& x, const std::array<double, 4>& r, const SlotPlates& plate,
                         const double wall[2], double volume);

// Throat = facet of cell i opposite slot `opp`, shared with the neighbour j.
struct ThroatGeometry {
  Vec3 normal;                    // unit normal pointing into cell i
  double area = 0;                // facet area (a plate corner: the quad down to the plate plane)
  double fluid_area = 0;          // area minus the spheres' cuts (can be < 0 only with overlapping pairs)
  double hydraulic_radius = 0;    // fluid volume / solid surface of the tetrahedra (edge, x_i, x_j) of the facet
  double length = 0;              // |x_i - x_j| (not floored here)
  double projected_area = 0;      // |n_y|/2 of the facet (used when the opposite slot is a plate)
  std::array<double, 4> cut{};    // per cell slot: area of the sphere's cut in the facet (0 off the facet)
  std::array<double, 4> solid{};  // per cell slot: solid surface in the throat region (plate: no-slip wall)
  double solid_total = 0;
};

ThroatGeometry throat_geometry(const std::array<Vec3, 4>& x, const std::array<double, 4>& r, const SlotPlates& plate,
                               const double wall[2], int opp, const Vec3& centre_i, const Vec3& centre_j);

}  // namespace densus
