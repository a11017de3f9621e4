// DEM-PFV as one system of the run loop (docs/pore_flow.md section 3): a build triangulates, builds the pore
// network, assembles K and factorises it (once per triangulation); solve() forms the right-hand side from
// the current velocities and back-substitutes; forces() gathers the fluid forces. Reads only spans.
//
// Wiring into the run loop (one system, `fluid.coupling` on):
// - a network build: rebuild(box, pos, radius, plates[0].y, plates[1].y, params) at once, or
//   start_rebuild(...) on a thread of its own while the steps go on with the current network, then
//   adopt_rebuild() at a step the caller fixed beforehand (the run does not depend on when the thread
//   finishes: the same bits on any thread count); the lubrication edges come from mesh_edges(mesh());
// - every step, where the lubrication forces are computed (same velocities): solve(pos, vel,
//   plates[0].y, plates[1].y, {plates[0].vel, plates[1].vel}), then forces(f_fluid, plate_force):
//   add f_fluid to the particle forces (glued particles carry theirs to the plates as any other force)
//   and plate_force[b] to plate b; virial() / V is the fluid stress; mean_pressure() and
//   bottom_pressure() go to /observables, pressure() and volume() to the snapshot frames;
// - restart: save the inputs of the current build (build_positions(), build_y_bottom(), build_y_top()) and
//   of a pending one (pending_inputs()), and rebuild from them (the flow is incompressible: the pressures
//   are recomputed by the next solve).
#pragma once
#include <cstdint>
#include <array>
#include <future>
#include <memory>
#include <span>
#include <vector>

#include "flow/fluid_forces.hpp"
#include "flow/order_carry.hpp"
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
  bool order_carried = false;    // the factor used the order carried from the last build (flow/order_carry.hpp)
  bool order_refreshed = false;  // a carried order had grown the fill too much: METIS ordered again
};

// The inputs of one network build: what a restart saves to rebuild the same network bit for bit.
struct FlowInputs {
  Box box;
  std::vector<Vec3> pos;
  std::vector<double> radius;
  double y_bottom = 0, y_top = 0;
  FlowParams params;
};

class PoreFlow {
 public:
  PoreFlow();
  ~PoreFlow();
  PoreFlow(PoreFlow&&) noexcept;
  PoreFlow& operator=(PoreFlow&&) noexcept;

  // Builds the network of these inputs and uses it from now on (a pending build is waited for and dropped);
  // `restored`: the order the build gives CHOLMOD (a restart's, empty: METIS's; by default carried from the
  // current network when it can be).
  void rebuild(const Box& box, std::span<const Vec3> pos, std::span<const double> radius, double y_bottom, double y_top,
               const FlowParams& params, const std::vector<int32_t>* restored = nullptr);
  // The order the current network's factor was given (empty: METIS's): what a restart saves to factorise the
  // same network the same way.
  std::span<const int32_t> build_order() const;
  // Starts building the network of these inputs (copied) on a thread of its own when `background`, else at
  // once; the current network stays in use until adopt_rebuild(). One pending build at a time.
  void start_rebuild(const Box& box, std::span<const Vec3> pos, std::span<const double> radius, double y_bottom,
                     double y_top, const FlowParams& params, bool background);
  bool rebuild_pending() const { return pending_.valid() || ready_ != nullptr; }
  const FlowInputs* pending_inputs() const { return pending_in_.get(); }
  // Waits for the pending build (if it runs on its thread) and makes it the current network.
  void adopt_rebuild();
  // The run loop renumbered the particles (new index k holds the particle that was order[k]): the current
  // network follows. A pending build keeps the numbering of the inputs it was started with (the run starts it
  // in particle-id order and renumbers it when adopted).
  void permute_particles(std::span<const uint32_t> order);

  // Pore pressures for the current positions and velocities (plate_vel: bottom, top; only y moves volume).
  void solve(std::span<const Vec3> pos, std::span<const Vec3> vel, double y_bottom, double y_top,
             const Vec3 plate_vel[2]);
  // Fluid force on every particle (out, overwritten) and on the two plates, from the last solve.
  void forces(std::span<Vec3> out, Vec3 plate_force[2]) const;
  // Fluid virial (fluid_forces.hpp) at the last solve; divide by the volume for the stress.
  Mat3 virial() const;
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
  const PoreNetwork& network() const;
  const TriMesh& mesh() const;
  const FlowBuildReport& report() const;
  const PressureSystem& system() const;
  // Right-hand side of the unknowns at the last solve (imposed pressures and gradient minus dV/dt).
  std::span<const double> rhs() const { return b_; }
  // Inputs of the current build, for the restart: rebuilding from them gives the same mesh and matrix, so
  // a coupled restart continues bit for bit.
  std::span<const Vec3> build_positions() const;
  double build_y_bottom() const;
  double build_y_top() const;

  struct Build;  // one network build (flow/pore_flow.cpp)

 private:
  const Build& cur() const { return *cur_; }
  void adopt(std::unique_ptr<Build> b);
  std::unique_ptr<Build> cur_, spare_, ready_;  // spare_: the last build's storage (its CGAL triangulation) for the next
  std::future<std::unique_ptr<Build>> pending_;
  std::unique_ptr<FlowInputs> pending_in_;
  std::vector<double> p_, volume_, rate_, b_, x_;
  std::vector<Vec3> xv_, xv_check_;
  double wall_[2] = {0, 0};
};

}  // namespace densus
