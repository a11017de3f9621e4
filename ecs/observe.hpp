// One row of observables (docs/model.md sections 6-7): strain, H, plate stresses, mu, phi, the stress parts from
// the pair and plate virials, the viscous accuracy dt D, kinetic energy and coordination.
#pragma once
#include "ecs/schedule.hpp"

namespace densus {

// Appends the row to world.obs and, in a run, to the run file (written at its next flush).
void record_observables(Context& c);
// The energy budget's columns of that row (ecs/systems/energy.cpp), called by record_observables.
void record_energy(Context& c);

}  // namespace densus
