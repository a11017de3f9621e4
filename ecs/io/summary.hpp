// summary.json: the flat contract of docs/interfaces.md ("summary.json"), with block-averaged steady-state values.
#pragma once
#include <cmath>
#include <map>
#include <string>

#include <vector>

#include "ecs/settings.hpp"
#include "ecs/steady_state.hpp"
#include "ecs/world.hpp"

namespace densus {

struct RestartPlan;  // ecs/io/restart_plan.hpp

// How the run ended and, with run.target_mu_err, the steady state of mu at the end.
struct StopInfo {
  std::string reason;  // "target_mu_err", "strain", "steps"; empty for a failed run
  SteadyState steady;
  double transient_strain = NAN, window_from = NAN, window_to = NAN;
};

struct SummaryInput {
  const Settings& settings;
  const Observables& obs;
  std::map<std::string, double> timings;
  double shear_wall_seconds;
  int64_t shear_steps_timed;
  int64_t steps;
  std::size_t particles;
  std::string status, error;
  std::string guard = {};  // the tripped run-time guard, if any
  int threads = 1;
  std::map<int, double> thread_trial = {};  // auto thread count: seconds per step measured on each count
  bool threads_measured = false;            // no thread count given: the run measured which is fastest
  int64_t neighbour_builds = 0, triangulation_builds = 0, prepare_steps = 0, flow_builds = 0;
  double flow_builds_from_strain = 0;
  int64_t flow_orders_carried = 0, flow_orders_refused = 0, flow_adoptions = 0;
  double flow_adoption_edge_change_mean = 0, flow_adoption_edge_change_max = 0;
  int64_t flow_fallbacks = 0, flow_first_fallback_step = -1;  // factorisations accepted by a fallback (LDLt, shift)
  double flow_worst_shift = 0;
  std::size_t pairs = 0;              // pairs in the table at the end (pairs per particle)
  std::map<std::string, long> calls = {};  // per system (the LAMMPS-style breakdown with timings)
  StopInfo stop = {};
  double cpu_seconds = 0;  // process CPU time of the shear loop
  const RunHealth* health = nullptr;  // run-time warnings and the largest overlap (ecs/components/run_warnings.hpp)
  const RestartPlan* restart = nullptr;  // a continued run: where from and what changed (ecs/io/restart_plan.hpp)
};

struct BlockMean {
  double mean = 0, err = 0;
  long samples = 0;  // every sample of the window: the mean and the blocks cover them all (batch_means)
};
// Mean of the samples whose strain >= from, with the standard error from `blocks` contiguous blocks
// (Flyvbjerg & Petersen 1989): blocks long against the correlation strain give honest error bars.
BlockMean block_average(const std::vector<double>& strain, const std::vector<double>& x, double from, long blocks);

// Whether the averages can be trusted as steady-state values: the mu window passes check_window
// (ecs/steady_state.hpp: MSER-5 finds its steady part, no significant trend), and in a coupled run the pore
// pressure has relaxed (the window's mean p / T_y within 0.02, or within twice its error, of zero).
struct SteadyVerdict {
  bool have = false;  // the window holds samples (otherwise steady is unknown: null in summary.json)
  WindowCheck mu;
  bool fluid_checked = false, fluid_relaxed = true;
  BlockMean pore_ratio{NAN, NAN, 0};  // coupled: p / T_y over the window
  bool steady = false;
  std::string reason;  // why not (or why unknown); empty when steady
};
SteadyVerdict steady_verdict(const Settings& s, const Observables& o);

// Writes summary.json (aside, then renamed) and returns the steady verdict it recorded.
SteadyVerdict write_summary_json(const std::string& path, const SummaryInput& in);

}  // namespace densus
