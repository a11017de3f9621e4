#include "ecs/simulation.hpp"

#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <span>

#include "ecs/io/restart_plan.hpp"
#include "ecs/io/snapshot.hpp"
#include "ecs/io/summary.hpp"
#include "ecs/io/xdmf.hpp"
#include "ecs/observe.hpp"
#include "ecs/progress.hpp"
#include "ecs/run_signals.hpp"
#include "ecs/run_estimate.hpp"
#include "ecs/setup.hpp"
#include "ecs/thread_trial.hpp"
#include "ecs/time_step.hpp"
#include "kernels/stress.hpp"

namespace densus {
namespace {
struct Interrupted : RunError {
  using RunError::RunError;
};
}  // namespace

bool restart_state_due(double since_last, double elapsed, double last_cost) {
  return since_last >= std::max({0.5, 0.1 * elapsed, 20.0 * last_cost});
}

Simulation::Simulation(Scene scene, RunOptions opt) : scene_(std::move(scene)), opt_(std::move(opt)) {
  set_ = derive_settings(scene_);
  if (opt_.restart.empty()) check_averaging_window(scene_, set_);  // a restart's: after its own checks (run)
}

Simulation::~Simulation() = default;

void Simulation::setup_particles(const std::function<void(const std::string&)>& stage,
                                 const std::function<void()>& poll) {
  densus::setup_particles(scene_, set_, w_, stage, poll);
  sched_ = Schedule::build(set_);
}

void Simulation::step() {
  Step c{set_, work_, record_, out_.get()};
  sched_.run_once(w_, c);
}

int64_t Simulation::confine() {
  return densus::confine(set_, w_, [this] { step(); });
}

void Simulation::begin_shear() { densus::begin_shear(set_, w_, record_); }

bool Simulation::prepared() const { return densus::prepared(set_, w_); }

bool Simulation::done() {
  if (set_.steps >= 0) {
    if (w_.step >= set_.steps) stop_reason_ = "steps";
    return w_.step >= set_.steps;
  }
  if (w_.strain >= set_.strain) {
    stop_reason_ = "strain";
    return true;
  }
  // run.target_mu_err: checked once per new observation row, O(rows) (ecs/steady_state.hpp)
  if (stopping_rule(set_) && w_.obs.step.size() != checked_rows_) {
    checked_rows_ = w_.obs.step.size();
    if (mu_steady_state().converged) {
      stop_reason_ = "target_mu_err";
      return true;
    }
  }
  return false;
}

SteadyState Simulation::mu_steady_state() const {
  const auto it = w_.obs.values.find("mu");
  if (it == w_.obs.values.end()) return {};
  // the target: the absolute one, or the relative one of the running window mean, whichever is larger
  // The row observed at the shear's first step (strain 0, mu = 0 before any shear stress builds up) is not a
  // sample of the sheared state: a continued run whose transient is too short to be detected would average it in.
  const std::span<const double> mu(it->second);
  const auto st_it = w_.obs.values.find("strain");
  // After a restart that changed the physics, the rows up to the restart belong to the other regime.
  std::size_t skip = 0;
  if (st_it != w_.obs.values.end())
    while (skip < mu.size() && skip < st_it->second.size() && st_it->second[skip] <= window_floor_) ++skip;
  SteadyState st = steady_state(mu.subspan(skip), stopping_batches(set_.blocks), set_.target_mu_err);
  st.truncation.start += skip;  // an index into the whole series, as the summary reads it
  const long batches = stopping_batches(set_.blocks);
  auto reached = [&](const SteadyState& s) {
    if (!s.truncation.detected || !s.uncorrelated || s.window.per_batch < 5) return false;
    return s.window.err <= std::max(set_.target_mu_err, set_.target_mu_rel_err * std::abs(s.window.mean));
  };
  if (set_.target_mu_rel_err > 0 && !st.converged) st.converged = reached(st);
  // A coupled run is steady once the pore pressure is too: the suction of the start-up transient drains on
  // the cell's consolidation time, after mu may look steady (docs/pore_flow.md section 7). The window then
  // starts after the later of the two transients (MSER-5 on p / T_y as on mu), and the stop waits until the
  // window's mean p / T_y is within 0.02 (or twice its error) of zero.
  const auto p_it = w_.obs.values.find("pore_pressure"), ty_it = w_.obs.values.find("T_y");
  if (set_.fluid_coupling && st.truncation.detected && p_it != w_.obs.values.end() && ty_it != w_.obs.values.end() &&
      p_it->second.size() == mu.size() && ty_it->second.size() == mu.size()) {
    std::vector<double> ratio(mu.size() - skip);
    for (std::size_t r = skip; r < mu.size(); ++r)
      ratio[r - skip] = ty_it->second[r] != 0 ? p_it->second[r] / ty_it->second[r] : 0.0;
    const Truncation tp = mser5(ratio);
    if (!tp.detected) {
      st.converged = false;
    } else if (skip + tp.start > st.truncation.start) {
      st.truncation.start = skip + tp.start;
      st.window = batch_means(mu.subspan(st.truncation.start), batches);
      st.uncorrelated = st.window.lag1 <= lag1_limit(batches);
      st.converged = reached(st);
    }
    const BatchMeans pw = batch_means(std::span<const double>(ratio).subspan(st.truncation.start - skip), batches);
    st.converged = st.converged && std::abs(pw.mean) <= std::max(0.02, 2 * pw.err);
  }
  return st;
}

std::map<std::string, double> Simulation::timings() const {
  std::map<std::string, double> t = sched_.seconds();
  if (meshed(set_)) t["triangulation"] = record_.triangulation_seconds;  // part of "neighbours"
  if (set_.fluid_coupling) {  // the DEM-PFV split: network builds (inside "neighbours"), solve and forces
    const RunRecord::Flow& f = record_.flow;
    t["flow_triangulation"] = f.seconds_triangulation;
    t["flow_network"] = f.seconds_network;
    t["flow_factorisation"] = f.seconds_factorisation;
    t["flow_solve"] = f.seconds_solve;
    t["flow_forces"] = f.seconds_forces;
    t["flow_wait"] = f.seconds_wait;  // waiting for a lagged build at its adoption step
  }
  return t;
}

void Simulation::run() {
  using clock = std::chrono::steady_clock;
  std::optional<tbb::global_control> threads;
  const int nthreads = opt_.threads > 0 ? opt_.threads : int(set_.threads);
  const int cores = tbb::info::default_concurrency();  // the cores this process may use (affinity, cgroups)
  // More threads than cores only time-slice: 4 threads made the lubricated scene 60 % slower than 2 on 2 cores.
  if (nthreads > cores)
    set_.warnings.push_back(std::to_string(nthreads) + " threads on " + std::to_string(cores) +
                            " cores: the extra threads only share them and slow the run; 0 (all cores) or at most " +
                            std::to_string(cores));
  if (nthreads > 0) threads.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(nthreads));

