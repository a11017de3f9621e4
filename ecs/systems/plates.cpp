// Force on the plates from the free spheres, and the top plate's servo (stress-controlled in shear,
// velocity-limited during the confinement); with shear.rate_control = "rate", the plates' x speed for the
// coming step from the gap the servo gives (kernels/plates.hpp hold_shear_rate).
#include "ecs/schedule.hpp"
#include "kernels/plates.hpp"

namespace densus::systems {
namespace {
namespace P = key::particles;

using PlatesView =
    View<Reads<P::force, P::body, key::wall_table, key::box, key::clock, If<coupled, key::fluid::plate_force>>,
         Writes<key::plates, key::clock>>;

void run(PlatesView v, Step& c) {
  const Settings& s = c.settings;
  auto& plates = v.get<key::plates>();
  auto clock = v.get<key::clock>();
  plate_forces(v.get<P::force>(), v.get<P::body>(), v.get<key::wall_table>(), plates);
  if (s.fluid_coupling && clock.phase == Phase::shear)  // the pore pressure on the plate planes
    for (int b = 0; b < 2; ++b) plates[b].force += v.get<key::fluid::plate_force>()[b];
  const double S = v.get<key::box>().Lx * v.get<key::box>().Lz;
  if (clock.phase == Phase::prepare)
    servo_velocity_controlled(plates[1], s.normal_stress * S, s.prepare_plate_speed);
  else if (s.servo)
    servo_force_controlled(plates[1], s.normal_stress * S, clock.dt);
  if (s.hold_rate && clock.phase == Phase::shear) clock.plate_speed = hold_shear_rate(plates, s.shear_rate, clock.dt);
}
}  // namespace

// the Lees-Edwards cell has none (lees_edwards.cpp)
extern const System plates = make_system<PlatesView>(
    "plates", [](const Settings& s) { return !s.lees_edwards; }, run);

}  // namespace densus::systems
