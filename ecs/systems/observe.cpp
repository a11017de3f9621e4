// A row of observables every run.observe_interval shear steps (ecs/observe.hpp).
#include "ecs/observe.hpp"

namespace densus::systems {

extern const System observe{
    "observe",
    {"particles.pos",
     "particles.vel",
     "particles.omega",
     "particles.force",
     "particles.radius",
     "particles.mass",
     "particles.inertia",
     "particles.body",
     "walls.force",
     "plates",
     "box",
     "clock",
     "pairs.f_contact",
     "pairs.branch",
     "pairs.contact",
     {"pairs.f_lub_normal", lubricated},
     {"pairs.f_lub_shear", lubricated},
     {"particles.lub_rate", lubricated},
     {"fluid.pressure", coupled}},
    {"observables"},
    always,
    [](Context& c) { record_observables(c); },
    {in_shear, {&observe_steps}},
};

}  // namespace densus::systems
