// Fluid forces on the particles and plates from the pore pressures (docs/pore_flow.md section 4, Chareyre et al.
// 2012; paper eq. 6): per pore c and slot k a vector u_c[k], fixed at the triangulation build, so that
// F_k = sum_c p_c u_c[k] costs one multiply-add per (pore, vertex) per step.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "flow/pore_geometry.hpp"
#include "kernels/stress.hpp"

namespace densus {

struct PoreNetwork;
struct TriMesh;

// Adds facet `opp` of a pore to its force vectors (unit pressure in the pore):
// - pressure: each sphere's cut in the facet, -n cut (the integral of -p n over the sphere's surface inside
//   the pore equals the sum of its flat cuts, by the divergence theorem on sphere-inside-pore);
// - viscous throat drag: -n A_f shared among the facet's spheres and no-slip plate by their solid surface
//   in the throat (the two pores' sides add up to A_f (p_i - p_j) along i -> j);
// - a plate opposite the facet: the pressure on the plate under the prism, -n_wall |S_y|.
// With A_f = area - sum of cuts the vectors of a closed pore sum to zero.
void add_facet_forces(const ThroatGeometry& g, const SlotPlates& plate, int opp, std::array<Vec3, 4>& u,
                      bool drag = true);

// The per-particle gather of the (pore, slot) terms in a fixed order (CSR by particle), so the forces are
// the same bits on any thread count.
struct FluidForceCache {
  std::vector<uint32_t> start;           // per particle, into entry
  std::vector<uint32_t> entry;           // 4 * pore + slot, increasing within a particle
  std::vector<Vec3> vec;                 // u of the entry
  std::vector<double> shift;             // gradient . (sx Lx, 0, sz Lz) of the entry's vertex image
  std::vector<uint32_t> plate_entry[2];  // 4 * pore + slot of the plate vertices
  std::vector<Vec3> plate_vec[2];
  void build(const PoreNetwork& net, const TriMesh& mesh, const Vec3& gradient);
  // out[k] = fluid force on particle k; plate[b] = on plate b. Pressure of pore c seen by an image vertex:
  // p_c - gradient . shift (the pressure field around the real particle).
  void apply(std::span<const double> pressure, std::span<Vec3> out, Vec3 plate[2]) const;
};

// Fluid virial -sum_c sum_k p_c u_c[k] (x) x_ck, in kernels/stress.hpp's convention (sum of force (x) branch,
// not divided by V; tension positive). Each pore uses its own vertex images (plate slots at their proxy
// point), which makes it independent of the origin since the u_c[k] of a pore sum to zero: the periodic
// Love form of (1/V) sum_k x_k (x) F_k.
Mat3 fluid_virial(const PoreNetwork& net, std::span<const Vec3> xv, const double wall[2],
                  std::span<const double> pressure);

}  // namespace densus
