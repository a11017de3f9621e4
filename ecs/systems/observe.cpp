// A row of observables every run.observe_interval shear steps (ecs/observe.hpp).
#include "ecs/observe.hpp"

namespace densus::systems {

extern const System observe =
    make_system<ObserveView>("observe", always, record_observables, {in_shear, {&observe_steps}});

}  // namespace densus::systems