  // A restart's changes are checked before anything is written (ecs/io/restart_plan.hpp): a refused key, a
  // strain already passed or a run that cannot be continued leaves no output directory behind.
  restart_.reset();
  window_floor_ = 0;
  if (!opt_.restart.empty()) {
    restart_ = std::make_unique<RestartPlan>(plan_restart(opt_.restart, scene_));
    check_averaging_window(scene_, set_);
  }
  std::filesystem::create_directories(opt_.out_dir);
  Progress progress(set_, opt_.quiet);
  double shear_wall = 0;
  const SignalGuard signals(opt_.catch_signals);
  interrupted_ = 0;
  interrupted_in_setup_ = false;
  bool have_file = false;  // this run's run.h5 exists (an interruption before it has nothing to save)
  const auto run_t0 = clock::now();
  try {
    if (!opt_.restart.empty()) {
      RestartData restart = load_restart(opt_.restart, w_);
      record_ = RunRecord{};
      record_.flow.builds_from_strain = w_.strain;  // a continued run counts its builds anew
      derive_from_particles(scene_, w_.p, set_);
      sched_ = Schedule::build(set_);
      if (w_.phase == Phase::shear && restart.dt != set_.dt)
        throw RunError(opt_.restart + ": the time step of the scene (" + std::to_string(set_.dt) +
                       " s) differs from the run's (" + std::to_string(restart.dt) + " s)");
      w_.dt = restart.dt;
      if (w_.box.sheared() != set_.lees_edwards)
        throw RunError(opt_.restart + ": the run's boundary (" + (w_.box.sheared() ? "lees_edwards" : "plates") +
                       ") differs from the scene's shear.boundary");
      w_.index.build(w_.pairs.i, w_.pairs.j, w_.p.size());
      w_.obs.step = restart.observed_steps;
      w_.obs.time = restart.observed_times;
      w_.obs.values = restart.observables;
      apply_restart_changes(progress);
    } else if (w_.p.size() == 0) {
      Ticker ticker("setting up", opt_.quiet || !set_.progress);  // a large packing takes minutes to place
      setup_particles([&](const std::string& part) { ticker.stage(part); },
                      [] {  // a signal stops the placement of a large packing too
                        if (pending_signal()) throw Interrupted("");
                      });
    } else if (sched_.systems().empty()) {
      sched_ = Schedule::build(set_);
    }
    for (const auto& wmsg : set_.warnings) progress.say("warning: " + wmsg);
    auto say_run_warnings = [&] {  // the guards' run-time warnings, each once (ecs/components/run_warnings.hpp)
      for (RunHealth& h = w_.health; h.said < h.warnings.size(); ++h.said)
        progress.say("warning: " + h.warnings[h.said].message);
    };
    // A run replaced here (densus run --overwrite) leaves no summary or XDMF of its own beside the new run.h5.
    // (Not removable: the run.h5 created next fails on the same cause and names it.)
    for (const char* stale : {"summary.json", "run.xdmf", "run.xdmf.h5"}) {
      std::error_code ec;
      std::filesystem::remove(std::filesystem::path(opt_.out_dir) / stale, ec);
    }
    out_ = std::make_unique<RunFile>(opt_.out_dir + "/run.h5", scene_.to_toml(), set_.scene_name);
    have_file = true;
    if (restart_) {  // the earlier legs' frames stay reachable from this run.h5: /history/previous
      const RestartPoint& pt = restart_->point;
      out_->link_history(pt.files.run, pt.step, pt.strain, pt.time, restart_->list(RestartKind::physics),
                         restart_->list(RestartKind::run));
    }
    const Observables& o = w_.obs;
    for (std::size_t r = 0; r < o.step.size(); ++r)
      for (const auto& [n, v] : o.values) out_->observe(n, o.step[r], o.time[r], v[r]);

    // Restart states between snapshots, so that a killed run loses at most about a tenth of its work: at an
    // observation step (the guards have just checked the state) once the wall time since the last state
    // reaches restart_state_due's bound. In the preparation too (its state continues exactly, like the shear's).
    auto last_state = clock::now();
    double state_cost = 0;
    auto maybe_save_state = [&] {
      if (w_.step % set_.observe_interval != 0) return;
      const auto now = clock::now();
      if (!restart_state_due(std::chrono::duration<double>(now - last_state).count(),
                             std::chrono::duration<double>(now - run_t0).count(), state_cost))
        return;
      out_->save_state(StateView(w_));
      last_state = clock::now();
      state_cost = std::chrono::duration<double>(last_state - now).count();
    };

    Step ctx{set_, work_, record_, out_.get()};
    if (w_.phase == Phase::prepare) {
      if (set_.prepare) {
        progress.expect_prepare_steps(
            preparation_steps(set_, solid_volume(w_.p.radius), w_.box.Lx, w_.box.Lz, w_.plates[1].y - w_.plates[0].y,
                              set_.box_solid_fraction));
        progress.say("preparing: confining " + std::to_string(w_.p.size()) + " spheres under " +
                     std::to_string(set_.normal_stress) + " Pa");
        densus::confine(
            set_, w_, [this] { step(); },
            [&] {
              progress.prepare_tick(w_);
              say_run_warnings();
              if (pending_signal()) throw Interrupted("");
              maybe_save_state();
            });
        progress.prepare_done(w_);
      }
      // Counters cover the shear phase, including the build begin_shear makes.
      record_.triangulation_seconds = 0;
      record_.triangulation_builds = 0;
      w_.neighbour_builds = 0;
      begin_shear();
      sched_.reset_timers();
      record_observables(ObserveView(w_), ctx);
      out_->snapshot(SnapshotView(w_));
      out_->flush();
    }

    const auto t0 = clock::now();
    const double cpu0 = process_cpu_seconds();
    const int64_t step0 = w_.step;
    progress.shear_start(w_);
    last_state = clock::now();  // the shear's first snapshot
    // No thread count given: the first steps measure which one is fastest here (ecs/thread_trial.hpp).
    std::optional<ThreadTrial> trial;
    if (nthreads <= 0) trial.emplace(cores);
    threads_measured_ = trial && trial->active();
    while (!done()) {
      if (trial) trial->before_step();
      sched_.run_once(w_, ctx);  // observation, pair export and snapshots are systems too
      if (trial && trial->active()) {
        trial->after_step();
        if (!trial->active()) {
          thread_trial_ = trial->seconds_per_step();
          thread_choice_ = trial->chosen();
          progress.say(trial->describe());
        }
      }
      progress.shear_tick(w_);
      say_run_warnings();
      if (pending_signal()) {
        interrupted_ = pending_signal();
        break;
      }
      if (w_.step % set_.snapshot_interval == 0)
        last_state = clock::now();  // the snapshot system wrote it
      else
        maybe_save_state();
    }
    progress.shear_done();
    if (stopping_rule(set_))
      progress.say(stop_reason_ == "target_mu_err"
                       ? "stopped: mu reached its target standard error at strain " + std::to_string(w_.strain)
                       : "stopped at the strain cap " + std::to_string(set_.strain) + " before mu reached its target");
    shear_wall = std::chrono::duration<double>(clock::now() - t0).count();
    shear_cpu_ = process_cpu_seconds() - cpu0;
    // An interrupted run records no extra observation row: continued, its series is the uninterrupted one's.
    if (!interrupted_ && w_.step % set_.observe_interval != 0) record_observables(ObserveView(w_), ctx);
    if (w_.step % set_.snapshot_interval != 0) out_->snapshot(SnapshotView(w_));
    out_->close();  // a write error (full disk) fails the run here, not silently
    shear_steps_ = w_.step - step0;
    write_run_xdmf(progress);
    const SteadyVerdict verdict =
        interrupted_ ? write_summary("interrupted", interruption(), shear_wall) : write_summary("ok", "", shear_wall);
    // Averages that are not steady-state values say so here too (summary.json: steady, steady_reason).
    if (!verdict.steady)
      progress.say(
          std::string(verdict.have ? "warning: the averages are not steady-state values: " : "warning: no averages: ") +
          verdict.reason);
    if (!opt_.quiet) {
      const double per1000 = shear_steps_ > 0 ? 1000.0 / double(shear_steps_) : 0.0;
      std::fprintf(stderr, "%sneighbour builds %ld (%.2f per 1000 steps)", sched_.table(shear_wall).c_str(),
                   long(w_.neighbour_builds), double(w_.neighbour_builds) * per1000);
      if (set_.triangulation)
        std::fprintf(stderr, ", triangulation builds %ld (%.2f per 1000 steps)", long(record_.triangulation_builds),
                     double(record_.triangulation_builds) * per1000);
      std::fprintf(stderr, ", pairs per particle %.2f\n", double(w_.pairs.size()) / double(std::max<std::size_t>(1, w_.p.size())));
    }
  } catch (const Interrupted&) {
    interrupted_ = pending_signal();
    if (!have_file) {  // while the packing was placed: no run file, nothing to continue from
      interrupted_in_setup_ = true;
      write_summary("interrupted", interruption(), shear_wall);
      return;
    }
    // In the preparation: its state (phase prepare) is what a restart continues; there is no frame yet.
    try {
      out_->save_state(StateView(w_));
      out_->close();
    } catch (const std::exception& f) {  // a full disk: said as a failure, with what stopped the run
      const std::string error = interruption() + "; then " + f.what();
      write_summary("failed", error, shear_wall);
      throw RunError(error);
    }
    write_summary("interrupted", interruption(), shear_wall);
  } catch (const std::exception& e) {
    std::string error = e.what();
    if (out_) {
      try {  // the flush may fail as the run did (a full disk): the summary is still written
        out_->close();
        write_run_xdmf(progress);  // what was written stays viewable
      } catch (const std::exception& f) {
        if (error.find(f.what()) == std::string::npos) error += std::string("; then ") + f.what();
      }
    }
    try {
      const auto* g = dynamic_cast<const GuardError*>(&e);
      write_summary("failed", error, shear_wall, g ? g->guard : "");
    } catch (const std::exception& f) {
      progress.say(std::string("error: summary.json not written: ") + f.what());
    }
    if (error != e.what()) throw RunError(error);
    throw;
  }
}

