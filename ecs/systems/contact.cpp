// Frictional contact forces of the listed pairs and of the plates (kernels/contact.hpp, kernels/walls.hpp).
#include "ecs/schedule.hpp"
#include "kernels/contact.hpp"
#include "kernels/walls.hpp"

namespace densus::systems {
namespace {
namespace P = key::particles;
namespace Q = key::pairs;
namespace Wl = key::walls;

using ContactView = View<Reads<P::pos, P::vel, P::omega, P::radius, P::body, key::box, key::plates, key::clock, Q::list,
                               Q::spring, Wl::spring>,
                         Writes<Q::spring, Q::branch, Q::gap, Q::f_contact, Q::t_contact_i, Q::t_contact_j, Q::contact,
                                Q::image_vx, Q::slip_work, key::wall_table>>;

void run(ContactView v, Step& c) {
  const auto clock = v.get<key::clock>();
  ContactParams cp = c.settings.contact;
  cp.dt = clock.dt;
  if (clock.phase == Phase::prepare) cp.tan_phi = c.settings.prepare_tan_phi;
  const auto list = v.get<Q::list>();
  const ContactPairSpans pairs{list.i,
                               list.j,
                               v.get<Q::spring>(),
                               v.get<Q::branch>(),
                               v.get<Q::gap>(),
                               v.get<Q::f_contact>(),
                               v.get<Q::t_contact_i>(),
                               v.get<Q::t_contact_j>(),
                               v.get<Q::contact>(),
                               v.get<Q::image_vx>(),
                               v.get<Q::slip_work>()};
  contact_forces(v.get<key::box>(), cp, v.get<P::pos>(), v.get<P::vel>(), v.get<P::omega>(), v.get<P::radius>(),
                 v.get<P::body>(), pairs);
  if (!c.settings.lees_edwards)  // no plates in the Lees-Edwards cell (walls stay zero)
    wall_forces(cp, v.get<key::plates>(), v.get<P::pos>(), v.get<P::vel>(), v.get<P::omega>(), v.get<P::radius>(),
                v.get<P::body>(), v.get<key::wall_table>());
}
}  // namespace

extern const System contact = make_system<ContactView>("contact", always, run);

}  // namespace densus::systems
