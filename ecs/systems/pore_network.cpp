// The DEM-PFV pore network's rebuilds (ecs/pore_flow_build.hpp, docs/pore_flow.md section 3.4), ahead of
// the pair list, which takes the lubrication edges of a new mesh: a restart's network restored, then built,
// started (lagged, on the run's other thread) or adopted when due, and every build checked (factorisation,
// drag stiffness: flow/network_checks.hpp).
#include "ecs/pore_flow_build.hpp"
#include "ecs/schedule.hpp"

namespace densus::systems {

extern const System pore_network{
    "pore_network",
    {"particles.pos", "particles.radius", "particles.mass", "particles.body", "box", "plates", "clock",
     "fluid.network"},
    // a build also resets the per-pore pressures and volumes and the fluid forces to its size
    {"fluid.network", "fluid.next_network", "fluid.mesh_action", "fluid.pressure", "fluid.volume", "particles.f_fluid"},
    coupled,
    [](Context& c) { update_pore_network(c.settings, c.world, c.record); },
    {in_shear},  // the confinement is dry
};

}  // namespace densus::systems
