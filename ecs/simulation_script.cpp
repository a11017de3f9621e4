// The pieces of a run for a script that drives it (ecs/simulation.hpp): what run() does before and after its
// shear loop, without the run file.
#include "ecs/observe.hpp"
#include "ecs/simulation.hpp"

#include "ecs/io/summary.hpp"

namespace densus {

void Simulation::prepare_shear() {
  if (w_.p.size() == 0)
    setup_particles();
  else if (sched_.systems().empty())
    sched_ = Schedule::build(set_);
  if (w_.phase != Phase::prepare) return;
  if (set_.prepare) confine();
  // as run(): the counters cover the shear phase, including the build begin_shear makes
  record_.triangulation_seconds = 0;
  record_.triangulation_builds = 0;
  w_.neighbour_builds = 0;
  begin_shear();
  sched_.reset_timers();
  Step ctx{set_, work_, record_, nullptr};
  record_observables(ObserveView(w_), ctx);
}

bool Simulation::finished() { return done(); }

void Simulation::write_summary_to(const std::string& dir, const std::string& status, double shear_wall,
                                  int64_t shear_steps) {
  // write_summary writes into the run's directory and reads the shear loop's step count: both set for the call
  const std::string out = opt_.out_dir;
  const int64_t steps = shear_steps_;
  opt_.out_dir = dir;
  shear_steps_ = shear_steps;
  try {
    write_summary(status, "", shear_wall);
  } catch (...) {
    opt_.out_dir = out;
    shear_steps_ = steps;
    throw;
  }
  opt_.out_dir = out;
  shear_steps_ = steps;
}

}  // namespace densus
