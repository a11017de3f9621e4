#include "ecs/io/restart_state.hpp"

#include <deque>
#include <string>

#include "ecs/components/pairs.hpp"
#include "ecs/components/particles.hpp"

namespace densus {

namespace {
bool sheared(const Settings& s) { return s.lees_edwards; }
bool lub(const Settings& s) { return s.lubrication; }
bool fluid(const Settings& s) { return s.fluid_coupling; }
bool lagged_fluid(const Settings& s) { return s.fluid_coupling && s.flow_rebuild_lag > 0; }
}  // namespace

const std::vector<StateComponent>& restart_state() {
  static const std::vector<StateComponent> table = [] {
    std::vector<StateComponent> t = {
        {"clock", {"phase", "step", "prepare_steps", "time", "strain", "dt", "plate_speed"}},
        {"box", {"Lx", "Lz"}},
        {"box.lees_edwards", {"lees_edwards"}, sheared},  // L_y, image offset and speed, and the reference box
        {"plates", {"plates"}},
        // the last neighbour build: the Verlet test's reference positions, its step and strain, the build count
        {"neighbours.reference", {"ref_pos", "ref_step", "ref_strain", "neighbour_builds"}},
        {"walls.spring", {"wall_spring0", "wall_spring1"}},
        {"walls.force", {"wall_force0", "wall_force1"}},
        {"walls.torque", {"wall_torque0", "wall_torque1"}},
        {"walls.gap", {"wall_gap0", "wall_gap1"}},
        {"energy", {"energy"}},  // the budget's sums and last step's terms (ecs/systems/energy.cpp)
        {"pairs.list", {"pair_i", "pair_j"}},
        {"pairs.index", {}},  // the CSR index, rebuilt from the list
        // the pore network's inputs (a restart rebuilds the same network), and those of a lagged build
        {"fluid.network",
         {"flow_build_pos", "flow_build_y_bottom", "flow_build_y_top", "flow_build_order"},
         fluid},
        {"fluid.next_network", {"flow_next_pos", "flow_next_y_bottom", "flow_next_y_top", "flow_next_step"},
         lagged_fluid, true},
    };
    static std::deque<std::string> names;  // storage of the fields' names (a deque never moves them)
    for (const ParticleFieldInfo& f : particle_fields()) {  // ecs/components/particle_fields.hpp: all state
      names.push_back(std::string("particles.") + f.name);
      t.push_back({names.back(), {f.name}});
    }
    for (const PairFieldInfo& f : pair_fields())
      if (f.restart) {
        names.push_back(std::string("pairs.") + f.name);
        const std::string_view component = names.back();
        names.push_back(std::string("pair_") + f.name);
        t.push_back({component, {std::string_view(names.back())}, f.lub_only ? lub : nullptr});
      }
    return t;
  }();
  return table;
}

}  // namespace densus
