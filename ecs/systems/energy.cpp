// Energy budget of the shear phase (kernels/energy.hpp): every step, the work of the plates and the slip and
// film dissipation are accumulated; every run.observe_interval steps the observables energy_kinetic,
// energy_elastic, work_plates, dissipation_slip, dissipation_lub and energy_residual are recorded, with
//   energy_residual = work_plates - dissipation_slip - dissipation_lub - (E - E_0),  E = kinetic + elastic,
// E_0 at the second shear step (the first gives the half-step terms before it). The books follow the
// leapfrog's own energy identity, so that the residual is the integrator's truncation error (second order in dt dry,
// first with the implicit films: tests/test_energy_budget.cpp), not an artefact of how the terms are timed:
//  - kinetic: the mean of the kinetic energies at the half steps around the force instant n
//    (1/2 m (v-^2 + v+^2)/2 = 1/2 m v_n^2 + O(dt^2));
//  - elastic: the contact springs of step n (their forces are the ones of step n);
//  - plates: the forces of steps n-1 and n on the plates, by the trapezoidal rule, times the plates'
//    displacement between them (V_{n-1/2} dt), the pairing the springs' own bookkeeping uses (the
//    glued layers move with their plate: they are part of it);
//  - films: the power of the lubrication forces and torques at the mean velocities (v- + v+)/2, the
//    velocities the leapfrog's kinetic energy change pairs the force with, averaged over steps n-1 and n
//    (as the kinetic energy is). It includes the energy the Maxwell springs hold for a while.
// Not in the books: the Cundall damping of contact.damping (off in the reference model) and the pore
// fluid's work of a coupled run. Not kept in the Lees-Edwards cell: there the work enters through the sheared
// images (sigma_xy gammadot V) and the L_y servo (-sigma_yy dV), and a sphere crossing a y face changes its
// lab-frame kinetic energy by the velocity jump; those books (in the peculiar frame) are not written, so the
// columns are absent and summary.json's are null rather than a budget that does not close.
#include <algorithm>

#include "ecs/io/snapshot.hpp"
#include "ecs/schedule.hpp"
#include "kernels/energy.hpp"
#include "kernels/guards.hpp"
#include "kernels/pair_power.hpp"
#include "ecs/observe.hpp"

namespace densus {
namespace {
namespace P = key::particles;
namespace Q = key::pairs;

// Sum over the pairs of the lubrication power at the given velocities (any view declaring the film terms).
template <class V>
double film_power(V v, Step& c, std::span<const Vec3> vel, std::span<const Vec3> omega) {
  const auto list = v.template get<Q::list>();
  auto& s = c.work.pair_power;
  if (s.size() != list.size()) s.resize(list.size());
  lubrication_power(list.i, list.j, vel, omega, v.template get<Q::f_lub_normal>(), v.template get<Q::f_lub_shear>(),
                    v.template get<Q::t_lub_i>(), v.template get<Q::t_lub_j>(), s);
  return ordered_sum(s);
}

template <class V>
double elastic_energy(V v, const Settings& s) {
  const auto list = v.template get<Q::list>();
  const auto& radius = v.template get<P::radius>();
  return pair_elastic_energy(s.contact, list.i, list.j, radius, v.template get<Q::gap>(), v.template get<Q::spring>(),
                             v.template get<Q::contact>()) +
         wall_elastic_energy(s.contact, radius, v.template get<P::body>(), v.template get<key::wall_table>());
}

// The budget is kept in the plate cell only (see the top of this file), when the scene asks for it
// (output.energy_budget: a diagnostic, not part of the dynamics).
bool plate_cell(const Settings& s) { return s.energy_budget && !s.lees_edwards; }
bool lubricated_plate_cell(const Settings& s) { return s.energy_budget && s.lubrication && !s.lees_edwards; }

}  // namespace

// The budget's columns of an observation row (ecs/observe.cpp); before the second shear step the sums are
// zero, E_0 is not set and the residual is 0.
void record_energy(EnergyRowView v, Step& c) {
  if (!plate_cell(c.settings)) return;
  const EnergyBudget& e = v.get<key::energy>();
  const auto clock = v.get<key::clock>();
  const bool on = e.stage == 2;
  const double kin =
      on ? e.kinetic_mean
         : kinetic_energy(v.get<P::vel>(), v.get<P::omega>(), v.get<P::mass>(), v.get<P::inertia>(), v.get<P::body>());
  const double el = elastic_energy(v, c.settings);
  const std::pair<const char*, double> row[] = {
      {"energy_kinetic", kin},
      {"energy_elastic", el},
      {"work_plates", e.work_plates},
      {"dissipation_slip", e.dissipation_slip},
      {"dissipation_lub", e.dissipation_lub},
      {"energy_residual", on ? e.work_plates - e.dissipation_slip - e.dissipation_lub - (kin + el - e.energy0) : 0.0},
  };
  Observables& obs = v.get<key::observables>();
  for (const auto& [n, x] : row) {
    obs.values[n].push_back(x);
    if (c.out) c.out->observe(n, clock.step, clock.time, x);
  }
}

}  // namespace densus

