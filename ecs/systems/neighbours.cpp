// Pair list (cell list, and the triangulation edges that lubrication uses) when it may have gone stale.
#include "ecs/neighbour_rebuild.hpp"
#include "ecs/pore_flow_build.hpp"
#include "ecs/schedule.hpp"

namespace densus::systems {

extern const System neighbours{
    "neighbours",
    {"particles.pos", "particles.radius", "box", "plates", "clock"},
    {"pairs.list", "pairs.index", {"pairs.edge", lubricated}, {"fluid.network", coupled}},
    always,
    [](Context& c) {
      restore_pore_flow(c.settings, c.world, c.record);  // a coupled restart: the network first (its rebuild test reads it)
      if (rebuild_due(c.settings, c.world)) rebuild_neighbours(c.settings, c.world, c.record);
    },
};

}  // namespace densus::systems
