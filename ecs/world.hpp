// The world: the components (ecs/components/: the cell, particles, pairs, plates) and the run state.
// Kernels never see World; they take spans of the components they use, or the component types of
// ecs/components/ (systems pass them).
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ecs/components/box.hpp"
#include "ecs/components/pairs.hpp"
#include "ecs/components/particles.hpp"
#include "ecs/components/plates.hpp"
#include "ecs/components/vec3.hpp"
#include "ecs/components/pair_rows.hpp"
#include "ecs/components/run_warnings.hpp"

namespace densus {

enum class Phase : int { prepare = 0, shear = 1 };

// Time series recorded by the observe system (and restored by a restart).
struct Observables {
  std::vector<int64_t> step;
  std::vector<double> time;
  std::map<std::string, std::vector<double>> values;
  const std::vector<double>& operator[](const std::string& n) const { return values.at(n); }
};

class PoreFlow;       // flow/pore_flow.hpp
class Triangulation;  // flow/triangulation.hpp

// DEM-PFV coupling state (fluid.coupling): the pore network of the kept triangulation and what the systems
// read of it. The network is rebuilt with the neighbours in the shear phase (ecs/neighbour_rebuild.cpp).
// What the pore_network system did with the network this step (ecs/pore_flow_build.hpp):
// - build: rebuilt now (the first one, fluid.rebuild = "displacement" with the pair list, or due without lag);
// - keep: the current network stays (not due, or a lagged build not yet at its step);
// - start: due with a lag: the next network is started from this step's positions;
// - adopt: a lagged build reached its step and replaced the current network.
enum class NetworkAction : uint8_t { build, keep, start, adopt };

struct Fluid {
  std::shared_ptr<PoreFlow> flow;        // null until the first build (and after a restart until rebuilt)
  NetworkAction action = NetworkAction::keep;  // this step's, read by the pair-list rebuild (fluid.mesh_action)
  std::vector<Vec3> force;               // particles.f_fluid: fluid force on each particle (last solve)
  Vec3 plate_force[2];                   // fluid force on the plate planes (bottom, top), last solve
  std::vector<double> pressure, volume;  // per pore at the last solve (copies for the snapshot frames)
  std::vector<int32_t> pore_vertices;    // 4 per pore: particle index, -1 bottom plate, -2 top plate
  std::vector<Vec3> build_pos;           // positions of the last network build (restart: same network)
  double build_y[2] = {0, 0};            // plate heights of the last build
  // The elimination order its factor was given (flow/order_carry.hpp; empty: METIS's): a restart factorises
  // the same network the same way.
  std::vector<int32_t> build_order;
  // A network being built (fluid.rebuild_lag): its inputs and the step at which it replaces the current one
  // (next_step -1: none). Saved in the restart, so a continued run adopts the same network at the same step.
  std::vector<Vec3> next_pos;
  double next_y[2] = {0, 0};
  int64_t next_step = -1;
  // Explicit-coupling stiffness of the last build: max over free spheres of dt |u|^2 / (m sum K) summed over
  // the sphere's pores (the drag rate of a pore closed but for its throats); above ~1 the step is unstable.
  double max_dt_D = 0;
};

// Energy budget of the shear phase (ecs/systems/energy.cpp, kernels/energy.hpp): what the plates put in and
// the contacts and films dissipated since the first shear step, against the change of kinetic + elastic energy.
struct EnergyBudget {
  // 0 before the shear phase, 1 after its first step (the half-step terms of that step are stored), 2 from
  // its second step on (E_0 is the energy there; the sums run from the next step).
  int stage = 0;
  double kinetic_prev = 0;  // kinetic energy at the previous step's half-step velocities
  Vec3 plate_vel_prev[2];   // plate velocities of the previous half step (the last displacement)
  Vec3 plate_force_prev[2];  // force on the plates at the previous step
  double lub_power_pre = 0;   // this step's film power at the velocities before the integrator
  double lub_power_prev = 0;  // the previous step's film power at its mean velocities
  double energy0 = 0;         // kinetic + elastic energy at the first shear step
  double kinetic_mean = 0;    // the last step's kinetic energy, mean of its two half steps
  double work_plates = 0, dissipation_slip = 0, dissipation_lub = 0;
  // The scalars as one array (the /restart state) and back.
  std::vector<double> save() const;
  void load(std::span<const double> v);
};

// Everything a run evolves: what a snapshot saves and the systems read and write.
struct World {
  Box box;
  Particles p;
  Pairs pairs;
  PairIndex index;
  WallContacts walls;
  Plate plates[2];
  std::vector<Vec3> ref_pos;  // positions at the last neighbour build
  Box ref_box;                // the box at the last neighbour build (Lees-Edwards: Ly and the offset)
  int64_t ref_step = 0;       // step of the last neighbour build
  double ref_strain = 0;      // strain at the last neighbour build
  std::vector<double> lub_rate;  // per particle: largest viscous rate (lubrication)
  Phase phase = Phase::prepare;
  int64_t step = 0;  // steps in the current phase
  int64_t prepare_steps = 0;
  double time = 0, strain = 0, dt = 0;
  double plate_speed = 0;  // V: plates move at -V/2 and +V/2 in x (shear.rate_control = "rate": reset every step)
  int64_t neighbour_builds = 0;
  Fluid fluid;
  // The kept regular triangulation of an uncoupled lubricated run (cells, facets, vertex and ghost maps:
  // flow/triangulation.hpp), rebuilt in place at each neighbour rebuild; a coupled run keeps its own
  // inside fluid.flow, which serves the pores and the lubrication edges.
  std::shared_ptr<Triangulation> mesh;
  Observables obs;
  EnergyBudget energy;
  PairRows pair_rows;  // the next /pairs frame, taken at the force instant (ecs/systems/pair_rows.cpp)
  RunHealth health;    // run-time warnings and the largest overlap the guards saw (ecs/systems/guards.cpp)
};

}  // namespace densus
