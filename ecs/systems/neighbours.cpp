// Pair list (cell list, and the triangulation edges that lubrication uses) when it may have gone stale, or
// when the pore_network system built, started or adopted a network this step (its mesh gives the edges).
// It also writes the build's reference (neighbours.reference: positions, step, strain). What it reads and
// writes is the neighbour rebuild's view (ecs/neighbour_rebuild.hpp).
#include "ecs/neighbour_rebuild.hpp"
#include "ecs/pore_flow_build.hpp"
#include "ecs/schedule.hpp"

namespace densus::systems {
namespace {
void run(NeighbourView v, Step& c) {
  const Phase phase = v.get<key::clock>().phase;
  const bool coupled_shear = c.settings.fluid_coupling && phase == Phase::shear;
  const bool new_mesh = coupled_shear && v.get<key::fluid::mesh_action>() != NetworkAction::keep;
  // Where the network follows the pair list ("displacement" mode), pore_network has run this very test
  // on the same state this step: a kept network means the list is not due either.
  const bool tested = coupled_shear && !kept_network(c.settings, phase);
  if (new_mesh || (!tested && rebuild_due(c.settings, v))) rebuild_neighbours(c.settings, v, c.record);
}
}  // namespace

extern const System neighbours = make_system<NeighbourView>("neighbours", always, run);

}  // namespace densus::systems
