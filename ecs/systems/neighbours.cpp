// Pair list (cell list, and the triangulation edges that lubrication uses) when it may have gone stale, or
// when the pore_network system built, started or adopted a network this step (its mesh gives the edges).
// It also writes the build's reference (neighbours.reference: positions, step, strain).
#include "ecs/neighbour_rebuild.hpp"
#include "ecs/pore_flow_build.hpp"
#include "ecs/schedule.hpp"

namespace densus::systems {
namespace {
bool reordered(const Settings& s) { return s.reorder; }
// The list and every pair field on it, and with the Morton reorder (neighbours.reorder) every per-particle array: the particle table's
// fields, the plate contacts, the viscous rates, the fluid forces and the network's particle indices.
std::vector<Access> writes() {
  std::vector<Access> w = {"pairs.list", "pairs.index", {"pairs.edge", lubricated}, {"fluid.network", coupled},
                           "neighbours.reference"};
  for (const Access& a : pair_field_accesses(nullptr)) w.push_back(a);  // every field follows the new list
  for (const Access& a : particle_field_accesses()) w.emplace_back(a.component, reordered);
  for (const char* c : {"walls.spring", "walls.force", "walls.torque", "walls.gap", "particles.lub_rate",
                        "particles.f_fluid"})
    w.emplace_back(c, reordered);
  w.emplace_back("fluid.next_network", [](const Settings& s) { return s.reorder && s.fluid_coupling; });
  return w;
}
}  // namespace

extern const System neighbours{
    "neighbours",
    {"particles.pos", "particles.radius", "box", "plates", "clock", "neighbours.reference",
     {"fluid.mesh_action", coupled}, {"fluid.network", coupled}},
    writes(),
    always,
    [](Context& c) {
      const World& w = c.world;
      const bool coupled_shear = c.settings.fluid_coupling && w.phase == Phase::shear;
      const bool new_mesh = coupled_shear && w.fluid.action != NetworkAction::keep;
      // Where the network follows the pair list ("displacement" mode), pore_network has run this very test
      // on the same state this step: a kept network means the list is not due either.
      const bool tested = coupled_shear && !kept_network(c.settings, w);
      if (new_mesh || (!tested && rebuild_due(c.settings, w))) rebuild_neighbours(c.settings, c.world, c.record);
    },
};

}  // namespace densus::systems
