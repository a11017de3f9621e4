// Force on the plates from the free spheres, and the top plate's servo (stress-controlled in shear,
// velocity-limited during the confinement); with shear.rate_control = "rate", the plates' x speed for the
// coming step from the gap the servo gives (kernels/plates.hpp hold_shear_rate).
#include "ecs/schedule.hpp"
#include "kernels/plates.hpp"

namespace densus::systems {

extern const System plates{
    "plates",
    {"particles.force", "particles.body", "walls.force", "box", "clock", "plates", {"fluid.plate_force", coupled}},
    {"plates"},
    [](const Settings& s) { return !s.lees_edwards; },  // the Lees-Edwards cell has none (lees_edwards.cpp)
    [](Context& c) {
      World& w = c.world;
      const Settings& s = c.settings;
      plate_forces(w.p.force, w.p.body, w.walls, w.plates);
      if (s.fluid_coupling && w.phase == Phase::shear)  // the pore pressure on the plate planes
        for (int b = 0; b < 2; ++b) w.plates[b].force += w.fluid.plate_force[b];
      const double S = w.box.Lx * w.box.Lz;
      if (w.phase == Phase::prepare)
        servo_velocity_controlled(w.plates[1], s.normal_stress * S, s.prepare_plate_speed);
      else if (s.servo)
        servo_force_controlled(w.plates[1], s.normal_stress * S, w.dt);
      if (s.hold_rate && w.phase == Phase::shear) w.plate_speed = hold_shear_rate(w.plates, s.shear_rate, w.dt);
    },
};

}  // namespace densus::systems
