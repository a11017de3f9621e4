// DEM-PFV as one system of the run loop (docs/pore_flow.md section 3): rebuild() triangulates, builds the pore
// network, assembles K and factorises it (once per triangulation); solve() forms the right-hand side from
// the current velocities and back-substitutes; forces() gathers the fluid forces. Reads only spans.
//
// Wiring into the run loop (one system, `fluid.coupling` on):
// - at every neighbour rebuild in the shear phase: rebuild(box, pos, radius, plates[0].y, plates[1].y,
//   params) and take the lubrication edges from mesh_edges(mesh()) (one triangulation for both);
// - every step, where the lubrication forces are computed (same velocities): solve(pos, vel,
//   plates[0].y, plates[1].y, {plates[0].vel, plates[1].vel}), then forces(f_fluid, plate_force):
//   add f_fluid to the particle forces (glued particles carry theirs to the plates as any other force)
//   and plate_force[b] to plate b; virial() / V is the fluid stress; mean_pressure() and
//   bottom_pressure() go to /observables, pressure() and volume() to the snapshot frames;
// - restart: save build_positions(), build_y_bottom(), build_y_top() and rebuild from them on restart
//   (the flow is incompressible: the pressures are recomputed by the next solve).
#pragma once
#include <array>
#include <span>
#include <vector>

#include "flow/fluid_forces.hpp"
#include "flow/pore_network.hpp"
#include "flow/pressure_solver.hpp"
#include "flow/triangulation.hpp"

namespace densus {

// The assembled pressure matrix of the last build: lower triangle (row >= col, duplicates summed) on the
// unknowns, as given to the solver (kept for the benchmarks of the solve and for checks).
struct PressureSystem {
  std::size_t n = 0;
  std::vector<int32_t> row, col;
  std::vector<double> value;
};

struct FlowBuildReport {
  std::size_t vertices = 0, hidden = 0, cells = 0, pores = 0, throats = 0, unknowns = 0;
  int64_t pinned_pore = -1;  // no plate imposes a pressure: this pore is held at p = 0 (reference)
  NetworkStats network;
  SolverReport solver;
  double seconds_triangulation = 0, seconds_network = 0, seconds_factorisation = 0;
};

class PoreFlow {
 public:
  void rebuild(const Box& box, std::span<const Vec3> pos, std::span<const double> radius, double y_bottom, double y_top,
               const FlowParams& params);
  // Pore pressures for the current positions and velocities (plate_vel: bottom, top; only y moves volume).
  void solve(std::span<const Vec3> pos, std::span<const Vec3> vel, double y_bottom, double y_top,
             const Vec3 plate_vel[2]);
  // Fluid force on every particle (out, overwritten) and on the two plates, from the last solve.
  void forces(std::span<Vec3> out, Vec3 plate_force[2]) const { cache_.apply(p_, out, plate_force); }
  // Fluid virial (fluid_forces.hpp) at the last solve; divide by the volume for the stress.
  Mat3 virial() const { return fluid_virial(net_, xv_, wall_, p_); }
  double mean_pressure() const;    // weighted by pore volume
  double bottom_pressure() const;  // over the pores touching the bottom plate, weighted by volume
  // Flux of each throat from pore a to pore b, K (p_a - p_b - G . offset), at the last solve.
  std::vector<double> throat_flux() const;
  // Flux from the pores with an unknown pressure into the imposed-pressure pores of plate b (0 bottom, 1 top).
  double plate_flux(int b) const;
  // Mass balance of the last solve, per pore with an unknown pressure: max |sum_j q_ij + dV_i/dt| over the
  // mean |dV/dt| of all pores (round-off: ~1e-12; 0 when nothing moves), and the global balance |sum of the
  // unknown pores' dV/dt + flux out through the plates| over sum |dV/dt|. O(throats).
  struct Balance {
    double pore = 0, total = 0;
  };
  Balance balance() const;

  // How far the network's geometry has drifted since the build: the largest change of a pore edge vector
  // between two spheres, |(x_b - x_a) - (x_b - x_a)_build| (length; plate slots excluded: the glued layers
  // move with their plate). It bounds the change of every pore's shape, hence of the volumes' gradients,
  // the throat areas and the power centres that the kept conductances and force vectors were built on.
  double edge_change(std::span<const Vec3> pos);

  std::span<const double> pressure() const { return p_; }
  std::span<const double> volume() const { return volume_; }     // at the last solve
  std::span<const double> volume_rate() const { return rate_; }  // dV/dt = E v at the last solve
  const PoreNetwork& network() const { return net_; }
  const TriMesh& mesh() const { return tri_.mesh(); }
  const FlowBuildReport& report() const { return report_; }
  const PressureSystem& system() const { return system_; }
  // Right-hand side of the unknowns at the last solve (imposed pressures and gradient minus dV/dt).
  std::span<const double> rhs() const { return b_; }
  // Inputs of the last rebuild, for the restart: rebuilding from them gives the same mesh and matrix, so
  // a coupled restart continues bit for bit.
  std::span<const Vec3> build_positions() const { return build_pos_; }
  double build_y_bottom() const { return tri_.mesh().y_bottom; }
  double build_y_top() const { return tri_.mesh().y_top; }

 private:
  Triangulation tri_;
  PoreNetwork net_;
  PressureSolver solver_;
  FluidForceCache cache_;
  FlowParams params_;
  FlowBuildReport report_;
  PressureSystem system_;
  std::vector<int32_t> unknown_;  // pore -> unknown (-1: imposed pressure)
  std::vector<double> p_fixed_;   // imposed pressures (Dirichlet pores)
  std::vector<double> b_static_;  // right-hand side from imposed pressures and the gradient
  std::vector<double> p_, volume_, rate_, b_, x_;
  std::vector<Vec3> xv_, xv_check_, build_pos_;
  std::vector<std::array<int32_t, 2>> sphere_edges_;  // the pores' sphere-sphere edges, each once (edge_change)
  double wall_[2] = {0, 0};
};

}  // namespace densus
