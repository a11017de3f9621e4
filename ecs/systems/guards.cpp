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

#include "ecs/guard_fault.hpp"
#include "ecs/run_error.hpp"
#include "ecs/schedule.hpp"
#include "kernels/guards.hpp"

namespace densus {
std::function<void(World&)> guard_fault_hook;
}  // namespace densus

namespace densus::systems {
namespace {

double reference_energy(const Context& c) {
  const World& w = c.world;
  const Settings& s = c.settings;
  KineticScale k;
  for (std::size_t p = 0; p < w.p.size(); ++p)
    if (w.p.body[p] == 0) {
      k.free_mass += w.p.mass[p];
      k.count += 1;
    }
  k.speed = std::max(std::abs(w.plate_speed), s.prepare_plate_speed);
  k.normal_stress = s.normal_stress;
  k.density = s.density;
  k.mean_radius = s.radius_mean;
  k.kn = s.contact.kn_over_r * s.radius_mean;
  return kinetic_reference(k);
}

const char* phase_name(const World& w) { return w.phase == Phase::prepare ? "preparation" : "shear"; }

[[noreturn]] void trip(const Context& c, const GuardReport& r) {
  std::ostringstream e;
  e.precision(6);
  e << phase_name(c.world) << " step " << c.world.step << " (t = " << c.world.time << " s): guard "
    << guard_name(r.kind) << ": " << r.message();
  throw GuardError(e.str(), guard_name(r.kind));
}

// The largest overlap of sphere pairs and sphere-plate gaps (ties: pairs, then the bottom plate), tripped or not.
GuardReport largest_overlap(const Context& c) {
  const World& w = c.world;
  const Settings& s = c.settings;
  const Particles& p = w.p;
  GuardReport r = guard_overlap(w.pairs.i, w.pairs.j, w.pairs.gap, p.radius, p.id, s.contact.roughness, 0.0);
  for (int k = 0; k < 2 && !s.lees_edwards; ++k) {  // no plates in the Lees-Edwards cell
    const GuardReport g = guard_plate_overlap(k, w.walls.gap[k], p.radius, p.body, p.id, s.contact.roughness, 0.0);
    if (g.tripped() && (!r.tripped() || g.value.x > r.value.x)) r = g;
  }
  return r;
}

// Overlaps between run.warn_overlap and the hard bound: the run goes on (same dynamics); the first crossing is
// recorded (said once in the log by the run loop, listed in summary.json) and the largest overlap kept.
void watch_overlap(Context& c, const GuardReport& r, bool tripping) {
  World& w = c.world;
  RunHealth& h = w.health;
  if (!r.tripped()) return;
  auto record = [&](double level) {
    RunWarning x;
    x.kind = "overlap";
    x.phase = phase_name(w);
    x.step = w.step;
    x.particle = r.particle;
    x.other = r.other;
    x.value = r.value.x;
    x.level = level;
    return x;
  };
  if (h.overlap_max.step < 0 || r.value.x > h.overlap_max.value) h.overlap_max = record(c.settings.warn_overlap);
  if (tripping || !(r.value.x > c.settings.warn_overlap)) return;
  for (const RunWarning& x : h.warnings)
    if (x.kind == "overlap") return;  // said once
  GuardReport g = r;
  g.bound = c.settings.warn_overlap;
  RunWarning x = record(c.settings.warn_overlap);
  std::ostringstream m;
  m.precision(4);
  m << phase_name(w) << " step " << w.step << " (t = " << w.time << " s): " << g.message()
    << " (run.warn_overlap; the run goes on, it stops above run.guard_overlap = " << c.settings.guard_overlap
    << "): beyond the small-overlap range of the linear contact law";
  x.message = m.str();
  h.warnings.push_back(std::move(x));
}

}  // namespace

extern const System guards{
    "guards",
    {"particles.id", "particles.pos", "particles.vel", "particles.omega", "particles.force", "particles.torque",
     "particles.mass", "particles.inertia", "particles.body", "particles.radius", "plates", "clock", "pairs.list",
     "pairs.gap", "walls.gap", {"pairs.lub_fn", lubricated}, {"pairs.f_lub_normal", lubricated},
     {"pairs.f_lub_shear", lubricated}, {"pairs.t_lub_i", lubricated}, {"pairs.t_lub_j", lubricated},
     {"pairs.edge", lubricated}, {"pairs.lub_power", lubricated}},
    {"health"},
    always,
    [](Context& c) {
      if (guard_fault_hook) guard_fault_hook(c.world);
      const World& w = c.world;
      const Settings& s = c.settings;
      const Particles& p = w.p;
      const Pairs& q = w.pairs;
      GuardReport r = guard_finite_particles({p.id, p.pos, p.vel, p.omega, p.force, p.torque});
      if (!r.tripped() && q.lubricated) r = guard_finite_pairs("lub_fn", q.i, q.j, p.id, q.lub_fn);
      if (!r.tripped())
        r = guard_kinetic_energy(p.id, p.vel, p.omega, p.mass, p.inertia, p.body, reference_energy(c));
      if (!r.tripped()) {
        GuardReport o = largest_overlap(c);
        const bool over = o.tripped() && o.value.x > s.guard_overlap;
        watch_overlap(c, o, over);
        if (over) {
          o.bound = s.guard_overlap;
          r = o;
        }
      }
      // lub_power holds the dissipative part of this step's films (written by the lubrication system on guard
      // steps): positive beyond round-off is a sign or lever error, never physics.
      if (!r.tripped() && q.lubricated && w.phase == Phase::shear)
        r = guard_lubrication_power({q.i, q.j, q.lub_power, q.f_lub_normal, q.f_lub_shear, q.t_lub_i, q.t_lub_j, q.edge},
                                    p.vel, p.omega, p.id);
      if (r.tripped()) trip(c, r);
    },
    {in_both, {&observe_steps, &snapshot_steps}},  // the observed steps and the snapshots (shear)
};

}  // namespace densus::systems
