// A restart's accepted changes, applied by the run loop (ecs/simulation.cpp) after the state is loaded.
#include <cmath>
#include <cstdio>

#include "ecs/io/restart_plan.hpp"
#include "ecs/progress.hpp"
#include "ecs/simulation.hpp"
#include "ecs/time_step.hpp"

namespace densus {

// The accepted changes of a restart (plan_restart refused the others): said in the log; a change of the physics
// starts the averaging window (and the stopping rule's series) at the restart strain at the earliest, and a new
// shear rate is given to the plates (their speed is part of the saved state).
void Simulation::apply_restart_changes(Progress& progress) {
  const RestartPlan& plan = *restart_;
  char buf[160];
  std::snprintf(buf, sizeof buf, "restart: continuing %s from %s step %lld (strain %.6g)", plan.point.files.run.c_str(),
                w_.phase == Phase::shear ? "shear" : "preparation", (long long)w_.step, w_.strain);
  progress.say(buf);
  if (const std::string run = plan.list(RestartKind::run); !run.empty()) progress.say("restart: also changed: " + run);
  if (!plan.physics_changed()) return;
  std::string said = "restart: the physics changes here: " + plan.list(RestartKind::physics);
  if (w_.phase == Phase::shear) {
    Settings before = derive_settings(plan.stored);
    derive_from_particles(plan.stored, w_.p, before);
    if (before.shear_rate != set_.shear_rate) {
      const double H = w_.plates[1].y - w_.plates[0].y;
      w_.plate_speed =
          before.shear_rate > 0 ? w_.plate_speed * (set_.shear_rate / before.shear_rate) : set_.shear_rate * H;
      if (set_.lees_edwards) w_.box.le_speed = w_.plate_speed;
      for (int k = 0; k < 2; ++k) w_.plates[k].vel.x = (k == 0 ? -0.5 : 0.5) * w_.plate_speed;
      std::snprintf(buf, sizeof buf, " (the plates' shear rate %.6g -> %.6g 1/s)", before.shear_rate, set_.shear_rate);
      said += buf;
    }
    if (before.viscosity != set_.viscosity) {  // fluid.viscous_number: eta follows the rate and the normal stress
      std::snprintf(buf, sizeof buf, " (viscosity %.6g -> %.6g Pa s)", before.viscosity, set_.viscosity);
      said += buf;
    }
    // after the restart strain: its own row is the last one of the earlier physics
    const double from = std::max(set_.average_from_strain, std::nextafter(w_.strain, INFINITY));
    std::snprintf(buf, sizeof buf, "; the averages start after strain %.6g (run.average_from_strain = %.6g)", from,
                  set_.average_from_strain);
    said += buf;
    set_.average_from_strain = from;
    window_floor_ = w_.strain;
  }
  progress.say(said);
}

}  // namespace densus
