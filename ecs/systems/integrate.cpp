// Leapfrog step of the spheres and the plates; advances the clock and the strain. A non-finite state
// stops the run with the particle and the step.
#include <sstream>

#include "ecs/run_error.hpp"
#include "ecs/schedule.hpp"
#include "kernels/integrate.hpp"

namespace densus::systems {

extern const System integrate{
    "integrate",
    {"particles.force", "particles.torque", "particles.mass", "particles.inertia", "particles.body", "particles.pos",
     "particles.vel", "particles.omega", "box", "plates", "clock"},
    {"particles.pos", "particles.vel", "particles.omega", "plates", "clock"},
    always,
    [](Context& c) {
      World& w = c.world;
      IntegrateParams ip;
      ip.dt = w.dt;
      ip.damping = w.phase == Phase::prepare ? c.settings.prepare_damping : c.settings.contact_damping;
      ip.plate_vel[0] = w.plates[0].vel;
      ip.plate_vel[1] = w.plates[1].vel;
      const long bad = densus::integrate(w.box, ip, w.p.pos, w.p.vel, w.p.omega, w.p.force, w.p.torque, w.p.mass,
                                         w.p.inertia, w.p.body);
      if (bad >= 0) {
        std::ostringstream e;
        const Vec3 f = w.p.force[bad];
        e << (w.phase == Phase::prepare ? "preparation" : "shear") << " step " << w.step << " (t = " << w.time
          << " s): particle " << w.p.id[bad] << " has a non-finite state (force " << f.x << ", " << f.y << ", " << f.z
          << " N); the time step " << w.dt << " s may be too large for the enabled physics";
        throw RunError(e.str());
      }
      for (auto& pl : w.plates) pl.y += pl.vel.y * w.dt;
      w.time += w.dt;
      if (w.phase == Phase::shear) w.strain += w.plate_speed / (w.plates[1].y - w.plates[0].y) * w.dt;
      ++w.step;
    },
};

}  // namespace densus::systems
