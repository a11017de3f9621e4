// Run-time guards (kernels/guards.hpp; docs/model.md section 12) after the integrator: non-finite state, runaway
// kinetic energy, overlaps beyond a bound and a lubricated pair doing positive work. A trip stops the run with
// a GuardError (phase, step, time, the report) before the snapshot system could write the bad state, so the
// last snapshot on disk is the last good one; summary.json names the guard.
//
// Overlaps above run.warn_overlap (below the hard bound) are warnings: recorded once in world.health (the run
// loop says them, summary.json lists them) with the largest overlap seen, the dynamics unchanged.
//
// Interval: every run.observe_interval steps and on every snapshot step (cost O(N + pairs), like one
// observation; the integrator already checks finiteness of the particle state at every step). An explicit
// instability grows geometrically (x 10 within a few steps once visible), so the trip comes within one
// interval of it, and always before the state is saved.
#include <sstream>

#include "ecs/run_error.hpp"
#include "ecs/schedule.hpp"
#include "kernels/guards.hpp"

namespace densus::systems {
namespace {
namespace P = key::particles;
namespace Q = key::pairs;

using GuardsView =
    View<Reads<P::id, P::pos, P::vel, P::omega, P::force, P::torque, P::mass, P::inertia, P::body, P::radius,
               key::clock, Q::list, Q::gap, key::walls::gap, If<lubricated, Q::lub_fn>, If<lubricated, Q::f_lub_normal>,
               If<lubricated, Q::f_lub_shear>, If<lubricated, Q::t_lub_i>, If<lubricated, Q::t_lub_j>,
               If<lubricated, Q::edge>, If<lubricated, Q::lub_power>>,
         Writes<key::health>>;

double reference_energy(GuardsView v, const Settings& s) {
  const auto& body = v.get<P::body>();
  const auto& mass = v.get<P::mass>();
  KineticScale k;
  for (std::size_t p = 0; p < body.size(); ++p)
    if (body[p] == 0) {
      k.free_mass += mass[p];
      k.count += 1;
    }
  k.speed = std::max(std::abs(v.get<key::clock>().plate_speed), s.prepare_plate_speed);
  k.normal_stress = s.normal_stress;
  k.density = s.density;
  k.mean_radius = s.radius_mean;
  k.kn = s.contact.kn_over_r * s.radius_mean;
  return kinetic_reference(k);
}

const char* phase_name(Phase phase) { return phase == Phase::prepare ? "preparation" : "shear"; }

[[noreturn]] void trip(GuardsView v, const GuardReport& r) {
  const auto clock = v.get<key::clock>();
  std::ostringstream e;
  e.precision(6);
  e << phase_name(clock.phase) << " step " << clock.step << " (t = " << clock.time << " s): guard "
    << guard_name(r.kind) << ": " << r.message();
  throw GuardError(e.str(), guard_name(r.kind));
}

// The largest overlap of sphere pairs and sphere-plate gaps (ties: pairs, then the bottom plate), tripped or not.
GuardReport largest_overlap(GuardsView v, const Settings& s) {
  const auto list = v.get<Q::list>();
  const auto& radius = v.get<P::radius>();
  const auto& id = v.get<P::id>();
  GuardReport r = guard_overlap(list.i, list.j, v.get<Q::gap>(), radius, id, s.contact.roughness, 0.0);
  for (int k = 0; k < 2 && !s.lees_edwards; ++k) {  // no plates in the Lees-Edwards cell
    const GuardReport g =
        guard_plate_overlap(k, v.get<key::walls::gap>()[k], radius, v.get<P::body>(), id, s.contact.roughness, 0.0);
    if (g.tripped() && (!r.tripped() || g.value.x > r.value.x)) r = g;
  }
  return r;
}

// Overlaps between run.warn_overlap and the hard bound: the run goes on (same dynamics); the first crossing is
// recorded (said once in the log by the run loop, listed in summary.json) and the largest overlap kept.
void watch_overlap(GuardsView v, const Settings& s, const GuardReport& r, bool tripping) {
  RunHealth& h = v.get<key::health>();
  const auto clock = v.get<key::clock>();
  if (!r.tripped()) return;
  auto record = [&](double level) {
    RunWarning x;
    x.kind = "overlap";
    x.phase = phase_name(clock.phase);
    x.step = clock.step;
    x.particle = r.particle;
    x.other = r.other;
    x.value = r.value.x;
    x.level = level;
    return x;
  };
  if (h.overlap_max.step < 0 || r.value.x > h.overlap_max.value) h.overlap_max = record(s.warn_overlap);
  if (tripping || !(r.value.x > s.warn_overlap)) return;
  if (h.recorded("overlap")) return;  // said once
  GuardReport g = r;
  g.bound = s.warn_overlap;
  RunWarning x = record(s.warn_overlap);
  std::ostringstream m;
  m.precision(4);
  m << phase_name(clock.phase) << " step " << clock.step << " (t = " << clock.time << " s): " << g.message()
    << " (run.warn_overlap; the run goes on, it stops above run.guard_overlap = " << s.guard_overlap
    << "): beyond the small-overlap range of the linear contact law";
  x.message = m.str();
  h.warnings.push_back(std::move(x));
}

void run(GuardsView v, Step& c) {
  const Settings& s = c.settings;
  const auto& id = v.get<P::id>();
  const auto& vel = v.get<P::vel>();
  const auto& omega = v.get<P::omega>();
  const auto list = v.get<Q::list>();
  const bool lub = s.lubrication;
  GuardReport r = guard_finite_particles({id, v.get<P::pos>(), vel, omega, v.get<P::force>(), v.get<P::torque>()});
  if (!r.tripped() && lub) r = guard_finite_pairs("lub_fn", list.i, list.j, id, v.get<Q::lub_fn>());
  if (!r.tripped())
    r = guard_kinetic_energy(id, vel, omega, v.get<P::mass>(), v.get<P::inertia>(), v.get<P::body>(),
                             reference_energy(v, s));
  if (!r.tripped()) {
    GuardReport o = largest_overlap(v, s);
    const bool over = o.tripped() && o.value.x > s.guard_overlap;
    watch_overlap(v, s, o, over);
    if (over) {
      o.bound = s.guard_overlap;
      r = o;
    }
  }
  // lub_power holds the dissipative part of this step's films (written by the lubrication system on guard
  // steps): positive beyond round-off is a sign or lever error, never physics.
  if (!r.tripped() && lub && v.get<key::clock>().phase == Phase::shear)
    r = guard_lubrication_power({list.i, list.j, v.get<Q::lub_power>(), v.get<Q::f_lub_normal>(),
                                 v.get<Q::f_lub_shear>(), v.get<Q::t_lub_i>(), v.get<Q::t_lub_j>(), v.get<Q::edge>()},
                                vel, omega, id);
  if (r.tripped()) trip(v, r);
}
}  // namespace

// the observed steps and the snapshots (shear)
extern const System guards =
    make_system<GuardsView>("guards", always, run, {in_both, {&observe_steps, &snapshot_steps}});

}  // namespace densus::systems
