// When and how the DEM-PFV pore network is (re)built in a run, by the pore_network system ahead of the pair
// list (docs/pore_flow.md section 3.4): with the pair list, on its own criterion (fluid.rebuild = "edges"), or
// lagged (fluid.rebuild_lag: built from one step's positions on the run's other thread and adopted a fixed
// number of steps later), and what every build is checked for (flow/network_checks.hpp).
#pragma once
#include "ecs/access.hpp"
#include "ecs/neighbour_rebuild.hpp"
#include "ecs/run_record.hpp"
#include "ecs/settings.hpp"
#include "ecs/world.hpp"

namespace densus {

// fluid.rebuild = "edges" in the shear phase of a coupled run: the network has its own criterion.
bool kept_network(const Settings& set, Phase phase);

// What the network's builds read (the particles in id order, their velocities for a lagged build's
// prediction, the plates, the pair list's Verlet test) and write (the network, a lagged build under way, what
// was done, the per-pore and per-particle arrays a build resets to its size, the run's warning that a lagged
// network was adopted staler than its criterion allows).
using PoreNetworkView =
    View<Reads<key::particles::pos, key::particles::vel, key::particles::radius, key::particles::mass,
               key::particles::body, key::particles::id, key::box, key::plates, key::clock, key::neighbour_reference>,
         Writes<key::fluid::network, key::fluid::next_network, key::fluid::mesh_action, key::fluid::pressure,
                key::fluid::volume, key::particles::f_fluid, key::health>>;
// The pore_network system's step: a restart's network restored, then what is due done (built, started or
// adopted; NetworkAction in ecs/world.hpp), recorded in fluid.mesh_action for the pair-list rebuild, which takes
// the new mesh's edges. Due: in "displacement" mode with the pair list (its Verlet test); in "edges" mode by
// the network's own criterion (without lag only on a step the pair list is due as well).
void update_pore_network(const Settings& set, PoreNetworkView v, RunRecord& rec);
// The current network renumbered with a reorder of the particles (a lagged build under way is in id order
// and renumbered when adopted).
using RenumberView = View<Reads<>, Writes<key::fluid::network>>;
void renumber_pore_flow(RenumberView v, std::span<const uint32_t> order);

}  // namespace densus
