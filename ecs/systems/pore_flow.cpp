// DEM-PFV coupling (fluid.coupling; docs/pore_flow.md sections 3-4, paper eqs. 4 and 6): each shear step the pore
// pressures from this step's velocities (the right-hand side E v and one back-substitution on the factor
// of the last network build), then the fluid force on every particle, added to the force the gather
// summed (one add per particle, in particle order: the same bits on any thread count), and on the plate
// planes (the plates system adds it to the plate bodies; glued spheres carry theirs in their force).
// Runs where lubrication runs (same velocities); the confinement is dry.
#include <chrono>

#include <cmath>
#include <string>

#include "ecs/run_error.hpp"
#include "ecs/schedule.hpp"
#include "flow/pore_flow.hpp"

namespace densus::systems {
namespace {
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A solve whose mass balance is off by more than this (per pore, over the mean |dV/dt|; round-off is
// 1e-12-1e-10) is not trusted. Checked at every step on a factor that needed the fallbacks, and on the
// observation steps otherwise.
constexpr double kBalanceLimit = 1e-6;

void check_solve(int64_t step, const PoreFlow& flow) {
  const PoreFlow::Balance b = flow.balance();
  if (b.pore <= kBalanceLimit && b.total <= kBalanceLimit) return;  // NaN fails both and stops
  const SolverReport& s = flow.report().solver;
  throw RunError("shear step " + std::to_string(step) + ": the pore pressures do not balance the volume rates (" +
                 "worst pore " + std::to_string(b.pore) + ", whole network " + std::to_string(b.total) +
                 " of the rates, limit " + std::to_string(kBalanceLimit) + ") on the network's factor (" + s.method +
                 (s.relative_shift > 0 ? ", relative shift " + std::to_string(s.relative_shift) : "") +
                 "): the pressure matrix is singular or nearly so (a part of the network without an imposed "
                 "pressure, or closed throats); raise fluid.conductance_floor or check fluid.top / fluid.bottom");
}
namespace P = key::particles;
// The solve writes the network's pressures (the network itself is rebuilt only by pore_network).
using PoreFlowView = View<Reads<P::pos, P::vel, key::plates, key::clock, key::fluid::network>,
                          Writes<key::fluid::network, P::f_fluid, P::force, key::fluid::plate_force,
                                 key::fluid::pressure, key::fluid::volume>>;

void run(PoreFlowView v, Step& c) {
  const auto& flow = v.get<key::fluid::network>().flow;
  const auto& plates = v.get<key::plates>();
  const auto& pos = v.get<P::pos>();
  const int64_t step = v.get<key::clock>().step;
  auto t0 = std::chrono::steady_clock::now();
  const Vec3 plate_vel[2] = {plates[0].vel, plates[1].vel};
  flow->solve(pos, v.get<P::vel>(), plates[0].y, plates[1].y, plate_vel);
  if (flow->report().solver.failed_row >= 0 || step % c.settings.observe_interval == 0) check_solve(step, *flow);
  v.get<key::fluid::pressure>().assign(flow->pressure().begin(), flow->pressure().end());
  v.get<key::fluid::volume>().assign(flow->volume().begin(), flow->volume().end());
  c.record.flow.seconds_solve += since(t0);
  t0 = std::chrono::steady_clock::now();
  auto& fluid_force = v.get<P::f_fluid>();
  auto& force = v.get<P::force>();
  fluid_force.resize(pos.size());
  flow->forces(fluid_force, v.get<key::fluid::plate_force>());
  for (std::size_t k = 0; k < pos.size(); ++k) force[k] += fluid_force[k];
  c.record.flow.seconds_forces += since(t0);
}
}  // namespace

extern const System pore_flow =
    make_system<PoreFlowView>("pore_flow", coupled, run, {in_shear});  // the confinement is dry

}  // namespace densus::systems