std::string Simulation::interruption() const {
  if (interrupted_in_setup_)
    return std::string("interrupted by ") + signal_name(interrupted_) + " while the packing was placed";
  std::string s = std::string("interrupted by ") + signal_name(interrupted_) + " at " +
                  (w_.phase == Phase::prepare ? "preparation " : "shear ") + "step " + std::to_string(w_.step);
  if (w_.phase == Phase::shear) s += " (strain " + std::to_string(w_.strain) + ")";
  return s;
}

// run.xdmf beside run.h5 (ParaView, VisIt): particle frames and pair lines. A failure here is reported
// and leaves the run's results alone.
void Simulation::write_run_xdmf(Progress& progress) {
  const std::string h5 = opt_.out_dir + "/run.h5";
  try {
    write_xdmf(h5, opt_.out_dir + "/run.xdmf");
  } catch (const std::exception& e) {
    progress.say(std::string("warning: run.xdmf not written: ") + e.what());
  }
}

SteadyVerdict Simulation::write_summary(const std::string& status, const std::string& error, double shear_wall,
                                        const std::string& guard) {
  // With run.target_mu_err the averaging window starts at the detected transient (when one was detected).
  Settings set = set_;
  StopInfo stop;
  if (stopping_rule(set_)) {
    stop.steady = mu_steady_state();
    const auto it = w_.obs.values.find("strain");
    const std::vector<double>* strain = it == w_.obs.values.end() ? nullptr : &it->second;
    if (strain && stop.steady.truncation.start < strain->size()) {
      stop.transient_strain = (*strain)[stop.steady.truncation.start];
      stop.window_to = strain->back();
      if (stop.steady.truncation.detected) set.average_from_strain = stop.transient_strain;
    }
    stop.window_from = set.average_from_strain;
  }
  stop.reason = status == "ok" ? stop_reason_ : "";
  SummaryInput in{set, w_.obs, timings(), shear_wall, shear_steps_, w_.step, w_.p.size(), status, error};
  in.stop = stop;
  in.cpu_seconds = shear_cpu_;
  in.guard = guard;
  in.threads = thread_choice_ > 0
                   ? thread_choice_
                   : int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  in.thread_trial = thread_trial_;
  in.threads_measured = threads_measured_;
  in.neighbour_builds = w_.neighbour_builds;
  in.prepare_steps = w_.phase == Phase::shear ? w_.prepare_steps : w_.step;
  in.triangulation_builds = record_.triangulation_builds;
  in.calls = sched_.calls();
  in.pairs = w_.pairs.size();
  in.flow_builds = record_.flow.builds;
  in.flow_builds_from_strain = record_.flow.builds_from_strain;
  in.flow_fallbacks = record_.flow.fallback_factorisations;
  in.flow_orders_carried = record_.flow.orders_carried;
  in.flow_orders_refused = record_.flow.orders_refused;
  in.flow_adoptions = record_.flow.adoptions;
  in.flow_adoption_edge_change_mean =
      record_.flow.adoptions > 0 ? record_.flow.adoption_edge_change_sum / double(record_.flow.adoptions) : 0;
  in.flow_adoption_edge_change_max = record_.flow.adoption_edge_change_max;
  in.flow_worst_shift = record_.flow.worst_relative_shift;
  in.flow_first_fallback_step = record_.flow.first_fallback_step;
  in.health = &w_.health;
  in.restart = restart_.get();
  return write_summary_json(opt_.out_dir + "/summary.json", in);
}

}  // namespace densus
