// Leapfrog step of the spheres and the plates; advances the clock and the strain. A non-finite state
// stops the run with the particle and the step.
#include <sstream>

#include "ecs/run_error.hpp"
#include "ecs/schedule.hpp"
#include "kernels/integrate.hpp"

namespace densus::systems {
namespace {
namespace P = key::particles;

using IntegrateView = View<Reads<P::force, P::torque, P::mass, P::inertia, P::body, P::id, key::box>,
                           Writes<P::pos, P::vel, P::omega, key::plates, key::clock>>;

void run(IntegrateView v, Step& c) {
  auto clock = v.get<key::clock>();
  auto& plates = v.get<key::plates>();
  IntegrateParams ip;
  ip.dt = clock.dt;
  ip.damping = clock.phase == Phase::prepare ? c.settings.prepare_damping : c.settings.contact_damping;
  ip.plate_vel[0] = plates[0].vel;
  ip.plate_vel[1] = plates[1].vel;
  const long bad =
      densus::integrate(v.get<key::box>(), ip, v.get<P::pos>(), v.get<P::vel>(), v.get<P::omega>(), v.get<P::force>(),
                        v.get<P::torque>(), v.get<P::mass>(), v.get<P::inertia>(), v.get<P::body>());
  if (bad >= 0) {
    std::ostringstream e;
    const Vec3 f = v.get<P::force>()[bad];
    e << (clock.phase == Phase::prepare ? "preparation" : "shear") << " step " << clock.step << " (t = " << clock.time
      << " s): particle " << v.get<P::id>()[bad] << " has a non-finite state (force " << f.x << ", " << f.y << ", "
      << f.z << " N); the time step " << clock.dt << " s may be too large for the enabled physics";
    throw RunError(e.str());
  }
  for (auto& pl : plates) pl.y += pl.vel.y * clock.dt;
  clock.time += clock.dt;
  if (clock.phase == Phase::shear) clock.strain += clock.plate_speed / (plates[1].y - plates[0].y) * clock.dt;
  ++clock.step;
}
}  // namespace

extern const System integrate = make_system<IntegrateView>("integrate", always, run);

}  // namespace densus::systems
