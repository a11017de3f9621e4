// The run driver: builds the world from a scene, confines the packing, shears it running the scene's
// schedule, and writes run.h5 and summary.json. Everything else lives in its own file: settings
// (ecs/settings.hpp), time step (ecs/time_step.hpp), set-up (ecs/setup.hpp), rebuild policy
// (ecs/neighbour_rebuild.hpp), systems (ecs/systems/), progress (ecs/progress.hpp), I/O (ecs/io/).
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "ecs/io/scene.hpp"
#include "ecs/run_error.hpp"
#include "ecs/schedule.hpp"
#include "ecs/settings.hpp"
#include "ecs/steady_state.hpp"
#include "ecs/world.hpp"

namespace densus {

struct SteadyVerdict;  // ecs/io/summary.hpp
struct RestartPlan;    // ecs/io/restart_plan.hpp

struct RunOptions {
  std::string out_dir = "out";
  int threads = 0;
  std::string restart;  // run.h5 to continue from
  bool quiet = false;
  // SIGINT and SIGTERM stop the run at the next step boundary: the state is saved (restart.h5, with a particle
  // frame in the shear), run.h5 closed, run.xdmf and summary.json ("status": "interrupted") written, and
  // run() returns with interrupted() set. A second signal ends the process at once. (The CLI sets it.)
  bool catch_signals = false;
};

// Whether the shear loop saves a restart state now: `since_last` wall seconds after the last one, `elapsed`
// seconds into the run, the last state having taken `last_cost` seconds to write. Due once since_last reaches
// a tenth of elapsed (a run killed at any moment loses at most about a tenth of its work), but not more often
// than every half second nor than 20 times the write's own cost (writing costs at most 5 % of the run).
bool restart_state_due(double since_last, double elapsed, double last_cost);

class Simulation {
 public:
  Simulation(Scene scene, RunOptions opt);
  ~Simulation();
  // Runs the whole scene; throws RunError, SceneError or ScheduleError. Writes outputs even on failure.
  void run();
  // Single pieces, for tests and benchmarks.
  // generate or load, size the box, derive dt and build the schedule; `stage` (may be empty) hears what it does
  void setup_particles(const std::function<void(const std::string&)>& stage = {},
                       const std::function<void()>& poll = {});
  void step();             // one time step of the current phase (the schedule once)
  int64_t confine();       // steps until prepared, capped by prepare.max_steps (RunError beyond)
  void begin_shear();      // glue layers, start plates
  bool prepared() const;   // at-rest test of the confinement
  World& world() { return w_; }
  const RunRecord& record() const { return record_; }  // builds, fallbacks, clocks of the last run
  const World& world() const { return w_; }
  const Settings& settings() const { return set_; }
  const Observables& observables() const { return w_.obs; }
  Schedule& schedule() { return sched_; }
  const Schedule& schedule() const { return sched_; }
  std::map<std::string, double> timings() const;
  int interrupted() const { return interrupted_; }  // the signal that stopped the last run(), or 0
  std::string interruption() const;                 // "interrupted by SIGINT at shear step 1200 (strain 0.5)"
  bool state_saved() const { return !interrupted_in_setup_; }  // false: stopped while placing the packing

  // A run driven piece by piece (the Python module, tools/python/densus_module.cpp; ecs/simulation_script.cpp).
  // prepare_shear() brings a new simulation to the state run()'s shear loop starts from: the particles, the
  // confinement, the start of the shear and its first observation row, with nothing written. step() then
  // advances it in memory as run() would (the same systems in the same order: the same bits), finished() is
  // run()'s own stopping test (run.steps, run.strain or the stopping rule), and run() continues from wherever
  // the state is, with every output. write_summary_to writes the summary.json of the state so far into `dir`.
  void prepare_shear();
  bool finished();
  void write_summary_to(const std::string& dir, const std::string& status, double shear_wall, int64_t shear_steps);

 private:
  bool done();
  SteadyState mu_steady_state() const;  // of the shear-phase mu series (run.target_mu_err)
  SteadyVerdict write_summary(const std::string& status, const std::string& error, double shear_wall,
                              const std::string& guard = "");
  void write_run_xdmf(class Progress& progress);
  void apply_restart_changes(class Progress& progress);

  Scene scene_;
  RunOptions opt_;
  Settings set_;
  World w_;
  Workspace work_;  // the systems' scratch (not state)
  RunRecord record_;  // counts and clocks (not state)
  Schedule sched_;
  std::unique_ptr<class RunFile> out_;
  int64_t shear_steps_ = 0;
  double shear_cpu_ = 0;          // process CPU seconds of the shear loop (all threads)
  std::size_t checked_rows_ = 0;  // observation rows the stopping rule has seen
  std::string stop_reason_;       // "target_mu_err", "strain" or "steps" once done
  int interrupted_ = 0;           // SIGINT or SIGTERM, once the run stopped on one
  bool interrupted_in_setup_ = false;  // before the run file existed: nothing to continue from
  std::map<int, double> thread_trial_;  // seconds per step of each thread count tried (auto thread count)
  int thread_choice_ = 0;                // the count the trial chose (0: no trial)
  bool threads_measured_ = false;        // the run measured its thread count (a trial started)
  std::unique_ptr<RestartPlan> restart_;  // what --restart continues and what it changes
  double window_floor_ = 0;               // the stopping rule reads mu after this strain (a restart's changed physics)
};

}  // namespace densus