namespace densus::systems {
namespace {

using EnergyPreView =
    View<Reads<P::vel, P::omega, Q::list, Q::f_lub_normal, Q::f_lub_shear, Q::t_lub_i, Q::t_lub_j, key::clock>,
         Writes<key::energy>>;

// Before the integrator: the films' power at the velocities of the half step before the force instant.
void run_pre(EnergyPreView v, Step& c) {
  v.get<key::energy>().lub_power_pre = film_power(v, c, v.get<P::vel>(), v.get<P::omega>());
}

using EnergyView =
    View<Reads<P::vel, P::omega, P::mass, P::inertia, P::body, P::radius, Q::list, Q::gap, Q::spring, Q::contact,
               Q::slip_work, key::wall_table, key::plates, key::clock, key::energy, If<lubricated, Q::f_lub_normal>,
               If<lubricated, Q::f_lub_shear>, If<lubricated, Q::t_lub_i>, If<lubricated, Q::t_lub_j>,
               If<coupled, key::fluid::plate_force>>,
         Writes<key::energy>>;

void run(EnergyView v, Step& c) {
  const Settings& s = c.settings;
  EnergyBudget& e = v.get<key::energy>();
  const auto& plates = v.get<key::plates>();
  const auto clock = v.get<key::clock>();
  const auto& vel = v.get<P::vel>();
  const auto& omega = v.get<P::omega>();
  const double K = kinetic_energy(vel, omega, v.get<P::mass>(), v.get<P::inertia>(), v.get<P::body>());
  // the plates' force from the spheres alone (the pore pressure on the plate planes is not in the books)
  Vec3 F[2];
  for (int b = 0; b < 2; ++b)
    F[b] = s.fluid_coupling ? plates[b].force - v.get<key::fluid::plate_force>()[b] : plates[b].force;
  double film = 0;  // this step's film power at (v- + v+)/2 (the power is linear in the velocities)
  if (s.lubrication) film = 0.5 * (e.lub_power_pre + film_power(v, c, vel, omega));
  const double kin = 0.5 * (e.kinetic_prev + K);
  if (e.stage == 1) {
    e.work_plates = e.dissipation_slip = e.dissipation_lub = 0;
    e.energy0 = kin + elastic_energy(v, s);
  } else if (e.stage == 2) {
    const WallContacts& walls = v.get<key::wall_table>();
    for (int b = 0; b < 2; ++b)
      e.work_plates -= dot(e.plate_force_prev[b] + F[b], e.plate_vel_prev[b]) * (0.5 * clock.dt);
    e.dissipation_slip += ordered_sum(v.get<Q::slip_work>()) + ordered_sum(walls.slip[0]) + ordered_sum(walls.slip[1]);
    e.dissipation_lub -= 0.5 * (e.lub_power_prev + film) * clock.dt;
  }
  e.kinetic_mean = kin;
  e.stage = std::min(e.stage + 1, 2);
  e.kinetic_prev = K;
  e.lub_power_prev = film;
  for (int b = 0; b < 2; ++b) {
    e.plate_vel_prev[b] = plates[b].vel;
    e.plate_force_prev[b] = F[b];
  }
}
}  // namespace

extern const System energy_pre = make_system<EnergyPreView>("energy_pre", lubricated_plate_cell, run_pre, {in_shear});
extern const System energy = make_system<EnergyView>("energy", plate_cell, run, {in_shear});

}  // namespace densus::systems
