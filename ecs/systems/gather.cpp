// Sum of the pair force terms and the plate contacts per particle, in the fixed CSR order.
#include "ecs/schedule.hpp"
#include "kernels/integrate.hpp"

namespace densus::systems {
namespace {
namespace Q = key::pairs;

using GatherView = View<Reads<Q::list, Q::index, Q::f_contact, Q::t_contact_i, Q::t_contact_j, key::wall_table,
                              If<lubricated, Q::f_lub_normal>, If<lubricated, Q::f_lub_shear>,
                              If<lubricated, Q::t_lub_i>, If<lubricated, Q::t_lub_j>>,
                        Writes<key::particles::force, key::particles::torque>>;

void run(GatherView v, Step& c) {
  const PairForceTerm terms[] = {{v.get<Q::f_contact>(), v.get<Q::t_contact_i>(), v.get<Q::t_contact_j>()},
                                 {v.get<Q::f_lub_normal>(), {}, {}},
                                 {v.get<Q::f_lub_shear>(), v.get<Q::t_lub_i>(), v.get<Q::t_lub_j>()}};
  gather_forces(v.get<Q::list>().i, v.get<Q::index>(), std::span(terms, c.settings.lubrication ? 3 : 1),
                v.get<key::wall_table>(), v.get<key::particles::force>(), v.get<key::particles::torque>());
}
}  // namespace

extern const System gather = make_system<GatherView>("gather", always, run);

}  // namespace densus::systems
