// Sum of the pair force terms and the plate contacts per particle, in the fixed CSR order.
#include "ecs/schedule.hpp"
#include "kernels/integrate.hpp"

namespace densus::systems {

extern const System gather{
    "gather",
    {"pairs.list",
     "pairs.index",
     "pairs.f_contact",
     "pairs.t_contact_i",
     "pairs.t_contact_j",
     "walls.force",
     "walls.torque",
     {"pairs.f_lub_normal", lubricated},
     {"pairs.f_lub_shear", lubricated},
     {"pairs.t_lub_i", lubricated},
     {"pairs.t_lub_j", lubricated}},
    {"particles.force", "particles.torque"},
    always,
    [](Context& c) {
      World& w = c.world;
      const Pairs& q = w.pairs;
      const PairForceTerm terms[] = {
          {q.f_contact, q.t_contact_i, q.t_contact_j}, {q.f_lub_normal, {}, {}}, {q.f_lub_shear, q.t_lub_i, q.t_lub_j}};
      gather_forces(q.i, w.index, std::span(terms, c.settings.lubrication ? 3 : 1), w.walls, w.p.force, w.p.torque);
    },
};

}  // namespace densus::systems
