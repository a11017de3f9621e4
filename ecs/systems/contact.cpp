// Frictional contact forces of the listed pairs and of the plates (kernels/contact.hpp, kernels/walls.hpp).
#include "ecs/schedule.hpp"
#include "kernels/contact.hpp"
#include "kernels/walls.hpp"

namespace densus::systems {

extern const System contact{
    "contact",
    {"particles.pos", "particles.vel", "particles.omega", "particles.radius", "particles.body", "box", "plates",
     "clock", "pairs.list", "pairs.spring", "walls.spring"},
    {"pairs.spring", "pairs.branch", "pairs.gap", "pairs.f_contact", "pairs.t_contact_i", "pairs.t_contact_j",
     "pairs.contact", "pairs.image_vx", "pairs.slip_work", "walls.spring", "walls.force", "walls.torque", "walls.gap",
     "walls.slip"},
    always,
    [](Context& c) {
      World& w = c.world;
      ContactParams cp = c.settings.contact;
      cp.dt = w.dt;
      if (w.phase == Phase::prepare) cp.tan_phi = c.settings.prepare_tan_phi;
      contact_forces(w.box, cp, w.p.pos, w.p.vel, w.p.omega, w.p.radius, w.p.body, contact_spans(w.pairs));
      if (!c.settings.lees_edwards)  // no plates in the Lees-Edwards cell (walls stay zero)
        wall_forces(cp, w.plates, w.p.pos, w.p.vel, w.p.omega, w.p.radius, w.p.body, w.walls);
    },
};

}  // namespace densus::systems
