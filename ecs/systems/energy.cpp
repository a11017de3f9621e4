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

// Sum over the pairs of the lubrication power at the given velocities.
double film_power(Context& c, std::span<const Vec3> vel, std::span<const Vec3> omega) {
  const Pairs& q = c.world.pairs;
  auto& s = c.work.pair_power;
  if (s.size() != q.size()) s.resize(q.size());
  lubrication_power(q.i, q.j, vel, omega, q.f_lub_normal, q.f_lub_shear, q.t_lub_i, q.t_lub_j, s);
  return ordered_sum(s);
}

Vec3 plate_force_from_spheres(const Context& c, int b) {
  const World& w = c.world;
  return c.settings.fluid_coupling ? w.plates[b].force - w.fluid.plate_force[b] : w.plates[b].force;
}

double elastic_energy(const Context& c) {
  const World& w = c.world;
  const ContactParams& par = c.settings.contact;
  return pair_elastic_energy(par, w.pairs.i, w.pairs.j, w.p.radius, w.pairs.gap, w.pairs.spring, w.pairs.contact) +
         wall_elastic_energy(par, w.p.radius, w.p.body, w.walls);
}

// The budget is kept in the plate cell only (see the top of this file), when the scene asks for it
// (output.energy_budget: a diagnostic, not part of the dynamics).
bool plate_cell(const Settings& s) { return s.energy_budget && !s.lees_edwards; }
bool lubricated_plate_cell(const Settings& s) { return s.energy_budget && s.lubrication && !s.lees_edwards; }

}  // namespace

// The budget's columns of an observation row (ecs/observe.cpp); before the second shear step the sums are
// zero, E_0 is not set and the residual is 0.
void record_energy(Context& c) {
  if (!plate_cell(c.settings)) return;
  World& w = c.world;
  const EnergyBudget& e = w.energy;
  const bool on = e.stage == 2;
  const double kin = on ? e.kinetic_mean : kinetic_energy(w.p.vel, w.p.omega, w.p.mass, w.p.inertia, w.p.body);
  const double el = elastic_energy(c);
  const std::pair<const char*, double> row[] = {
      {"energy_kinetic", kin},
      {"energy_elastic", el},
      {"work_plates", e.work_plates},
      {"dissipation_slip", e.dissipation_slip},
      {"dissipation_lub", e.dissipation_lub},
      {"energy_residual", on ? e.work_plates - e.dissipation_slip - e.dissipation_lub - (kin + el - e.energy0) : 0.0},
  };
  for (const auto& [n, v] : row) {
    w.obs.values[n].push_back(v);
    if (c.out) c.out->observe(n, w.step, w.time, v);
  }
}

}  // namespace densus

namespace densus::systems {

// Before the integrator: the films' power at the velocities of the half step before the force instant.
extern const System energy_pre{
    "energy_pre",
    {"particles.vel", "particles.omega", "pairs.list", "pairs.f_lub_normal", "pairs.f_lub_shear", "pairs.t_lub_i",
     "pairs.t_lub_j", "clock"},
    {"energy"},
    lubricated_plate_cell,
    [](Context& c) {
      World& w = c.world;
      w.energy.lub_power_pre = film_power(c, w.p.vel, w.p.omega);
    },
    {in_shear},
};

extern const System energy{
    "energy",
    {"particles.vel",
     "particles.omega",
     "particles.mass",
     "particles.inertia",
     "particles.body",
     "particles.radius",
     "pairs.list",
     "pairs.gap",
     "pairs.spring",
     "pairs.contact",
     "pairs.slip_work",
     "walls.spring",
     "walls.gap",
     "walls.slip",
     "plates",
     "clock",
     "energy",
     {"pairs.f_lub_normal", lubricated},
     {"pairs.f_lub_shear", lubricated},
     {"pairs.t_lub_i", lubricated},
     {"pairs.t_lub_j", lubricated},
     {"fluid.plate_force", coupled}},
    {"energy"},
    plate_cell,
    [](Context& c) {
      World& w = c.world;
      const Settings& s = c.settings;
      EnergyBudget& e = w.energy;
      const Particles& p = w.p;
      const double K = kinetic_energy(p.vel, p.omega, p.mass, p.inertia, p.body);
      const Vec3 F[2] = {plate_force_from_spheres(c, 0), plate_force_from_spheres(c, 1)};
      double film = 0;  // this step's film power at (v- + v+)/2 (the power is linear in the velocities)
      if (s.lubrication) film = 0.5 * (e.lub_power_pre + film_power(c, p.vel, p.omega));
      const double kin = 0.5 * (e.kinetic_prev + K);
      if (e.stage == 1) {
        e.work_plates = e.dissipation_slip = e.dissipation_lub = 0;
        e.energy0 = kin + elastic_energy(c);
      } else if (e.stage == 2) {
        for (int b = 0; b < 2; ++b)
          e.work_plates -= dot(e.plate_force_prev[b] + F[b], e.plate_vel_prev[b]) * (0.5 * w.dt);
        e.dissipation_slip +=
            ordered_sum(w.pairs.slip_work) + ordered_sum(w.walls.slip[0]) + ordered_sum(w.walls.slip[1]);
        e.dissipation_lub -= 0.5 * (e.lub_power_prev + film) * w.dt;
      }
      e.kinetic_mean = kin;
      e.stage = std::min(e.stage + 1, 2);
      e.kinetic_prev = K;
      e.lub_power_prev = film;
      for (int b = 0; b < 2; ++b) {
        e.plate_vel_prev[b] = w.plates[b].vel;
        e.plate_force_prev[b] = F[b];
      }
    },
    {in_shear},
};

}  // namespace densus::systems
