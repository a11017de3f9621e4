// Pair lubrication (kernels/lubrication.hpp, lubrication_implicit.hpp): coefficients, rates, Maxwell films
// and the instantaneous terms, implicit or explicit.
// The confinement is dry: neither runs before the shear. lub_power: the films' power on the steps that read it.
#include "ecs/run_error.hpp"
#include "ecs/schedule.hpp"
#include "kernels/lubrication.hpp"
#include "kernels/lubrication_implicit.hpp"
#include "kernels/pair_power.hpp"

namespace densus::systems {
namespace {
namespace P = key::particles;
namespace Q = key::pairs;

using LubricationView = View<
    Reads<P::vel, P::omega, P::radius, P::mass, P::inertia, P::body, P::force, P::torque, Q::f_contact, Q::t_contact_i,
          Q::t_contact_j, key::wall_table, key::box, key::clock, Q::list, Q::index, Q::branch, Q::gap, Q::edge,
          Q::lub_fn, Q::image_vx>,
    Writes<Q::lub_fn, Q::f_lub_normal, Q::f_lub_shear, Q::t_lub_i, Q::t_lub_j, Q::lub_coef, Q::lub_rate, P::lub_rate>>;

void run(LubricationView v, Step& c) {
  const auto list = v.get<Q::list>();
  const auto clock = v.get<key::clock>();
  const auto& vel = v.get<P::vel>();
  auto& D = v.get<P::lub_rate>();
  if (D.size() != vel.size()) D.assign(vel.size(), 0.0);
  // reads the branch and gap the contact system wrote for this step's positions
  const LubPairSpans spans{
      list.i,
      list.j,
      v.get<Q::branch>(),
      v.get<Q::gap>(),
      v.get<Q::edge>(),
      v.get<Q::lub_fn>(),
      v.get<Q::f_lub_normal>(),
      v.get<Q::f_lub_shear>(),
      v.get<Q::t_lub_i>(),
      v.get<Q::t_lub_j>(),
      v.get<Q::lub_coef>(),
      v.get<Q::lub_rate>(),
      v.get<key::box>().sheared() ? std::span<const double>(v.get<Q::image_vx>()) : std::span<const double>()};
  LubricationParams lp = c.settings.lub;
  lp.dt = clock.dt;
  // Implicit (default): the pair drag solved with the other forces of this step (contacts, plates,
  // Maxwell films), warm-started from last step's totals (kernels/lubrication_implicit.hpp).
  const LubStepInput in{vel,
                        v.get<P::omega>(),
                        v.get<P::force>(),
                        v.get<P::torque>(),
                        v.get<P::radius>(),
                        v.get<P::mass>(),
                        v.get<P::inertia>(),
                        v.get<P::body>(),
                        v.get<Q::index>(),
                        {v.get<Q::f_contact>(), v.get<Q::t_contact_i>(), v.get<Q::t_contact_j>()},
                        v.get<key::wall_table>()};
  try {
    lubrication_step(lp, in, spans, D, c.work.lub);
  } catch (const std::runtime_error& e) {
    throw RunError("shear step " + std::to_string(clock.step) + ": " + e.what());
  }
}

using LubPowerView = View<Reads<P::vel, P::omega, Q::list, Q::f_lub_normal, Q::f_lub_shear, Q::t_lub_i, Q::t_lub_j,
                                Q::lub_coef, Q::image_vx, key::box>,
                          Writes<Q::lub_power>>;

void run_power(LubPowerView v, Step& c) {
  const auto list = v.get<Q::list>();
  const auto& vel = v.get<P::vel>();
  const LubricationParams& lp = c.settings.lub;
  const bool mid = lp.implicit && c.work.lub.z_v.size() == vel.size();
  lubrication_power(
      list.i, list.j, mid ? std::span<const Vec3>(c.work.lub.z_v) : std::span<const Vec3>(vel),
      mid ? std::span<const Vec3>(c.work.lub.z_w) : std::span<const Vec3>(v.get<P::omega>()), v.get<Q::f_lub_normal>(),
      v.get<Q::f_lub_shear>(), v.get<Q::t_lub_i>(), v.get<Q::t_lub_j>(), v.get<Q::lub_power>(),
      lp.viscoelastic ? std::span<const double>(v.get<Q::lub_coef>()) : std::span<const double>(),
      v.get<key::box>().sheared() ? std::span<const double>(v.get<Q::image_vx>()) : std::span<const double>());
}
}  // namespace

extern const System lubrication =
    make_system<LubricationView>("lubrication", lubricated, run, {in_shear});  // the confinement is dry

// The films' power per pair, with the velocities the forces used: the theta-point u- + theta Delta of the
// implicit solve (there the drag's power is -u' R u <= 0 exactly), the step's velocities with the explicit
// scheme. Wanted on the steps that end with a /pairs frame, an observation or a guard check (the guards'
// sign test), so it acts on those cadences.
extern const System lub_power = make_system<LubPowerView>("lub_power", lubricated, run_power,
                                                          {in_shear, {&pairs_steps, &observe_steps, &snapshot_steps}});

}  // namespace densus::systems
