// Pair lubrication (kernels/lubrication.hpp, lubrication_implicit.hpp): coefficients, rates, Maxwell films
// and the instantaneous terms, implicit or explicit.
// The confinement is dry: neither runs before the shear. lub_power: the films' power on the steps that read it.
#include "ecs/run_error.hpp"
#include "ecs/schedule.hpp"
#include "kernels/lubrication.hpp"
#include "kernels/lubrication_implicit.hpp"
#include "kernels/pair_power.hpp"

namespace densus::systems {

extern const System lubrication{
    "lubrication",
    {"particles.vel", "particles.omega", "particles.radius", "particles.mass", "particles.inertia", "particles.body",
     "particles.force", "particles.torque", "pairs.f_contact", "pairs.t_contact_i", "pairs.t_contact_j", "walls.force",
     "walls.torque", "clock", "pairs.list", "pairs.index", "pairs.branch", "pairs.gap", "pairs.edge", "pairs.lub_fn",
     "pairs.image_vx"},
    {"pairs.lub_fn", "pairs.f_lub_normal", "pairs.f_lub_shear", "pairs.t_lub_i", "pairs.t_lub_j", "pairs.lub_coef",
     "pairs.lub_rate", "particles.lub_rate"},
    lubricated,
    [](Context& c) {
      World& w = c.world;
      Pairs& q = w.pairs;
      if (w.lub_D.size() != w.p.size()) w.lub_D.assign(w.p.size(), 0.0);
      // reads the branch and gap the contact system wrote for this step's positions
      const LubPairSpans spans{q.i,           q.j,       q.branch,  q.gap,      q.edge,    q.lub_fn, q.f_lub_normal,
                               q.f_lub_shear, q.t_lub_i, q.t_lub_j, q.lub_coef, q.lub_rate,
                               w.box.sheared() ? std::span<const double>(q.image_vx) : std::span<const double>()};
      LubricationParams lp = c.settings.lub;
      lp.dt = w.dt;
      // Implicit (default): the pair drag solved with the other forces of this step (contacts, plates,
      // Maxwell films), warm-started from last step's totals (kernels/lubrication_implicit.hpp).
      const LubStepInput in{w.p.vel,    w.p.omega, w.p.force,   w.p.torque,
                            w.p.radius, w.p.mass,  w.p.inertia, w.p.body,
                            w.index,    {q.f_contact, q.t_contact_i, q.t_contact_j}, w.walls};
      try {
        lubrication_step(lp, in, spans, w.lub_D, c.work.lub);
      } catch (const std::runtime_error& e) {
        throw RunError("shear step " + std::to_string(w.step) + ": " + e.what());
      }
    },
    {in_shear},  // the confinement is dry
};

// The films' power per pair, with the velocities the forces used: the theta-point u- + theta Delta of the
// implicit solve (there the drag's power is -u' R u <= 0 exactly), the step's velocities with the explicit
// scheme. Wanted on the steps that end with a /pairs frame, an observation or a guard check (the guards'
// sign test), so it acts on those cadences.
extern const System lub_power{
    "lub_power",
    {"particles.vel", "particles.omega", "pairs.list", "pairs.f_lub_normal", "pairs.f_lub_shear", "pairs.t_lub_i",
     "pairs.t_lub_j", "pairs.lub_coef", "pairs.image_vx"},
    {"pairs.lub_power"},
    lubricated,
    [](Context& c) {
      World& w = c.world;
      Pairs& q = w.pairs;
      const LubricationParams& lp = c.settings.lub;
      const bool mid = lp.implicit && c.work.lub.z_v.size() == w.p.size();
      lubrication_power(q.i, q.j, mid ? std::span<const Vec3>(c.work.lub.z_v) : std::span<const Vec3>(w.p.vel),
                        mid ? std::span<const Vec3>(c.work.lub.z_w) : std::span<const Vec3>(w.p.omega),
                        q.f_lub_normal, q.f_lub_shear, q.t_lub_i, q.t_lub_j, q.lub_power,
                        lp.viscoelastic ? std::span<const double>(q.lub_coef) : std::span<const double>(),
                        w.box.sheared() ? std::span<const double>(q.image_vx) : std::span<const double>());
    },
    {in_shear, {&pairs_steps, &observe_steps, &snapshot_steps}},
};

}  // namespace densus::systems
