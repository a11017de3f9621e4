// Particle frames and the /restart state every run.snapshot_interval shear steps; flushes run.h5.
#include "ecs/io/snapshot.hpp"
#include "ecs/schedule.hpp"

namespace densus::systems {

extern const System snapshot{
    "snapshot",
    {"particles.pos", "particles.vel", "particles.omega", "particles.force", "particles.torque", "particles.radius",
     "particles.id", "particles.body", "box", "plates", "clock", "walls.spring", "walls.force", "walls.torque",
     "walls.gap", "pairs.list", "observables"},
    {"run.h5:/particles", "run.h5:/restart"},
    always,
    [](Context& c) {
      c.out->snapshot(c.world);
      c.out->flush();
    },
    {in_shear, {&snapshot_steps}, true},
};

}  // namespace densus::systems
