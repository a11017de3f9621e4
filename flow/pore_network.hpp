// The DEM-PFV pore network on a kept triangulation (docs/pore_flow.md sections 1-2): one pore per
// real cell, one throat per real facet (each periodic pore and throat exactly once), conductances
// K = alpha A_f R_h^2 / (2 eta L) (paper eq. 3) and the per-pore, per-vertex force vectors. No CGAL.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "flow/flow_params.hpp"
#include "flow/pore_geometry.hpp"
#include "flow/triangulation.hpp"

namespace densus {

struct NetworkStats {
  std::size_t clamped_low = 0, clamped_high = 0, floored_length = 0;
  std::size_t two_plate_pores = 0;  // pores joining both plates (V = 0; none in a dense packing)
  std::size_t broken_facets = 0;    // facets of real pores without a real twin across (must be 0)
  double median_conductance = 0;
};

struct PoreNetwork {
  // Pores (real cells).
  std::vector<int32_t> cell;                   // mesh cell of each pore
  std::vector<int32_t> pore_of_cell;           // mesh cell -> pore of its real twin (-1: none)
  std::vector<std::array<int32_t, 4>> vertex;  // mesh vertex of each slot
  std::vector<SlotPlates> plate;               // plate of each slot (-1: sphere)
  std::vector<std::array<int32_t, 4>> source;  // particle of each slot (its velocity), -1 - plate for a plate
  std::vector<int> dirichlet;                  // plate imposing the pore's pressure, -1 if none
  std::vector<double> volume, fluid_volume;    // at build
  std::vector<Vec3> centre;                    // power centres at build
  std::vector<std::array<Vec3, 4>> force_vec;  // u_c[k] (fluid_forces.hpp): F_k += p_c u_c[k]
  // Throats, each once: pore a and pore b, the neighbour of a being b's image at b + offset.
  std::vector<int32_t> throat_a, throat_b;
  std::vector<Vec3> throat_offset;
  std::vector<double> conductance, fluid_area, hydraulic_radius, length;
  NetworkStats stats;
  std::size_t size() const { return cell.size(); }
};

PoreNetwork build_pore_network(const TriMesh& mesh, std::span<const double> radius, const FlowParams& params);

// Test-only fault injection: when set, called at the end of every build_pore_network with the finished
// network, so a test can close throats (an isolated pore, a part without an imposed pressure) and check
// that the run stops on the singular pressure matrix. Empty in every run of the densus binary.
extern std::function<void(PoreNetwork&)> network_fault_hook;

// Current position of every mesh vertex, following each particle from its build position by the minimum
// image of its displacement (positions may be wrapped or not); plate vertices keep their build value.
void vertex_positions(const TriMesh& mesh, std::span<const Vec3> pos, std::vector<Vec3>& out);

// Slot positions and radii of one pore.
std::array<Vec3, 4> pore_points(const PoreNetwork& net, std::size_t pore, std::span<const Vec3> xv);

// Volumes of every pore and their rates dV/dt = E v (analytic, from cell_volume) at the given positions.
void pore_volume_rates(const PoreNetwork& net, const TriMesh& mesh, std::span<const Vec3> xv, const double wall[2],
                       std::span<const Vec3> vel, const Vec3 plate_vel[2], std::span<double> volume,
                       std::span<double> rate);

}  // namespace densus
