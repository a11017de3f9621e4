// Pair list (cell list, and the triangulation edges that lubrication uses) when it may have gone stale, or
// when the pore_network system built, started or adopted a network this step (its mesh gives the edges).
#include "ecs/neighbour_rebuild.hpp"
#include "ecs/schedule.hpp"

namespace densus::systems {

extern const System neighbours{
    "neighbours",
    {"particles.pos", "particles.radius", "box", "plates", "clock", {"fluid.mesh_action", coupled},
     {"fluid.network", coupled}},
    {"pairs.list", "pairs.index", {"pairs.edge", lubricated}, {"fluid.network", coupled}},
    always,
    [](Context& c) {
      const World& w = c.world;
      const bool new_mesh = c.settings.fluid_coupling && w.phase == Phase::shear && w.fluid.action != NetworkAction::keep;
      if (new_mesh || rebuild_due(c.settings, w)) rebuild_neighbours(c.settings, c.world, c.record);
    },
};

}  // namespace densus::systems
