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

void check_solve(const World& w, const PoreFlow& flow) {
  const PoreFlow::Balance b = flow.balance();
  if (b.pore <= kBalanceLimit && b.total <= kBalanceLimit) return;  // NaN fails both and stops
  const SolverReport& s = flow.report().solver;
  throw RunError("shear step " + std::to_string(w.step) + ": the pore pressures do not balance the volume rates (" +
                 "worst pore " + std::to_string(b.pore) + ", whole network " + std::to_string(b.total) +
                 " of the rates, limit " + std::to_string(kBalanceLimit) + ") on the network's factor (" +
                 s.method + (s.relative_shift > 0 ? ", relative shift " + std::to_string(s.relative_shift) : "") +
                 "): the pressure matrix is singular or nearly so (a part of the network without an imposed "
                 "pressure, or closed throats); raise fluid.conductance_floor or check fluid.top / fluid.bottom");
}
}  // namespace

extern const System pore_flow{
    "pore_flow",
    {"particles.pos", "particles.vel", "particles.radius", "particles.force", "plates", "box", "clock",
     "fluid.network"},
    {"particles.f_fluid", "particles.force", "fluid.plate_force", "fluid.pressure", "fluid.volume"},
    coupled,
    [](Context& c) {
      World& w = c.world;
      Fluid& f = w.fluid;
      auto t0 = std::chrono::steady_clock::now();
      const Vec3 plate_vel[2] = {w.plates[0].vel, w.plates[1].vel};
      f.flow->solve(w.p.pos, w.p.vel, w.plates[0].y, w.plates[1].y, plate_vel);
      if (f.flow->report().solver.failed_row >= 0 || w.step % c.settings.observe_interval == 0)
        check_solve(w, *f.flow);
      f.pressure.assign(f.flow->pressure().begin(), f.flow->pressure().end());
      f.volume.assign(f.flow->volume().begin(), f.flow->volume().end());
      c.record.flow.seconds_solve += since(t0);
      t0 = std::chrono::steady_clock::now();
      f.force.resize(w.p.size());
      f.flow->forces(f.force, f.plate_force);
      for (std::size_t k = 0; k < w.p.size(); ++k) w.p.force[k] += f.force[k];
      c.record.flow.seconds_forces += since(t0);
    },
    {in_shear},  // the confinement is dry
};

}  // namespace densus::systems
