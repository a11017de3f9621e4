#include "ecs/io/summary.hpp"

#include <nlohmann/json.hpp>
#include <sys/resource.h>

#include "ecs/io/h5.hpp"
#include "ecs/io/restart_plan.hpp"
#include "ecs/steady_state.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

namespace densus {

BlockMean block_average(const std::vector<double>& strain, const std::vector<double>& x, double from, long blocks) {
  std::vector<double> v;
  for (std::size_t k = 0; k < x.size(); ++k)
    if (strain[k] >= from) v.push_back(x[k]);
  BlockMean b;
  b.samples = long(v.size());
  if (v.empty()) return b;
  const BatchMeans m = batch_means(v, std::min<long>(blocks, long(v.size())));
  b.mean = m.mean;
  b.err = m.err;
  return b;
}

SteadyVerdict steady_verdict(const Settings& s, const Observables& o) {
  SteadyVerdict v;
  if (!o.values.count("strain") || !o.values.count("mu")) {
    v.reason = "no mu observed";
    return v;
  }
  const std::vector<double>&strain = o["strain"], &mu = o["mu"];
  std::vector<double> ws, wx;
  for (std::size_t k = 0; k < mu.size() && k < strain.size(); ++k)
    if (strain[k] >= s.average_from_strain) {
      ws.push_back(strain[k]);
      wx.push_back(mu[k]);
    }
  v.mu = check_window(ws, wx, s.blocks, "mu");
  v.have = !wx.empty();
  if (!v.have) {
    char b[160];
    std::snprintf(b, sizeof b,
                  "no samples in the averaging window: the run ended at strain %.4g, before "
                  "run.average_from_strain = %.4g",
                  strain.empty() ? 0.0 : strain.back(), s.average_from_strain);
    v.reason = b;
    return v;
  }
  v.reason = v.mu.reason;
  if (s.fluid_coupling && o.values.count("pore_pressure") && o.values.count("T_y")) {
    std::vector<double> ratio;
    for (std::size_t r = 0; r < o["T_y"].size(); ++r)
      ratio.push_back(o["T_y"][r] != 0 ? o["pore_pressure"][r] / o["T_y"][r] : 0.0);
    v.pore_ratio = block_average(strain, ratio, s.average_from_strain, s.blocks);
    if (v.pore_ratio.samples) {
      v.fluid_checked = true;
      v.fluid_relaxed = std::abs(v.pore_ratio.mean) <= std::max(0.02, 2 * v.pore_ratio.err);
      if (!v.fluid_relaxed) {
        char b[240];
        std::snprintf(b, sizeof b,
                      "the pore pressure has not relaxed: its window mean is %.3g +- %.2g of T_y (relaxed: "
                      "within 0.02 or twice its error of zero)",
                      v.pore_ratio.mean, v.pore_ratio.err);
        v.reason += (v.reason.empty() ? "" : "; ") + std::string(b);
      }
    }
  }
  v.steady = v.mu.steady && v.fluid_relaxed;
  return v;
}

// nlohmann-json writes NaN and infinities as null: what scripts test for "not measured".
SteadyVerdict write_summary_json(const std::string& path, const SummaryInput& in) {
  const Settings& s = in.settings;
  const Observables& o = in.obs;
  const SteadyVerdict verdict = steady_verdict(s, o);
  nlohmann::ordered_json j;
  j["scene"] = s.scene_name;
  j["status"] = in.status;
  if (!in.error.empty()) j["error"] = in.error;
  if (!in.guard.empty()) j["guard"] = in.guard;
  j["particles"] = in.particles;
  j["steps"] = in.steps;
  j["dt"] = s.dt;
  j["dt_limit"] = s.dt_limit;
  j["wall_seconds"] = in.shear_wall_seconds;
  j["particle_steps_per_second"] =
      in.shear_wall_seconds > 0 ? double(in.shear_steps_timed) * double(in.particles) / in.shear_wall_seconds : NAN;
  j["cpu_seconds"] = in.cpu_seconds;
  j["threads"] = in.threads;
  j["threads_mode"] = in.threads_measured ? "measured" : "fixed";
  if (!in.thread_trial.empty()) {  // the thread count was measured at the start of the shear (ecs/thread_trial.hpp)
    nlohmann::json t;
    for (const auto& [n, sec] : in.thread_trial) t[std::to_string(n)] = sec;
    j["thread_trial_seconds_per_step"] = t;
  }
  const bool have = o.values.count("strain") && !o.values.at("strain").empty();
  j["strain"] = have ? o["strain"].back() : 0.0;
  j["Iv"] = s.Iv;
  j["I"] = s.inertial_number;
  j["normal_stress"] = s.normal_stress;
  j["shear_rate"] = s.shear_rate;
  j["rate_control"] = s.hold_rate ? "rate" : "velocity";  // shear.rate_control
  j["viscosity"] = s.viscosity;
  j["average_from_strain"] = s.average_from_strain;
  if (in.restart) {  // a continued run: where from, and every accepted change (ecs/io/restart_plan.hpp)
    const RestartPlan& r = *in.restart;
    j["restart_from"] = r.point.files.run;
    j["restart_step"] = r.point.step;
    j["restart_strain"] = r.point.strain;
    nlohmann::ordered_json changes = nlohmann::ordered_json::object(), physics = nlohmann::ordered_json::array();
    for (const SceneChange& c : r.changes) {
      changes[c.key] = {c.before, c.after};
      if (c.kind == RestartKind::physics) physics.push_back(c.key);
    }
    j["restart_changes"] = changes;          // key: [stored, now]
    j["restart_physics_changes"] = physics;  // non-empty: the window starts at restart_strain at the earliest
  }
  if (!in.stop.reason.empty()) j["stop_reason"] = in.stop.reason;
  if (stopping_rule(s)) {  // the stopping rule's state at the end (ecs/steady_state.hpp)
    const SteadyState& st = in.stop.steady;
    j["target_mu_err"] = s.target_mu_err;
    j["target_mu_rel_err"] = s.target_mu_rel_err;
    j["transient_detected"] = st.truncation.detected;
    j["transient_strain"] = st.truncation.detected ? in.stop.transient_strain : NAN;
    j["window_strain"] = {in.stop.window_from, in.stop.window_to};  // the window of every average here
    j["window_samples"] = st.window.samples;
    j["mu_err_reached"] = st.window.batches > 1 ? st.window.err : NAN;
    j["mu_batch_lag1"] = st.window.batches > 1 ? st.window.lag1 : NAN;
    j["mu_batch_lag1_limit"] = lag1_limit(stopping_batches(s.blocks));
    j["stopping_batches"] = stopping_batches(s.blocks);
  }
  auto avg = [&](const std::string& name) {
    if (!have) return BlockMean{NAN, NAN, 0};
    return block_average(o["strain"], o[name], s.average_from_strain, s.blocks);
  };
  auto mean = [](const BlockMean& b) { return b.samples ? b.mean : NAN; };
  const BlockMean mu = avg("mu"), phi = avg("phi"), Ty = avg("T_y"), Tx = avg("T_x"), phib = avg("phi_bulk");
  j["average_samples"] = mu.samples;
  j["mu"] = mean(mu);
  j["mu_err"] = mu.samples ? mu.err : NAN;
  j["phi"] = mean(phi);
  j["phi_err"] = phi.samples ? phi.err : NAN;
  j["phi_bulk"] = mean(phib);
  j["phi_bulk_err"] = phib.samples ? phib.err : NAN;
  // Whether these are steady-state values (steady_verdict): null when the window holds no sample.
  j["steady"] = verdict.have ? nlohmann::ordered_json(verdict.steady) : nlohmann::ordered_json(nullptr);
  j["steady_reason"] = verdict.steady ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(verdict.reason);
  j["mu_window_mser5"] =
      verdict.have ? nlohmann::ordered_json(verdict.mu.mser_detected) : nlohmann::ordered_json(nullptr);
  const bool trend = verdict.have && verdict.mu.trend_limit > 0;
  j["mu_trend"] = trend ? verdict.mu.trend : NAN;  // d mu / d strain over the window
  j["mu_trend_err"] = trend ? verdict.mu.trend_err : NAN;
  j["mu_trend_limit"] = trend ? verdict.mu.trend_limit : NAN;  // |trend| / err above it: drifting
  j["T_x"] = mean(Tx);
  j["T_y"] = mean(Ty);
  // The numbers actually run over the window: with shear.rate_control = "velocity" the plates keep the speed V
  // set at the start of the shear, so the rate V/H falls as the packing dilates (0.72 of shear.shear_rate at
  // Iv = 0.2, bench/RESULTS.md); with "rate" it is the nominal rate to round-off.
  // I and Iv are linear in the rate at the imposed normal stress, so I_run = I rate_run/rate (same for Iv).
  // Compare with a constitutive law at these, not at the scene's nominal values.
  const BlockMean rate = o.values.count("shear_rate") ? avg("shear_rate") : BlockMean{NAN, NAN, 0};
  const double run_over_set = rate.samples && s.shear_rate > 0 ? rate.mean / s.shear_rate : NAN;
  j["shear_rate_run"] = mean(rate);
  j["I_run"] = s.inertial_number * run_over_set;
  j["Iv_run"] = s.Iv * run_over_set;
  // each sigma_xy part divided by the normal stress (docs/interfaces.md, "summary.json")
  auto part = [&](const char* key, const std::string& series, bool computed) {
    j[key] = have && computed && o.values.count(series) ? mean(avg(series)) / s.normal_stress : NAN;
  };
  part("mu_contact", "sigma_xy_contact", true);
  part("mu_lub_normal", "sigma_xy_lub_normal", s.lubrication);
  part("mu_lub_shear", "sigma_xy_lub_shear", s.lubrication);
  part("mu_fluid", "sigma_xy_fluid", s.fluid_coupling);
  part("mu_inertial", "sigma_xy_inertial", true);
  part("mu_fluid_viscous", "sigma_xy_fluid_viscous", s.fluid_viscous_stress);
  const BlockMean sxy = have ? avg("sigma_xy") : BlockMean{NAN, NAN, 0};
  j["sigma_xy_over_Tx"] = sxy.samples && Tx.mean != 0 ? sxy.mean / Tx.mean : NAN;
  if (s.lubrication && have) {
    // null, not 0, without samples (a run shorter than run.average_from_strain)
    const BlockMean dtD = avg("mean_dt_D");
    double m = NAN;
    for (double x : o["max_dt_D"]) m = std::isnan(m) ? x : std::max(m, x);
    j["max_dt_D"] = m;
    j["mean_dt_D"] = mean(dtD);
    j["lubrication_pairs"] = s.triangulation ? "triangulation" : "cutoff";
  }
  // Warnings: the set-up's sentences, then the run-time ones with where they happened, and the
  // largest overlap the guards saw (a run can end "ok" with it above run.warn_overlap: it says so here).
  j["warnings"] = s.warnings;
  auto warning = [](const RunWarning& w) {
    nlohmann::ordered_json x;
    x["kind"] = w.kind;
    x["phase"] = w.phase;
    x["step"] = w.step;
    x["pair"] = {w.particle, w.other};  // particle ids; -2 / -3: the bottom / top plate
    x["value"] = w.value;
    x["level"] = w.level;
    if (!w.message.empty()) x["message"] = w.message;
    return x;
  };
  j["run_warnings"] = nlohmann::ordered_json::array();
  if (in.health) {
    for (const RunWarning& w : in.health->warnings) j["run_warnings"].push_back(warning(w));
    j["overlap_max"] = in.health->overlap_max.step >= 0 ? warning(in.health->overlap_max) : nullptr;
  }
  j["prepare_steps"] = in.prepare_steps;
  j["neighbour_builds"] = in.neighbour_builds;
  // Long-run health: the process's peak resident set (Linux ru_maxrss is in KiB).
  struct rusage ru {};
  j["peak_rss_bytes"] = getrusage(RUSAGE_SELF, &ru) == 0 ? nlohmann::ordered_json(int64_t(ru.ru_maxrss) * 1024)
                                                         : nlohmann::ordered_json(nullptr);
  // Energy budget at the last observation (ecs/systems/energy.cpp): J, since the start of the shear phase.
  for (const char* n : {"work_plates", "dissipation_slip", "dissipation_lub", "energy_kinetic", "energy_elastic",
                        "energy_residual"})
    j[n] = o.values.count(n) && !o.values.at(n).empty() ? o.values.at(n).back() : NAN;
  if (s.triangulation) j["triangulation_builds"] = in.triangulation_builds;
  if (s.fluid_coupling) {
    j["pore_pressure"] = have ? mean(avg("pore_pressure")) : NAN;
    j["pore_pressure_bottom"] = have ? mean(avg("pore_pressure_bottom")) : NAN;
    j["flow_builds"] = in.flow_builds;  // network builds = factorisations
    const double strain = have ? o["strain"].back() - in.flow_builds_from_strain : 0;
    j["factorisations_per_strain"] = strain > 0 ? double(in.flow_builds) / strain : NAN;
    // Mass balance of the pressure solve at every observation row (sum of throat fluxes + dV/dt per pore,
    // relative): the largest, and how many rows broke 1e-8 (round-off is ~1e-12; a guard counter).
    double worst = 0;
    int64_t broken = 0;
    for (const char* key : {"flow_balance_pore", "flow_balance_total"})
      if (o.values.count(key))
        for (double x : o.values.at(key)) {
          worst = std::max(worst, x);
          broken += !(x <= 1e-8);
        }
    j["flow_balance_max"] = worst;
    j["flow_balance_violations"] = broken;
    // Whether the coupled state has relaxed over the window: the mean pore pressure against the normal
    // stress the plates carry (the suction of the start-up transient drains on the cell's consolidation
    // time; docs/pore_flow.md section 7). Relaxed: |p| / T_y within 0.02, or within twice its error.
    const BlockMean& pt = verdict.pore_ratio;
    j["pore_pressure_over_T_y"] = mean(pt);
    j["pore_pressure_over_T_y_err"] = pt.samples ? pt.err : NAN;
    j["fluid_relaxed"] = verdict.fluid_checked ? nlohmann::json(verdict.fluid_relaxed) : nlohmann::json();
    j["flow_fallback_factorisations"] = in.flow_fallbacks;
    j["flow_worst_relative_shift"] = in.flow_worst_shift;
    j["flow_first_fallback_step"] = in.flow_first_fallback_step;
    j["flow_orders_carried"] = in.flow_orders_carried;
    j["flow_orders_refused"] = in.flow_orders_refused;
    if (in.flow_adoptions > 0) {  // lagged builds: how stale a network was when adopted (mean radii)
      j["flow_adoptions"] = in.flow_adoptions;
      j["flow_adoption_edge_change_mean"] = in.flow_adoption_edge_change_mean;
      j["flow_adoption_edge_change_max"] = in.flow_adoption_edge_change_max;
    }
  }
  // The end-of-run breakdown (LAMMPS-style): seconds, calls, us per call and share of the shear wall
  // time per system; rebuilds per 1000 shear steps; pairs per particle.
  for (const auto& [name, sec] : in.timings) {
    j["time_" + name] = sec;
    const auto c = in.calls.find(name);
    if (c == in.calls.end()) continue;
    j["calls_" + name] = c->second;
    j["us_per_call_" + name] = c->second > 0 ? 1e6 * sec / double(c->second) : NAN;
    j["share_" + name] = in.shear_wall_seconds > 0 ? sec / in.shear_wall_seconds : NAN;
  }
  const double per1000 = in.shear_steps_timed > 0 ? 1000.0 / double(in.shear_steps_timed) : NAN;
  j["neighbour_builds_per_1000_steps"] = double(in.neighbour_builds) * per1000;
  if (s.triangulation) j["triangulation_builds_per_1000_steps"] = double(in.triangulation_builds) * per1000;
  j["pairs_per_particle"] = in.particles ? double(in.pairs) / double(in.particles) : NAN;
  // Written aside and renamed: a reader never sees half a file.
  {
    errno = 0;
    std::ofstream out(path + ".tmp");
    out << j.dump(2) << "\n";
    out.close();
    if (!out) {
      const int err = errno;
      std::remove((path + ".tmp").c_str());
      throw std::runtime_error("cannot write " + path + ".tmp" + (err ? std::string(": ") + std::strerror(err) : ""));
    }
  }
  h5::commit_file(path + ".tmp", path);  // fsync + rename: summary.json is the old one or the new one, whole
  return verdict;
}

}  // namespace densus
