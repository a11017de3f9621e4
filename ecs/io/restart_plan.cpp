#include "ecs/io/restart_plan.hpp"

#include <cstdio>
#include <set>
#include <sstream>
#include <utility>

namespace densus {
namespace {

bool in(const std::string& key, std::initializer_list<const char*> keys) {
  for (const char* k : keys)
    if (key == k) return true;
  return false;
}

// Why a fixed key cannot change.
std::string why_fixed(const std::string& key) {
  const std::string section = key.substr(0, key.find('.'));
  if (section == "particles") return "the particle set is the saved state's";
  if (section == "box") return "the box is the saved state's";
  if (section == "contact") return "the contact law made the saved springs and overlaps, and the time step";
  if (section == "time") return "the leapfrog continues at the saved time step";
  if (in(key, {"shear.boundary", "shear.glue_gap", "shear.plate_mass"}))
    return "the boundary, the glued layers and the plates' masses were set at the start of the shear";
  if (key == "lubrication.pairs") return "the saved pair set was built for it";
  if (key == "fluid.coupling") return "the saved state has its pore network, or has none";
  if (key == "shear.initial_profile") return "it acts at the start of the shear only, which is past";
  if (section == "prepare") return "it acts in the preparation only, which the run has finished";
  return "it made the saved state";
}

// A value as short text: numbers with 6 digits, strings quoted, rows counted.
std::string text(const Scene& s, const std::string& key) {
  const auto it = s.values.find(key);
  if (it == s.values.end()) return "(unset)";
  std::ostringstream o;
  o.precision(6);
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, bool>)
          o << (v ? "true" : "false");
        else if constexpr (std::is_same_v<T, std::string>)
          o << '"' << v << '"';
        else if constexpr (std::is_same_v<T, Rows>)
          o << "(" << v.size() << " rows)";
        else
          o << v;
      },
      it->second);
  return o.str();
}

// The scene with every default written out, so that two scenes compare key by key.
Scene resolved(const Scene& s, const std::string& origin) { return load_scene_text(s.to_toml(true), origin); }

bool wet(const Scene& s) {
  return s.has("fluid.viscous_number") ? s.real("fluid.viscous_number") > 0 : s.real("fluid.viscosity") > 0;
}

}  // namespace

RestartKind restart_kind(const std::string& key, Phase phase) {
  const std::string section = key.substr(0, key.find('.'));
  if (section == "particles" || section == "box" || section == "contact" || section == "time")
    return RestartKind::fixed;
  if (in(key, {"shear.boundary", "shear.glue_gap", "shear.plate_mass", "lubrication.pairs", "fluid.coupling"}))
    return RestartKind::fixed;
  if (section == "prepare" || key == "shear.initial_profile")
    return phase == Phase::shear ? RestartKind::fixed : RestartKind::run;  // the preparation goes on: no window yet
  if (section == "run" || section == "output" || section == "neighbours" || section == "scene") return RestartKind::run;
  if (in(key, {"lubrication.integration", "lubrication.theta", "lubrication.tolerance", "lubrication.max_iterations",
               "lubrication.rebuild_displacement", "lubrication.rebuild_interval", "lubrication.step_factor",
               "fluid.rebuild", "fluid.rebuild_lag", "fluid.rebuild_predict", "fluid.carry_order"}))
    return RestartKind::run;
  return RestartKind::physics;
}

bool RestartPlan::physics_changed() const {
  for (const auto& c : changes)
    if (c.kind == RestartKind::physics) return true;
  return false;
}

std::string RestartPlan::list(RestartKind kind) const {
  std::string out;
  for (const auto& c : changes)
    if (c.kind == kind) out += (out.empty() ? "" : ", ") + c.key + " " + c.before + " -> " + c.after;
  return out;
}

RestartPlan plan_restart(const std::string& arg, const Scene& scene) {
  RestartPlan plan;
  plan.point = read_restart_point(arg);
  const std::string& run = plan.point.files.run;
  plan.stored = resolved(load_scene_text(read_scene_toml(arg), run + ":/parameters/scene"), run + ":/parameters/scene");
  const Scene now = resolved(scene, scene.file);
  std::set<std::string> keys;
  for (const auto& [k, v] : plan.stored.values) keys.insert(k);
  for (const auto& [k, v] : now.values) keys.insert(k);
  std::vector<std::string> refused;
  for (const std::string& key : keys) {
    const auto a = std::as_const(plan.stored.values).find(key);
    const auto b = now.values.find(key);
    if (a != plan.stored.values.end() && b != now.values.end() && a->second == b->second) continue;
    if (key == "scene.name") continue;  // the name of the new run's summary, no state
    SceneChange c{key, text(plan.stored, key), text(now, key), restart_kind(key, plan.point.phase)};
    if (const KeySpec* spec = find_key(key);
        spec && spec->alternative && c.before == "(unset)" && plan.stored.has(spec->alternative))
      c.before = "(" + std::string(spec->alternative) + " = " + text(plan.stored, spec->alternative) + ")";
    // One of two alternative keys replaced by the other (shear.shear_rate for shear.inertial_number): the change
    // is the one of the key given, listed once.
    if (const KeySpec* spec = find_key(key);
        c.after == "(unset)" && spec && spec->alternative && now.has(spec->alternative))
      continue;
    if (c.kind == RestartKind::fixed)
      refused.push_back(scene.at(key) + "cannot change on a restart (" + c.before + " in " + run + ", " + c.after +
                        " asked): " + why_fixed(key));
    plan.changes.push_back(c);
  }
  if (wet(plan.stored) != wet(now))
    refused.push_back(std::string("the fluid cannot ") + (wet(now) ? "appear" : "disappear") +
                      " on a restart (fluid.viscosity / fluid.viscous_number: " + (wet(plan.stored) ? "a" : "no") +
                      " viscosity in " + run + "): the saved pair state is " + (wet(plan.stored) ? "wet" : "dry"));
  if (!refused.empty()) {
    std::string msg;
    for (const auto& r : refused) msg += (msg.empty() ? "" : "; ") + r;
    throw SceneError(msg + ". To change these, start a new run (densus run SCENE --set ...)");
  }
  // A strain or a step count already passed would run no step at all.
  if (plan.point.phase == Phase::shear) {
    char buf[320];
    if (now.has("run.steps")) {
      if (now.integer("run.steps") <= plan.point.step) {
        std::snprintf(buf, sizeof buf,
                      "run.steps = %lld is already passed: %s stands at shear step %lld (strain %.6g); give more "
                      "steps (--set run.steps=N, N > %lld)",
                      (long long)now.integer("run.steps"), run.c_str(), (long long)plan.point.step, plan.point.strain,
                      (long long)plan.point.step);
        throw SceneError(scene.at("run.steps") + buf);
      }
    } else if (!(now.real("run.strain") > plan.point.strain)) {
      std::snprintf(buf, sizeof buf,
                    "run.strain = %.6g is already passed: %s stands at strain %.6g (shear step %lld); give a larger "
                    "strain (--set run.strain=S, S > %.6g)",
                    now.real("run.strain"), run.c_str(), plan.point.strain, (long long)plan.point.step,
                    plan.point.strain);
      throw SceneError(scene.at("run.strain") + buf);
    }
  }
  return plan;
}

}  // namespace densus
