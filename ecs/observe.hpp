// One row of observables (docs/model.md sections 6-7): strain, H, plate stresses, mu, phi, the stress parts from
// the pair and plate virials, the viscous accuracy dt D, kinetic energy and coordination.
#pragma once
#include "ecs/schedule.hpp"

namespace densus {

// What the energy budget's columns read (ecs/systems/energy.cpp).
using EnergyRowView =
    View<Reads<key::particles::vel, key::particles::omega, key::particles::mass, key::particles::inertia,
               key::particles::body, key::particles::radius, key::pairs::list, key::pairs::gap, key::pairs::spring,
               key::pairs::contact, key::wall_table, key::clock, key::energy>,
         Writes<key::observables>>;
// What a row reads: the stress parts, the packing, the pore pressures (the network's last solve) and the
// energy budget's columns.
using ObserveView =
    View<Reads<key::particles::pos, key::particles::vel, key::particles::omega, key::particles::force,
               key::particles::radius, key::particles::mass, key::particles::inertia, key::particles::body,
               key::wall_table, key::plates, key::box, key::clock, key::pairs::list, key::pairs::f_contact,
               key::pairs::branch, key::pairs::contact, key::pairs::gap, key::pairs::spring, key::energy,
               If<lubricated, key::pairs::f_lub_normal>, If<lubricated, key::pairs::f_lub_shear>,
               If<lubricated, key::particles::lub_rate>, If<coupled, key::fluid::network>>,
         Writes<key::observables>>;

// Appends the row to world.obs and, in a run, to the run file (written at its next flush).
void record_observables(ObserveView v, Step& c);
// The energy budget's columns of that row (ecs/systems/energy.cpp), called by record_observables.
void record_energy(EnergyRowView v, Step& c);

}  // namespace densus
