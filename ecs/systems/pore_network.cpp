// The DEM-PFV pore network's rebuilds (ecs/pore_flow_build.hpp, docs/pore_flow.md section 3.4), ahead of
// the pair list, which takes the lubrication edges of a new mesh: a restart's network restored, then built,
// started (lagged, on the run's other thread) or adopted when due, and every build checked (factorisation,
// drag stiffness: flow/network_checks.hpp).
#include "ecs/pore_flow_build.hpp"
#include "ecs/schedule.hpp"

namespace densus::systems {
namespace {
void run(PoreNetworkView v, Step& c) { update_pore_network(c.settings, v, c.record); }
}  // namespace

extern const System pore_network =
    make_system<PoreNetworkView>("pore_network", coupled, run, {in_shear});  // the confinement is dry

}  // namespace densus::systems
